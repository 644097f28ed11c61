"""Figures of the robot experiment (fig:evaluation_on_robot_arm), matplotlib, headless.

* :func:`plot_trajectories`: the three TCP paths of the first trial, side view (y-z, the
  paper's view; line width grows with x, as in the paper) and top view (x-y), with the
  cube, its margin and the push.
* :func:`plot_distance_force`: distance to the cube and control force ``|D (f - xdot)|``
  over time; full line the first trial, dashed the mean, band +- one std over trials (the
  force in log space, as in the paper).

Okabe-Ito colours: obstacle-aware blue, velocity-preserving vermillion, undisturbed grey,
whole-arm bluish green (undisturbed whole-arm sky blue).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..reporting.plotting import (
    BLUE,
    DARK,
    GREEN,
    GREY,
    ORANGE,
    REDDISH_PURPLE,
    VERMILLION,
    pyplot,
    save_figure,
)
from .results import PandaResults

COLORS = {
    "obstacle-aware": BLUE,
    "velocity-preserving": VERMILLION,
    "undisturbed": GREY,
    "whole-arm": GREEN,
    "undisturbed-whole-arm": "#56B4E9",  # Okabe-Ito sky blue
}
LABELS = {
    "obstacle-aware": "obstacle-aware (ours), pushed",
    "velocity-preserving": "velocity-preserving (baseline), pushed",
    "undisturbed": "undisturbed (obstacle-aware)",
    "whole-arm": "whole-arm obstacle-aware, pushed",
    "undisturbed-whole-arm": "undisturbed (whole-arm)",
}
PUSH_COLOR = REDDISH_PURPLE
CUBE_COLOR = DARK
MARGIN_COLOR = ORANGE
_pyplot = pyplot


def _color(condition: str) -> str:
    return COLORS.get(condition, DARK)


def _label(condition: str) -> str:
    return LABELS.get(condition, condition)


def _rounded_square(center: np.ndarray, half: float, radius: float) -> np.ndarray:
    """Outline of a square of half side ``half`` grown by ``radius`` (Minkowski), (M, 2)."""
    points = []
    for corner, start in (((1, 1), 0.0), ((-1, 1), 0.5), ((-1, -1), 1.0), ((1, -1), 1.5)):
        angles = np.pi * (start + np.linspace(0.0, 0.5, 12))
        c = np.asarray(center) + half * np.asarray(corner, dtype=float)
        points.append(c + radius * np.stack([np.cos(angles), np.sin(angles)], axis=1))
    outline = np.concatenate(points)
    return np.concatenate([outline, outline[:1]])


def _draw_obstacle(ax, center: np.ndarray, side: float, margin: float) -> None:
    from matplotlib.patches import Rectangle

    half = 0.5 * side
    outline = _rounded_square(center, half, margin)
    ax.fill(*outline.T, color=MARGIN_COLOR, alpha=0.15, linewidth=0, zorder=1)
    ax.plot(
        *outline.T, color=MARGIN_COLOR, linewidth=1.0, label=f"margin ({margin:g} m)", zorder=1
    )
    ax.add_patch(
        Rectangle(
            center - half,
            side,
            side,
            facecolor=CUBE_COLOR,
            edgecolor="none",
            label=f"cube ({side:g} m)",
            zorder=2,
        )
    )


def _varying_width_line(ax, xy: np.ndarray, width: np.ndarray, color: str, label: str) -> None:
    from matplotlib.collections import LineCollection

    segments = np.stack([xy[:-1], xy[1:]], axis=1)
    ax.add_collection(
        LineCollection(
            segments, linewidths=width[:-1], colors=color, label=label, capstyle="round"
        )
    )


def plot_trajectories(results: PandaResults, out: Path) -> list[Path]:
    """Side (y-z) and top (x-y) views of the first trial of each condition, saved as
    ``out/panda_trajectories.png`` and ``.svg``."""
    plt = _pyplot()
    scene = results.scene
    cube = scene.build_obstacles()[0]
    center, side, margin = cube.center, float(cube.axes_lengths[0]), cube.margin
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 4.4), gridspec_kw={"width_ratios": [1.35, 1]})
    views = (
        (axes[0], (1, 2), "side view, from the front (line width grows with x)"),
        (axes[1], (1, 0), "top view"),
    )
    first = {c.name: results.condition_trials(c.name)[0] for c in scene.conditions}
    all_x = np.concatenate([t.log.position[:, 0] for t in first.values()])
    lo, hi = float(all_x.min()), float(all_x.max())
    for ax, (i, j), title in views:
        _draw_obstacle(ax, center[[i, j]], side, margin)
        for name in reversed(first):
            log = first[name].log
            xy = log.position[:, [i, j]]
            if j == 2:  # side view: the paper encodes x by the line width
                width = 0.8 + 3.2 * (log.position[:, 0] - lo) / max(hi - lo, 1e-9)
                _varying_width_line(ax, xy, width, _color(name), _label(name))
            else:
                ax.plot(*xy.T, color=_color(name), linewidth=1.6, label=_label(name))
            pushed = np.flatnonzero(np.any(log.push_force != 0.0, axis=1))
            if pushed.size:
                k = pushed[0]
                tip = log.position[k, [i, j]]
                arrow = 0.1 * log.push_force[k, [i, j]] / np.linalg.norm(log.push_force[k])
                ax.annotate(
                    "",
                    xy=tip + arrow,
                    xytext=tip,
                    arrowprops={"arrowstyle": "-|>", "color": PUSH_COLOR, "lw": 2.0},
                )
        start = next(iter(first.values())).log.position[0]
        ax.plot(*start[[i, j]], marker="o", color="black", linestyle="none", label="start")
        attractor = np.asarray(scene.dynamics.attractor)
        ax.plot(
            *attractor[[i, j]],
            marker="*",
            markersize=12,
            color="black",
            linestyle="none",
            label="attractor",
        )
        names = "xyz"
        ax.set_xlabel(f"{names[i]} [m]")
        ax.set_ylabel(f"{names[j]} [m]")
        ax.set_title(title)
        ax.set_aspect("equal")
        ax.autoscale_view()
        if j == 0:
            ax.invert_xaxis()  # top view seen from the front, y to the left as in the side view
    axes[0].invert_xaxis()
    axes[0].plot([], [], color=PUSH_COLOR, lw=2, label="push on the hand (direction)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, frameon=False, fontsize=8)
    fig.suptitle("Franka Panda in MuJoCo: TCP paths around the cube (first trial)")
    fig.tight_layout(rect=(0, 0.1, 1, 0.97))
    return save_figure(fig, out, "panda_trajectories")


def plot_distance_force(results: PandaResults, out: Path) -> list[Path]:
    """Distance to the cube and control force over time, per condition, saved as
    ``out/panda_distance_force.png`` and ``.svg``."""
    plt = _pyplot()
    scene = results.scene
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7.5, 6.2), sharex=True)
    push = scene.push
    for ax in (top, bottom):
        ax.axvspan(
            push.time - 0.5 * push.duration,
            push.time + 0.5 * push.duration,
            color=PUSH_COLOR,
            alpha=0.15,
            linewidth=0,
        )
    for name in (c.name for c in scene.conditions):
        trials = results.condition_trials(name)
        time = trials[0].log.time
        distance = 1000.0 * np.stack([t.log.box_distance for t in trials])
        force = np.stack([np.linalg.norm(t.log.force, axis=1) for t in trials])
        color = _color(name)
        top.plot(time, distance[0], color=color, linewidth=1.4, label=_label(name))
        mean, std = distance.mean(axis=0), distance.std(axis=0)
        top.plot(time, mean, color=color, linewidth=1.0, linestyle="--")
        top.fill_between(time, mean - std, mean + std, color=color, alpha=0.2, linewidth=0)
        log_force = np.log(np.maximum(force, 1e-3))
        mean, std = log_force.mean(axis=0), log_force.std(axis=0)
        bottom.plot(time, force[0], color=color, linewidth=1.2)
        bottom.plot(time, np.exp(mean), color=color, linewidth=1.0, linestyle="--")
        bottom.fill_between(
            time, np.exp(mean - std), np.exp(mean + std), color=color, alpha=0.2, linewidth=0
        )
    top.axhline(0.0, color="black", linewidth=0.8)
    margin = scene.build_obstacles()[0].margin
    top.axhline(
        1000.0 * margin,
        color=MARGIN_COLOR,
        linewidth=1.0,
        linestyle=":",
        label=f"margin ({1000 * margin:.0f} mm)",
    )
    top.plot([], [], color="black", linestyle="--", linewidth=1.0, label="mean over trials")
    top.fill_between([], [], [], color="black", alpha=0.2, label="± 1 std")
    top.fill_between([], [], [], color=PUSH_COLOR, alpha=0.3, label="push (nominal window)")
    top.set_ylabel("TCP distance to the cube [mm]")
    top.set_ylim(bottom=min(-10.0, top.get_ylim()[0]))
    top.legend(fontsize=7.5, loc="lower right", frameon=True, framealpha=0.9, edgecolor="none")
    bottom.set_yscale("log")
    bottom.set_ylim(0.1, None)
    bottom.axvline(scene.metrics.force_window_start, color="black", linewidth=0.8, linestyle=":")
    bottom.text(
        scene.metrics.force_window_start,
        0.12,
        "  max-force window starts",
        fontsize=7.5,
        va="bottom",
    )
    bottom.set_ylabel("control force |D (f - xdot)| [N]")
    bottom.set_xlabel("time [s]")
    trials = results.summaries[0].trials
    fig.suptitle(
        f"Distance and force over time ({trials} trials per condition; full line: first trial)"
    )
    fig.tight_layout()
    return save_figure(fig, out, "panda_distance_force")
