"""Figures of the moving-obstacle study (PNG + SVG, the project's palette).

* :func:`collision_figure`: collision rate and mean minimum distance against the
  obstacles' speed, without and with noise, both controllers (Wilson / bootstrap 95 %);
* :func:`trajectory_figure`: example runs at three speeds, the obstacles drawn where they
  are at several times along their paths;
* :func:`guarantee_figure`: the largest desired speed ``|f|`` against the static and the
  moving-obstacle bounds, and the energy the controller injects per run;
* :func:`analysis_figure`: collision rate against speed for the ``Gamma_crit`` and ``R0``
  of the sweep (the plot the rule of thumb in docs/moving_obstacles.md reads from).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...analysis import desired_speed_bound
from ..point_mass.figures import COLORS, LABELS, OBSTACLE
from ..reporting.plotting import GREEN, GREY, ORANGE, REDDISH_PURPLE, pyplot, save_figure
from .study import EXAMPLE_SPEEDS, MovingResult, at_speed
from .summary import batch_summary, own_values, series

#: Times at which the trajectory figure draws the obstacles [s].
SNAPSHOTS = (0.0, 1.0, 2.0, 3.0, 4.0)
#: Line styles of the noise levels (without, with).
STYLES = ("-", "--")
#: Colours of the analysis curves, smallest parameter first.
SWEEP_COLORS = (REDDISH_PURPLE, ORANGE, GREEN, "#000000")


def _label(name: str) -> str:
    return LABELS.get(name, name.replace("_", "-"))


def _color(name: str) -> str:
    return COLORS.get(name, GREY)


def _errorbar(ax, x, value, ci, **style):
    low = np.array([v - c.low for v, c in zip(value, ci, strict=True)])
    high = np.array([c.high - v for v, c in zip(value, ci, strict=True)])
    ax.errorbar(
        x,
        value,
        yerr=[np.maximum(low, 0), np.maximum(high, 0)],
        capsize=2,
        marker="o",
        markersize=3,
        **style,
    )


def collision_figure(result: MovingResult, out: Path) -> list[Path]:
    """Collision rate and mean minimum distance against speed (module docstring)."""
    plt = pyplot()
    levels = result.levels
    fig, axes = plt.subplots(len(levels), 2, figsize=(9.0, 3.0 * len(levels)), squeeze=False)
    speeds = np.array(result.spec.speeds)
    for row, level in enumerate(levels):
        for controller in result.controllers:
            rows = [
                batch_summary(result, controller=controller, level=level, speed=s) for s in speeds
            ]
            style = {"color": _color(controller), "label": _label(controller)}
            _errorbar(
                axes[row, 0],
                speeds,
                [100 * r.rate for r in rows],
                [type(r.rate_ci)(100 * r.rate_ci.low, 100 * r.rate_ci.high) for r in rows],
                **style,
            )
            _errorbar(
                axes[row, 1],
                speeds,
                [r.mean_distance for r in rows],
                [r.distance_ci for r in rows],
                **style,
            )
        noise = "no noise" if level == 0 else f"velocity noise {level:g} m/s"
        axes[row, 0].set_title(f"collision rate, {noise}")
        axes[row, 0].set_ylabel("runs that collide [%]")
        axes[row, 1].set_title(f"mean minimum distance, {noise}")
        axes[row, 1].set_ylabel("minimum distance [m]")
        axes[row, 1].axhline(0.0, color=GREY, linewidth=0.8)
        for ax in axes[row]:
            ax.set_xlabel("obstacle speed [m/s]")
    axes[0, 0].legend(frameon=False, fontsize=8)
    fig.suptitle(f"Obstacles crossing the path ({result.epochs} runs per point, 95 % intervals)")
    fig.tight_layout()
    return save_figure(fig, out, "moving_obstacles_collisions")


def _obstacles_at(scene, time: float):
    obstacles = scene.build_obstacles()
    if time > 0:
        obstacles.step(time)
    return obstacles


def _snapshot(ax, obstacles, extent, alpha: float, label: str | None) -> None:
    """The obstacles' cores (filled, ``alpha``) and margins (dashed) at their poses."""
    xs = np.linspace(extent[0], extent[1], 240)
    ys = np.linspace(extent[2], extent[3], 150)
    X, Y = np.meshgrid(xs, ys)
    distance = obstacles.distance(np.stack([X, Y], axis=-1))
    for k, obstacle in enumerate(obstacles):
        d = distance[..., k]
        if not np.any(d < 0):
            continue
        ax.contourf(
            X,
            Y,
            d,
            levels=[-np.inf, -max(obstacle.margin, 0.0)],
            colors=[OBSTACLE],
            alpha=alpha,
            zorder=2,
        )
        ax.contour(
            X,
            Y,
            d,
            levels=[0.0],
            colors=[OBSTACLE],
            linestyles="--",
            linewidths=0.6,
            alpha=alpha,
            zorder=2,
        )
        if label is not None:
            ax.annotate(
                label,
                obstacle.center,
                fontsize=6,
                color="white",
                ha="center",
                va="center",
                zorder=3,
            )


def trajectory_figure(result: MovingResult, out: Path) -> list[Path]:
    """Example runs at three speeds, without and with noise (module docstring)."""
    plt = pyplot()
    levels, speeds = result.levels, [s for s in EXAMPLE_SPEEDS if s in result.spec.speeds]
    fig, axes = plt.subplots(
        len(levels), len(speeds), figsize=(4.2 * len(speeds), 2.9 * len(levels)), squeeze=False
    )
    extent = (-3.0, 3.0, -1.8, 1.8)
    attractor = result.scene.dynamics.attractor
    for row, level in enumerate(levels):
        for col, speed in enumerate(speeds):
            ax = axes[row, col]
            scene = at_speed(result.scene, speed)
            times = SNAPSHOTS if speed > 0 else SNAPSHOTS[:1]
            for k, time in enumerate(times):
                alpha = 0.85 if len(times) == 1 else 0.25 + 0.6 * k / (len(times) - 1)
                label = f"{time:g} s" if speed > 0 else None
                _snapshot(ax, _obstacles_at(scene, time), extent, alpha, label)
            for controller in result.controllers:
                example = result.examples.get((controller, level, speed))
                if example is None:
                    continue
                paths = example.position
                for j in range(paths.shape[1]):
                    ax.plot(
                        paths[:, j, 0],
                        paths[:, j, 1],
                        color=_color(controller),
                        linewidth=0.8,
                        alpha=0.8,
                        zorder=4,
                        label=_label(controller) if j == 0 else None,
                    )
                track = example.obstacle_centers
                for i in range(track.shape[1]):
                    ax.plot(
                        track[:, i, 0],
                        track[:, i, 1],
                        color=OBSTACLE,
                        linewidth=0.6,
                        linestyle=":",
                        zorder=1,
                    )
            if attractor is not None:
                ax.plot(*attractor[:2], marker="*", color="black", markersize=10, zorder=6)
            ax.set_xlim(extent[0], extent[1])
            ax.set_ylim(extent[2], extent[3])
            ax.set_aspect("equal")
            noise = "no noise" if level == 0 else f"noise {level:g} m/s"
            ax.set_title(f"obstacles at {speed:g} m/s, {noise}")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
    axes[0, 0].legend(frameon=False, fontsize=7, loc="lower left")
    fig.suptitle(
        f"Example runs; obstacles drawn at t = {', '.join(f'{t:g}' for t in SNAPSHOTS)} s "
        "(dotted: their paths)"
    )
    fig.tight_layout()
    return save_figure(fig, out, "moving_obstacles_trajectories")


def guarantee_figure(result: MovingResult, out: Path) -> list[Path]:
    """Largest ``|f|`` against the bounds, injected energy (module docstring)."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.2))
    speeds = np.array(result.spec.speeds)
    cap = result.scene.dynamics.table.data.get("max_speed")
    for controller in result.controllers:
        for level, style in zip(result.levels, STYLES, strict=False):
            rows = [
                batch_summary(result, controller=controller, level=level, speed=s) for s in speeds
            ]
            noise = "no noise" if level == 0 else f"noise {level:g} m/s"
            axes[0].plot(
                speeds,
                [r.max_desired_speed for r in rows],
                style,
                marker="o",
                markersize=3,
                color=_color(controller),
                label=f"{_label(controller)}, {noise}",
            )
            if level == 0:
                _errorbar(
                    axes[1],
                    speeds,
                    [r.injected_energy for r in rows],
                    [r.energy_ci for r in rows],
                    color=_color(controller),
                    label=_label(controller),
                )
    if cap is not None:
        fine = np.linspace(speeds.min(), speeds.max(), 50)
        axes[0].plot(
            fine,
            desired_speed_bound(float(cap), fine),
            color=GREY,
            label="bound 2 (|f_b| + V) + V (r.n = 1)",
        )
        axes[0].axhline(
            desired_speed_bound(float(cap)),
            color=GREY,
            linestyle=":",
            label="static bound 2 |f_b|",
        )
    axes[0].set_title("largest desired speed |f| over the runs")
    axes[0].set_xlabel("obstacle speed V [m/s]")
    axes[0].set_ylabel("|f| [m/s]")
    axes[0].legend(frameon=False, fontsize=6)
    axes[1].set_title("energy the control force injects, no noise")
    axes[1].set_xlabel("obstacle speed [m/s]")
    axes[1].set_ylabel("sum of dt max(0, xdot . F) per run [J]")
    axes[1].legend(frameon=False, fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out, "moving_obstacles_guarantees")


def analysis_figure(result: MovingResult, out: Path) -> list[Path]:
    """Collision rate against speed for the sweep's ``Gamma_crit`` and ``R0``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 3.4))
    speeds = np.array(result.spec.speeds)
    level = result.noisy_level

    def curve(ax, rows, **style):
        _errorbar(
            ax,
            speeds,
            [100 * r.rate for r in rows],
            [type(r.rate_ci)(100 * r.rate_ci.low, 100 * r.rate_ci.high) for r in rows],
            **style,
        )

    for controller in result.obstacle_aware:
        _, r0 = own_values(result, controller)
        for value, color in zip(sorted(result.spec.gamma_criticals), SWEEP_COLORS, strict=False):
            label = f"obstacle-aware, Gamma_crit {value:g} (activation {r0 * (value - 1):g} m)"
            curve(
                axes[0], series(result, controller, gamma_critical=value), color=color, label=label
            )
    for controller in result.controllers:
        values = sorted(result.spec.distance_scalings)
        for value, style in zip(values, ("--", "-", ":"), strict=False):
            curve(
                axes[1],
                series(result, controller, distance_scaling=value),
                color=_color(controller),
                linestyle=style,
                label=f"{_label(controller)}, R0 {value:g} m",
            )
    axes[0].set_title("Gamma_crit (R0 as in the scene)")
    axes[1].set_title("R0 (Gamma_crit as in the scene)")
    for ax in axes:
        ax.set_xlabel("obstacle speed [m/s]")
        ax.set_ylabel("runs that collide [%]")
        ax.legend(
            frameon=False, fontsize=6, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2
        )
    axes[1].set_yscale("symlog", linthresh=1.0)
    fig.suptitle(
        f"Collision rate, velocity noise {level:g} m/s ({result.epochs} runs per "
        "point, Wilson 95 %)"
    )
    fig.tight_layout()
    return save_figure(fig, out, "moving_obstacles_gamma_r0")


def study_figures(result: MovingResult, out: Path) -> list[Path]:
    """Every figure of the study, PNG and SVG."""
    paths = []
    for figure in (collision_figure, trajectory_figure, guarantee_figure, analysis_figure):
        paths += figure(result, out)
    return paths


__all__ = [
    "analysis_figure",
    "collision_figure",
    "guarantee_figure",
    "study_figures",
    "trajectory_figure",
]
