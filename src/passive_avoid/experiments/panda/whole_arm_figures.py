"""The figures of the whole-arm experiment (beyond the paper; ``docs/panda.md``).

* :func:`plot_geom_distance` (``panda_geom_distance.png`` / ``.svg``): the closest
  distance of any robot geom over time, per condition (first trial full, mean dashed,
  +- one std band);
* :func:`plot_closest_approach` (``panda_closest_approach.png`` / ``.svg``): the arm at its
  closest approach to the obstacles in the first trial of each pushed condition, its
  spheres coloured by ``w`` (top and side views; orthographic projections of spheres are
  circles of their radius).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...robots.panda.arm import PandaArm
from ..reporting.plotting import DARK, REDDISH_PURPLE, pyplot, save_figure
from .figures import _color, _label
from .results import PandaResults
from .trial import build_model, make_controller

#: Legend labels of the whole-arm figures (the TCP-only controller named as such).
LABELS = {
    "whole-arm": "whole-arm obstacle-aware, pushed",
    "obstacle-aware": "obstacle-aware, TCP only, pushed",
    "velocity-preserving": "velocity-preserving (baseline), pushed",
    "undisturbed": "undisturbed (TCP only)",
    "undisturbed-whole-arm": "undisturbed (whole-arm)",
}


def _whole_arm_label(condition: str) -> str:
    return LABELS.get(condition, _label(condition))


def _whole_arm_label(condition: str) -> str:
    return LABELS.get(condition, _label(condition))


def plot_geom_distance(results: PandaResults, out: Path) -> list[Path]:
    """Closest distance of any moving robot geom to the measured obstacles over time."""
    plt = pyplot()
    scene = results.scene
    fig, ax = plt.subplots(figsize=(7.5, 4.0))
    push = scene.push
    window = (push.time - 0.5 * push.duration, push.time + 0.5 * push.duration)
    ax.axvspan(*window, color=REDDISH_PURPLE, alpha=0.15, linewidth=0, label="push (nominal)")
    for name in (c.name for c in scene.conditions):
        trials = results.condition_trials(name)
        time = trials[0].log.time
        distance = 1000.0 * np.stack([t.log.geom_distance for t in trials])
        color = _color(name)
        ax.plot(time, distance[0], color=color, linewidth=1.4, label=_whole_arm_label(name))
        mean, std = distance.mean(axis=0), distance.std(axis=0)
        ax.plot(time, mean, color=color, linewidth=1.0, linestyle="--")
        ax.fill_between(time, mean - std, mean + std, color=color, alpha=0.2, linewidth=0)
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_ylim(bottom=-5.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("closest distance of any robot geom [mm]\n(measured up to 250 mm)")
    ax.legend(fontsize=7.5, loc="upper right", frameon=True, framealpha=0.9, edgecolor="none")
    fig.suptitle(
        f"Closest distance of the arm to the {_measured(scene)} ({results.summaries[0].trials} "
        "trials per "
        "condition; full: first trial, dashed: mean, band: ± 1 std)",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, out, "panda_geom_distance")


def _measured(scene) -> str:
    """What the closest distance is measured to, in words."""
    indices = scene.metrics.obstacles or range(len(scene.obstacles))
    kinds = [scene.obstacles[i].data.get("type", "obstacle") for i in indices]
    names = {"cylinder": "pole", "cuboid": "cube"}
    return " and ".join(names.get(k, k) for k in kinds)


def _obstacle_outline(ax, obstacle, axes: tuple[int, int]) -> None:
    """Draw an upright cylinder or a box core (and nothing else) in a projection."""
    from matplotlib.patches import Circle, Rectangle

    i, j = axes
    center = obstacle.center
    if hasattr(obstacle, "half_length"):  # a vertical cylinder
        r, h = obstacle.radius, obstacle.half_length
        if j == 1:
            ax.add_patch(Circle((center[i], center[j]), r, color=DARK, zorder=1))
        else:
            ax.add_patch(Rectangle((center[i] - r, center[j] - h), 2 * r, 2 * h, color=DARK,
                                   zorder=1))  # fmt: skip
    else:
        half = 0.5 * obstacle.axes_lengths
        ax.add_patch(Rectangle((center[i] - half[i], center[j] - half[j]), 2 * half[i],
                               2 * half[j], color=DARK, alpha=0.6, zorder=1))  # fmt: skip


def plot_closest_approach(results: PandaResults, out: Path) -> list[Path]:
    """The arm at its closest approach in the first trial of each pushed condition, spheres
    coloured by ``w`` (computed from the configuration: ``w`` does not depend on the
    velocity)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    plt = pyplot()
    scene = results.scene
    names = [c.name for c in scene.conditions if c.pushed]
    arm = PandaArm(build_model(scene))
    probe = make_controller(scene, next(c for c in scene.conditions if c.whole_arm))
    cores = scene.build_obstacles(without_margin=True)
    fig, axes = plt.subplots(2, len(names), figsize=(3.4 * len(names), 6.4), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for column, name in enumerate(names):
        trial = results.condition_trials(name)[0]
        k = int(np.argmin(trial.log.geom_distance))
        arm.reset(trial.log.qpos[k])
        command = probe.command(arm)
        x, w = command.body.position, command.body.weight
        spheres = probe._kinematics(arm)[1]
        for row, (i, j) in enumerate(((0, 1), (0, 2))):
            ax = axes[row, column]
            for obstacle in cores:
                _obstacle_outline(ax, obstacle, (i, j))
            order = np.argsort(x[:, 3 - i - j])  # draw far spheres first
            patches = [Circle((x[s, i], x[s, j]), spheres.radii[s]) for s in order]
            collection = PatchCollection(patches, cmap=cmap, alpha=0.75, edgecolor="0.3",
                                         linewidth=0.4, zorder=2)  # fmt: skip
            collection.set_array(w[order])
            collection.set_clim(0.0, 1.0)
            ax.add_collection(collection)
            ax.plot(*trial.log.position[: k + 1][:, [i, j]].T, color=_color(name),
                    linewidth=1.2, zorder=3)  # fmt: skip
            ax.set_aspect("equal")
            ax.set_xlim(-0.55, 0.45)
            ax.set_ylim(*((-0.6, 0.45) if j == 1 else (0.0, 1.0)))
            ax.set_xlabel("x [m]")
            ax.set_ylabel("yz"[j - 1] + " [m]")
            if row == 0:
                ax.set_title(
                    f"{_whole_arm_label(name)}\nt = {trial.log.time[k]:.2f} s, closest "
                    f"{1e3 * trial.log.geom_distance[k]:.0f} mm", fontsize=8, color=_color(name)
                )  # fmt: skip
    fig.subplots_adjust(wspace=0.45, hspace=0.3, right=0.86)
    bar = fig.add_axes((0.89, 0.3, 0.015, 0.4))
    fig.colorbar(collection, cax=bar, label="w of the body spheres (eq:weight_function)")
    fig.suptitle("The arm at its closest approach (first trial; top: top view, bottom: side view)",
                 fontsize=9)  # fmt: skip
    return save_figure(fig, out, "panda_closest_approach")
