"""Figures of the paper's evaluation (matplotlib, headless).

Colours are the Okabe-Ito colour-blind-safe palette: baseline vermillion, obstacle-aware
blue, undisturbed grey, disturbances reddish purple. Every figure is saved as PNG and SVG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...analysis import non_passive_region
from ...avoidance import ModulationAvoider
from ...control import ObstacleAwareController, orthonormal_basis
from ...obstacles import ObstacleSet
from ..reporting.plotting import (
    BLUE,
    DARK,
    GREEN,
    GREY,
    ORANGE,
    REDDISH_PURPLE,
    VERMILLION,
    pyplot,
)
from .runner import SceneResult

BASELINE = VERMILLION
OURS = BLUE
UNDISTURBED = GREY
DISTURBANCE = REDDISH_PURPLE
OBSTACLE = DARK
COLORS = {"baseline": BASELINE, "obstacle_aware": OURS}
LABELS = {"baseline": "velocity-preserving (baseline)", "obstacle_aware": "obstacle-aware (ours)"}
GAIN_COLORS = [GREEN, BLUE, "#000000", ORANGE, VERMILLION, REDDISH_PURPLE]
_pyplot = pyplot


def _save(fig, out: Path, name: str) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for suffix in ("png", "svg"):
        path = out / f"{name}.{suffix}"
        fig.savefig(path, bbox_inches="tight")
        paths.append(path)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return paths


def _grid(extent, samples=300):
    xs = np.linspace(extent[0], extent[1], samples)
    ys = np.linspace(extent[2], extent[3], samples)
    return np.meshgrid(xs, ys)


def draw_obstacles(ax, obstacles: ObstacleSet, extent) -> None:
    """Obstacle cores filled dark, margin-inflated boundaries dashed."""
    X, Y = _grid(extent, 400)
    points = np.stack([X, Y], axis=-1)
    for obstacle in obstacles:
        distance = ObstacleSet([obstacle]).distance(points)[..., 0]
        ax.contourf(
            X,
            Y,
            distance,
            levels=[-np.inf, -obstacle.margin],
            colors=[OBSTACLE],
            alpha=0.85,
            zorder=2,
        )
        if obstacle.margin > 0:
            ax.contour(
                X,
                Y,
                distance,
                levels=[0.0],
                colors=[OBSTACLE],
                linestyles="--",
                linewidths=0.8,
                zorder=2,
            )


def draw_field(ax, field, extent, obstacles: ObstacleSet | None) -> None:
    """Streamlines of the desired velocity (grey), hidden inside obstacles."""
    X, Y = _grid(extent, 60)
    points = np.stack([X, Y], axis=-1)
    velocity = field(points)
    if obstacles is not None and len(obstacles):
        inside = obstacles.min_distance(points) < 0
        velocity = np.where(inside[..., None], np.nan, velocity)
    ax.streamplot(
        X,
        Y,
        velocity[..., 0],
        velocity[..., 1],
        color="#BBBBBB",
        density=1.1,
        linewidth=0.6,
        arrowsize=0.7,
        zorder=1,
    )


def _extent(points: np.ndarray, pad: float) -> tuple[float, float, float, float]:
    """A view box around ``points`` (finite ones), padded by ``pad`` metres."""
    points = points[np.all(np.isfinite(points), axis=-1)]
    low, high = points.min(axis=0) - pad, points.max(axis=0) + pad
    return (float(low[0]), float(high[0]), float(low[1]), float(high[1]))


def _frame(ax, extent, title):
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)


def _attractor(ax, scene):
    if scene.dynamics.attractor is not None:
        a = scene.dynamics.attractor
        ax.plot(
            a[0],
            a[1],
            marker="*",
            color="black",
            markersize=12,
            zorder=6,
            linestyle="none",
            label="attractor",
        )


def qualitative_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:obstacle_aware_damping_comparison."""
    plt = _pyplot()
    scene = result.scene
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    paths = [t.position.reshape(-1, 2) for t in result.trajectories.values()]
    extent = _extent(np.concatenate([*paths, np.array([o.center for o in obstacles])]), 0.4)
    fig, ax = plt.subplots(figsize=(7.0, 5.2))
    draw_field(ax, field, extent, obstacles)
    draw_obstacles(ax, obstacles, extent)
    undisturbed = result.trajectories["obstacle_aware/undisturbed"].position
    for i in range(undisturbed.shape[1]):
        ax.plot(
            *undisturbed[:, i].T,
            color=UNDISTURBED,
            linestyle=":",
            linewidth=1.4,
            zorder=3,
            label="undisturbed" if i == 0 else None,
        )
    for name in ("baseline", "obstacle_aware"):
        path = result.trajectories[f"{name}/disturbed"].position
        for i in range(path.shape[1]):
            ax.plot(
                *path[:, i].T,
                color=COLORS[name],
                linewidth=1.6,
                zorder=4,
                label=LABELS[name] if i == 0 else None,
            )
    dt = scene.plant.dt
    for d in scene.disturbances:
        at = undisturbed[d.step, d.start]
        arrow = np.array(d.force) * dt / 10.0  # impulse [N s], drawn at 0.1 m per N s
        ax.annotate(
            "",
            xy=at + arrow,
            xytext=at,
            zorder=5,
            annotation_clip=False,
            arrowprops=dict(arrowstyle="-|>", color=DISTURBANCE, lw=2.0),
        )
    ax.plot([], [], color=DISTURBANCE, lw=2, label="disturbance impulse (0.1 m per N s)")
    _attractor(ax, scene)
    _frame(ax, extent, "Qualitative disturbance rejection (dt = 0.01 s)")
    ax.legend(loc="lower right", fontsize=7.5, framealpha=0.9)
    return _save(fig, out, scene.name)


def noise_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:velocity_noise / fig:position_noise: trajectories, distance, collision rate."""
    plt = _pyplot()
    scene = result.scene
    experiment = scene.experiment
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 4.0), gridspec_kw={"width_ratios": [1.25, 1, 1]})
    anchors = [np.array(scene.start.positions), [o.center for o in obstacles]]
    if scene.dynamics.attractor is not None:
        anchors.append([scene.dynamics.attractor])
    extent = _extent(np.concatenate([np.asarray(a, dtype=float) for a in anchors]), 0.6)
    ax = axes[0]
    draw_field(ax, field, extent, obstacles)
    draw_obstacles(ax, obstacles, extent)
    for name, trajectory in result.trajectories.items():
        for i in range(trajectory.position.shape[1]):
            ax.plot(
                *trajectory.position[:, i].T,
                color=COLORS.get(name, "k"),
                linewidth=0.9,
                alpha=0.8,
                zorder=4,
                label=LABELS.get(name, name) if i == 0 else None,
            )
    _attractor(ax, scene)
    _frame(ax, extent, f"{scene.title}: std {experiment.example_level:g} {experiment.unit}")
    ax.legend(loc="lower left", fontsize=7, framealpha=0.9)
    for name in COLORS:
        rows = [r for r in result.levels if r.controller == name]
        if not rows:
            continue
        level = np.array([r.level for r in rows])
        mean = np.array([r.mean for r in rows])
        axes[1].fill_between(
            level,
            [r.ci_low for r in rows],
            [r.ci_high for r in rows],
            color=COLORS[name],
            alpha=0.25,
            linewidth=0,
        )
        axes[1].plot(
            level, mean, marker="o", markersize=3.5, color=COLORS[name], label=LABELS[name]
        )
        axes[2].fill_between(
            level,
            [100 * r.rate_low for r in rows],
            [100 * r.rate_high for r in rows],
            color=COLORS[name],
            alpha=0.2,
            linewidth=0,
        )
        axes[2].plot(
            level,
            [100 * r.collision_rate for r in rows],
            marker="o",
            markersize=3.5,
            color=COLORS[name],
            label=LABELS[name],
        )
    axes[1].axhline(0.0, color="black", linewidth=0.8)
    axes[1].set_xlabel(f"{experiment.noise} noise std [{experiment.unit}]")
    axes[1].set_ylabel("minimum distance to the surface [m]")
    axes[1].set_title(f"Mean over {result.epochs} epochs, 95 % bootstrap CI")
    axes[1].legend(fontsize=7)
    axes[2].set_xlabel(f"{experiment.noise} noise std [{experiment.unit}]")
    axes[2].set_ylabel("runs that collide [%]")
    axes[2].set_ylim(-3, 103)
    axes[2].set_title("Collision rate, Wilson 95 % interval")
    fig.tight_layout()
    return _save(fig, out, scene.name)


def gain_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:discrete_controller_parameters_comparison (and ..._stable)."""
    plt = _pyplot()
    scene = result.scene
    integrators = sorted(
        {r.integrator for r in result.gains}, key=lambda name: name != scene.plant.integrator
    )
    fig, axes = plt.subplots(
        2, len(integrators), figsize=(5.6 * len(integrators), 8.0), squeeze=False
    )
    field = scene.dynamics.build(scene.build_obstacles())
    factors = sorted({r.factor for r in result.gains})
    for column, integrator in enumerate(integrators):
        ax, err = axes[0, column], axes[1, column]
        finite_paths = []
        for index, factor in enumerate(factors):
            run = next(
                r for r in result.gains if r.integrator == integrator and r.factor == factor
            )
            path = result.trajectories[f"{integrator}/k={factor:g}"].position[:, 0]
            with np.errstate(all="ignore"):
                ok = np.all(np.abs(path) < 1e3, axis=-1)
                velocity = result.trajectories[f"{integrator}/k={factor:g}"].velocity[:, 0]
                desired = np.full(path.shape, np.nan)
                desired[ok] = field.evaluate(np.ascontiguousarray(path[ok]))
                error = np.linalg.norm(velocity - desired, axis=-1)
            color = GAIN_COLORS[index % len(GAIN_COLORS)]
            label = f"s = {factor:g} m/dt: {run.behaviour}"
            ax.plot(
                *path[ok].T, color=color, linewidth=1.2, marker=".", markersize=2.5, label=label
            )
            finite_paths.append(path[ok][: min(len(path), 60)])
            err.semilogy(
                np.arange(len(error)),
                np.maximum(error, 1e-17),
                color=color,
                linewidth=1.0,
                label=f"s = {factor:g} m/dt",
            )
        stable = np.concatenate(finite_paths) if finite_paths else np.zeros((1, 2))
        low, high = np.percentile(stable, [1, 99], axis=0)
        pad = 0.15 * np.maximum(high - low, 1.0)
        ax.set_xlim(low[0] - pad[0], high[0] + pad[0])
        ax.set_ylim(low[1] - pad[1], high[1] + pad[1])
        if scene.dynamics.attractor is not None:
            a = scene.dynamics.attractor
            ax.plot(a[0], a[1], marker="*", color="black", markersize=11, linestyle="none")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{scene.title}\n{integrator} position update, dt = {scene.plant.dt:g} s")
        ax.legend(fontsize=6.5, loc="best")
        err.set_xlabel("step")
        err.set_ylabel("velocity error |xdot - f(x)| [m/s]")
        err.set_ylim(1e-17, 1e12)
        err.set_title("Velocity error (log scale)")
        err.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out, scene.name)


def passivity_figure(out: Path) -> list[Path]:
    """fig:passivity_analysis and fig:passivity_analysis_varied: non-passive regions."""
    plt = _pyplot()
    from ...obstacles import Cuboid

    obstacles = ObstacleSet([Cuboid([0.0, 0.0], [1.0, 1.0], margin=0.1)])
    controller = ObstacleAwareController(obstacles, 200.0, 100.0, 20.0)
    x = np.array([0.9, 0.3])
    f = np.array([0.6, 0.8])
    xdot = np.array([-0.3, 0.5])
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.2))
    regions = [
        ("D = I (lemma:passivity)", np.eye(2)),
        ("obstacle-aware D at x = (0.9, 0.3) m", controller.damping(x, xdot, f)),
    ]
    for ax, (title, damping) in zip(axes, regions, strict=True):
        region = non_passive_region(damping, f)
        grid = np.stack(np.meshgrid(np.linspace(-1.2, 1.6, 300), np.linspace(-1.0, 1.8, 300)), -1)
        inside = region.contains(grid)
        ax.contourf(
            grid[..., 0], grid[..., 1], inside, levels=[0.5, 1.5], colors=["#F0E442"], alpha=0.6
        )
        boundary = region.boundary()
        ax.plot(*boundary.T, color="black", linewidth=1.2, label="xdot^T D (xdot - f) = 0")
        ax.add_patch(
            plt.Circle(
                (0, 0),
                np.linalg.norm(f),
                fill=False,
                linestyle="--",
                color=UNDISTURBED,
                label="|xdot| = |f|",
            )
        )
        ax.annotate("", xy=f, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=OURS, lw=2))
        ax.text(*(f * 1.04), "f", color=OURS)
        ax.plot([], [], color="#F0E442", lw=6, alpha=0.6, label="non-passive region")
        ax.set_aspect("equal")
        ax.set_xlim(-1.2, 1.6)
        ax.set_ylim(-1.0, 1.8)
        ax.set_xlabel("velocity x [m/s]")
        ax.set_ylabel("velocity y [m/s]")
        ax.set_title(title)
        ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    return _save(fig, out, "passivity_region")


def damping_basis_figure(out: Path) -> list[Path]:
    """fig:damping_basis_construction: q_1^f, q_1^o and q_2^o at a sample point."""
    plt = _pyplot()
    from ...avoidance import LinearAttractor
    from ...obstacles import Ellipsoid

    obstacles = ObstacleSet([Ellipsoid([0.0, 0.0], [1.0, 0.6], margin=0.1)])
    field = ModulationAvoider(LinearAttractor([3.0, 0.4], max_speed=1.0), obstacles)
    controller = ObstacleAwareController(obstacles, 200.0, 100.0, 20.0)
    x = np.array([-0.6, 0.95])
    f = field(x)
    normal = obstacles.normal(x)[0]
    xdot = f - 0.3 * normal  # pushed toward the obstacle: (f - xdot) . n > 0, S_1 = s_o
    diag = controller.diagnostics(x, xdot, f)
    q = orthonormal_basis(diag.normal_direction, diag.velocity_direction)
    extent = (-2.0, 2.0, -1.2, 2.0)
    fig, ax = plt.subplots(figsize=(6.0, 4.8))
    draw_field(ax, field, extent, obstacles)
    draw_obstacles(ax, obstacles, extent)
    scale = 0.6
    for vector, color, label in (
        (diag.velocity_direction, BASELINE, "q_1^f = f / |f|"),
        (q[:, 0], OURS, "q_1^o = n / |n|"),
        (q[:, 1], "#009E73", "q_2^o ∝ q_1^f - p q_1^o"),
    ):
        ax.annotate(
            "",
            xy=x + scale * vector,
            xytext=x,
            arrowprops=dict(arrowstyle="-|>", color=color, lw=2.2),
            zorder=6,
        )
        ax.plot([], [], color=color, lw=2.2, label=label)
    angle = np.linspace(0, 2 * np.pi, 100)
    eigenvalues, vectors = np.linalg.eigh(diag.damping)
    ellipse = (
        np.stack([np.cos(angle), np.sin(angle)], -1) * (eigenvalues / eigenvalues.max())
    ) @ vectors.T
    ax.plot(
        *(x + 0.45 * ellipse).T, color="black", linewidth=0.9, label="D (scaled principal axes)"
    )
    ax.plot(*x, "ko", markersize=4)
    _frame(
        ax,
        extent,
        f"Damping bases at x = ({x[0]:g}, {x[1]:g}) m, pushed toward the "
        f"obstacle, w = {float(diag.danger_weight):.2f}",
    )
    ax.legend(fontsize=7, loc="lower right", framealpha=0.9)
    return _save(fig, out, "damping_basis")


def scene_figures(result: SceneResult, out: Path) -> list[Path]:
    """All figures of one scene result."""
    kind = result.scene.experiment.kind
    if kind == "disturbance" and result.scene.dimension == 2:
        return qualitative_figure(result, out)
    if kind == "noise_sweep" and result.scene.dimension == 2:
        return noise_figure(result, out)
    if kind == "gain_sweep" and result.scene.dimension == 2:
        return gain_figure(result, out)
    return []
