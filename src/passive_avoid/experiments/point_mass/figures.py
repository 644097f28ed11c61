"""Figures of a point-mass scene in any dimension (matplotlib, headless).

* :func:`disturbance_figure`, :func:`noise_figure`, :func:`gain_figure`: the scene's runs
  (fig:obstacle_aware_damping_comparison, fig:velocity_noise / fig:position_noise,
  fig:discrete_controller_parameters_comparison). A 2-D scene is drawn in its plane with
  the desired velocity's streamlines; a 3-D (or N-D) scene as projections onto the
  coordinate planes x-y and x-z (for N > 3: the first and the last two coordinates), its
  obstacles as their silhouettes. Distance and collision rate against the noise level do
  not depend on the dimension.
* :func:`passivity_figure`, :func:`damping_basis_figure`: the non-passive region in
  velocity space (lemma:passivity) and the damping bases
  (fig:damping_basis_construction) for *the scene's* obstacles and controller, at the
  closest approach of its obstacle-aware run, drawn in the plane spanned by the desired
  velocity and the obstacle normal there (the whole plane for a 2-D scene).

Colours are the Okabe-Ito colour-blind-safe palette: baseline vermillion, obstacle-aware
blue, undisturbed grey, disturbances reddish purple. Every figure is saved as PNG and SVG.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ...analysis import non_passive_region, passivity_margin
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
    YELLOW,
    pyplot,
    save_figure,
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
AXES = "xyzuvw"
#: Grid of the silhouettes and cross-sections (cells per side).
GRID = 160


def _axis_name(i: int) -> str:
    return AXES[i] if i < len(AXES) else f"x{i + 1}"


def planes(dimension: int) -> list[tuple[int, int]]:
    """Coordinate planes a scene of ``dimension`` is drawn in."""
    if dimension == 2:
        return [(0, 1)]
    if dimension == 3:
        return [(0, 1), (0, 2)]
    return [(0, 1), (dimension - 2, dimension - 1)]


def _extent(points: np.ndarray, pad: float) -> tuple[float, float, float, float]:
    """A view box around the finite 2-D ``points``, padded by ``pad`` metres."""
    points = points[np.all(np.isfinite(points), axis=-1)]
    low, high = points.min(axis=0) - pad, points.max(axis=0) + pad
    return (float(low[0]), float(high[0]), float(low[1]), float(high[1]))


def _grid(extent, samples=GRID):
    xs = np.linspace(extent[0], extent[1], samples)
    ys = np.linspace(extent[2], extent[3], samples)
    return np.meshgrid(xs, ys)


def _silhouette(obstacle, plane: tuple[int, int], extent) -> tuple[np.ndarray, ...]:
    """``X, Y`` and the smallest signed distance to the inflated obstacle over the hidden
    coordinates (exact in 2-D, sampled along the hidden axes otherwise)."""
    X, Y = _grid(extent)
    n = obstacle.dimension
    i, j = plane
    single = ObstacleSet([obstacle])
    if n == 2:
        points = np.stack([X, Y], axis=-1) if plane == (0, 1) else np.stack([Y, X], axis=-1)
        return X, Y, single.distance(points)[..., 0]
    hidden = [k for k in range(n) if k not in plane]
    r = obstacle.bounding_radius
    center = obstacle.center
    if len(hidden) == 1:
        samples = np.linspace(-r, r, 41)[:, None]
    else:
        samples = np.random.default_rng(0).uniform(-r, r, (400, len(hidden)))
    points = np.empty((*X.shape, len(samples), n))
    points[..., i] = X[..., None]
    points[..., j] = Y[..., None]
    points[..., hidden] = center[hidden] + samples
    return X, Y, single.distance(points)[..., 0].min(axis=-1)


def draw_obstacles(ax, obstacles: ObstacleSet, extent, plane: tuple[int, int] = (0, 1)) -> None:
    """Obstacle cores filled dark, margin-inflated boundaries dashed (silhouettes in the
    projection of an N-D scene)."""
    for obstacle in obstacles:
        X, Y, distance = _silhouette(obstacle, plane, extent)
        if np.any(distance < 0):
            _draw_obstacle(ax, X, Y, distance, obstacle.margin)


def _draw_obstacle(ax, X, Y, distance, margin: float) -> None:
    """One obstacle from its signed distance on a grid: the core (distance below
    ``-margin``) filled dark, the margin-inflated boundary (distance 0) dashed."""
    ax.contourf(X, Y, distance, levels=[-np.inf, -max(margin, 0.0)], colors=[OBSTACLE],
                alpha=0.85, zorder=2)  # fmt: skip
    if margin > 0:
        ax.contour(X, Y, distance, levels=[0.0], colors=[OBSTACLE], linestyles="--",
                   linewidths=0.8, zorder=2)  # fmt: skip


def draw_field(ax, field, extent, obstacles: ObstacleSet | None) -> None:
    """Streamlines of a 2-D desired velocity (grey), hidden inside obstacles."""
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


def _frame(ax, extent, title, plane=(0, 1)):
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel(f"{_axis_name(plane[0])} [m]")
    ax.set_ylabel(f"{_axis_name(plane[1])} [m]")
    ax.set_title(title)


def _attractor(ax, scene, plane=(0, 1)):
    if scene.dynamics.attractor is not None:
        a = np.asarray(scene.dynamics.attractor, dtype=float)
        ax.plot(
            a[plane[0]],
            a[plane[1]],
            marker="*",
            color="black",
            markersize=12,
            zorder=6,
            linestyle="none",
            label="attractor",
        )


def _panel(ax, scene, obstacles, field, points, plane, title, pad):
    """Background of a trajectory panel: view box, obstacles, streamlines (2-D)."""
    centers = np.array([o.center for o in obstacles]).reshape(-1, scene.dimension)
    anchors = [points[:, list(plane)], centers[:, list(plane)]]
    extent = _extent(np.concatenate(anchors), pad)
    if scene.dimension == 2:
        draw_field(ax, field, extent, obstacles)
    draw_obstacles(ax, obstacles, extent, plane)
    suffix = "" if scene.dimension == 2 else f" ({_axis_name(plane[0])}-{_axis_name(plane[1])}"
    suffix += "" if scene.dimension == 2 else " projection)"
    _frame(ax, extent, title + suffix, plane)
    return extent


def disturbance_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:obstacle_aware_damping_comparison: disturbed and undisturbed paths, pushes."""
    plt = pyplot()
    scene = result.scene
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    views = planes(scene.dimension)
    fig, axes = plt.subplots(1, len(views), figsize=(7.0 * len(views), 5.2), squeeze=False)
    paths = np.concatenate(
        [t.position.reshape(-1, scene.dimension) for t in result.trajectories.values()]
    )
    reference = next(iter(n for n in result.trajectories if n.endswith("/undisturbed")))
    undisturbed = result.trajectories[reference].position
    for ax, plane in zip(axes[0], views, strict=True):
        i, j = plane
        _panel(ax, scene, obstacles, field, paths, plane, scene.title, 0.4)
        for k in range(undisturbed.shape[1]):
            ax.plot(
                undisturbed[:, k, i],
                undisturbed[:, k, j],
                color=UNDISTURBED,
                linestyle=":",
                linewidth=1.4,
                zorder=3,
                label="undisturbed" if k == 0 else None,
            )
        for spec in scene.controllers:
            path = result.trajectories[f"{spec.name}/disturbed"].position
            for k in range(path.shape[1]):
                ax.plot(
                    path[:, k, i],
                    path[:, k, j],
                    color=COLORS.get(spec.name, "k"),
                    linewidth=1.6,
                    zorder=4,
                    label=LABELS.get(spec.name, spec.name) if k == 0 else None,
                )
        for d in scene.disturbances:
            at = undisturbed[d.step, d.start][[i, j]]
            arrow = np.asarray(d.force)[[i, j]] * scene.plant.dt / 10.0  # 0.1 m per N s
            ax.annotate(
                "",
                xy=at + arrow,
                xytext=at,
                zorder=5,
                annotation_clip=False,
                arrowprops=dict(arrowstyle="-|>", color=DISTURBANCE, lw=2.0),
            )
        ax.plot([], [], color=DISTURBANCE, lw=2, label="disturbance impulse (0.1 m per N s)")
        _attractor(ax, scene, plane)
    axes[0, 0].legend(loc="lower right", fontsize=7.5, framealpha=0.9)
    fig.suptitle(f"{scene.title}: dt = {scene.plant.dt:g} s, {scene.plant.integrator} update")
    fig.tight_layout()
    return save_figure(fig, out, scene.name)


def noise_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:velocity_noise / fig:position_noise: example paths, distance, collision rate."""
    plt = pyplot()
    scene = result.scene
    experiment = scene.experiment
    obstacles = scene.build_obstacles()
    field = scene.dynamics.build(obstacles)
    views = planes(scene.dimension)
    if len(views) == 1:
        fig, axes = plt.subplots(
            1, 3, figsize=(13.0, 4.0), gridspec_kw={"width_ratios": [1.25, 1, 1]}
        )
    else:
        fig, grid = plt.subplots(2, 2, figsize=(11.0, 8.0))
        axes = grid.reshape(-1)
    anchors = [np.asarray(scene.start.positions, dtype=float)]
    if scene.dynamics.attractor is not None:
        anchors.append(np.asarray([scene.dynamics.attractor], dtype=float))
    points = np.concatenate(anchors)
    for ax, plane in zip(axes[: len(views)], views, strict=True):
        i, j = plane
        title = f"std {experiment.example_level:g} {experiment.unit}"
        _panel(ax, scene, obstacles, field, points, plane, title, 0.6)
        for name, trajectory in result.trajectories.items():
            if trajectory.position is None:
                continue
            for k in range(trajectory.position.shape[1]):
                ax.plot(
                    trajectory.position[:, k, i],
                    trajectory.position[:, k, j],
                    color=COLORS.get(name, "k"),
                    linewidth=0.9,
                    alpha=0.8,
                    zorder=4,
                    label=LABELS.get(name, name) if k == 0 else None,
                )
        _attractor(ax, scene, plane)
    axes[0].legend(loc="lower left", fontsize=7, framealpha=0.9)
    distance, rate = axes[len(views)], axes[len(views) + 1]
    for spec in scene.controllers:
        rows = [r for r in result.levels if r.controller == spec.name]
        color, label = COLORS.get(spec.name, DARK), LABELS.get(spec.name, spec.name)
        level = np.array([r.level for r in rows])
        distance.fill_between(
            level,
            [r.ci_low for r in rows],
            [r.ci_high for r in rows],
            color=color,
            alpha=0.25,
            linewidth=0,
        )
        distance.plot(
            level, [r.mean for r in rows], marker="o", markersize=3.5, color=color, label=label
        )
        rate.fill_between(
            level,
            [100 * r.rate_low for r in rows],
            [100 * r.rate_high for r in rows],
            color=color,
            alpha=0.2,
            linewidth=0,
        )
        rate.plot(
            level,
            [100 * r.collision_rate for r in rows],
            marker="o",
            markersize=3.5,
            color=color,
            label=label,
        )
    distance.axhline(0.0, color="black", linewidth=0.8)
    for ax in (distance, rate):
        ax.set_xlabel(f"{experiment.noise} noise std [{experiment.unit}]")
    distance.set_ylabel("minimum distance to the surface [m]")
    distance.set_title(f"Mean over {result.epochs} epochs, 95 % bootstrap CI")
    distance.legend(fontsize=7)
    rate.set_ylabel("runs that collide [%]")
    rate.set_ylim(-3, 103)
    rate.set_title("Collision rate, Wilson 95 % interval")
    fig.suptitle(scene.title)
    fig.tight_layout()
    return save_figure(fig, out, scene.name)


def gain_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:discrete_controller_parameters_comparison (and ..._stable): paths, errors."""
    plt = pyplot()
    scene = result.scene
    integrators = sorted(
        {r.integrator for r in result.gains}, key=lambda name: name != scene.plant.integrator
    )
    fig, axes = plt.subplots(
        2, len(integrators), figsize=(5.6 * len(integrators), 8.0), squeeze=False
    )
    field = scene.dynamics.build(scene.build_obstacles())
    factors = sorted({r.factor for r in result.gains})
    plane = planes(scene.dimension)[0]
    for column, integrator in enumerate(integrators):
        ax, err = axes[0, column], axes[1, column]
        finite_paths = []
        for index, factor in enumerate(factors):
            run = next(
                r for r in result.gains if r.integrator == integrator and r.factor == factor
            )
            trajectory = result.trajectories[f"{integrator}/k={factor:g}"]
            path = trajectory.position[:, 0]
            with np.errstate(all="ignore"):
                ok = np.all(np.abs(path) < 1e3, axis=-1)
                desired = np.full(path.shape, np.nan)
                desired[ok] = field.evaluate(np.ascontiguousarray(path[ok]))
                error = np.linalg.norm(trajectory.velocity[:, 0] - desired, axis=-1)
            color = GAIN_COLORS[index % len(GAIN_COLORS)]
            ax.plot(
                *path[ok][:, list(plane)].T,
                color=color,
                linewidth=1.2,
                marker=".",
                markersize=2.5,
                label=f"s = {factor:g} m/dt: {run.behaviour}",
            )
            finite_paths.append(path[ok][: min(len(path), 60)][:, list(plane)])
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
        _attractor(ax, scene, plane)
        ax.set_xlabel(f"{_axis_name(plane[0])} [m]")
        ax.set_ylabel(f"{_axis_name(plane[1])} [m]")
        projection = "" if scene.dimension == 2 else " (projection)"
        ax.set_title(
            f"{scene.title}{projection}\n{integrator} position update, dt = {scene.plant.dt:g} s"
        )
        ax.legend(fontsize=6.5, loc="upper left")
        err.set_xlabel("step")
        err.set_ylabel("velocity error |xdot - f(x)| [m/s]")
        err.set_ylim(1e-17, 1e12)
        err.set_title("Velocity error (log scale)")
        err.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, out, scene.name)


# -- analysis figures of the scene's own controller ------------------------------------


class AnalysisState(NamedTuple):
    """A state of a scene's run at which the analysis figures are drawn."""

    controller: Any
    field: Any
    obstacles: ObstacleSet
    x: np.ndarray
    xdot: np.ndarray
    f: np.ndarray
    label: str
    where: str


def analysis_state(result: SceneResult) -> AnalysisState | None:
    """The closest approach to an obstacle of the scene's obstacle-aware run (its first
    controller if it has none); ``None`` for a scene without controllers or obstacles."""
    scene = result.scene
    obstacles = scene.build_obstacles()
    if not scene.controllers or not len(obstacles):
        return None
    spec = next((s for s in scene.controllers if s.type == "obstacle_aware"), scene.controllers[0])
    controller = spec.build(obstacles)
    field = scene.dynamics.build(obstacles)
    trajectory = result.trajectories.get(spec.name)
    if trajectory is None:
        trajectory = result.trajectories.get(f"{spec.name}/disturbed")
    x = np.asarray(scene.start.positions[0], dtype=float)
    xdot = np.zeros_like(x)
    where = "start"
    if trajectory is not None and trajectory.position is not None:
        positions = trajectory.position.reshape(-1, scene.dimension)
        velocities = trajectory.velocity.reshape(-1, scene.dimension)
        finite = np.all(np.isfinite(positions), axis=-1)
        if finite.any():
            distance = np.full(len(positions), np.inf)
            distance[finite] = obstacles.min_distance(np.ascontiguousarray(positions[finite]))
            k = int(np.argmin(distance))
            x, xdot = positions[k].copy(), velocities[k].copy()
            where = f"closest approach, {distance[k]:+.3f} m from the surface"
    f = np.asarray(field(x), dtype=float)
    label = LABELS.get(spec.name, spec.label)
    return AnalysisState(controller, field, obstacles, x, xdot, f, label, where)


def _plane_basis(state: AnalysisState) -> np.ndarray:
    """``(N, 2)``: the world axes x, y for a 2-D scene, else an orthonormal basis of the
    plane spanned by ``f`` and the averaged normal at ``x``."""
    n = state.x.shape[0]
    if n == 2:
        return np.eye(2)
    closest = int(np.argmin(state.obstacles.distance(state.x)))
    normal = state.obstacles.normal(state.x)[closest]
    first = state.f if np.linalg.norm(state.f) > 1e-9 else normal
    return orthonormal_basis(first, normal)[:, :2]


def _fmt_point(x: np.ndarray) -> str:
    return "(" + ", ".join(f"{v:.2f}" for v in x) + ") m"


def passivity_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:passivity_analysis for the scene: the non-passive region ``{v : v^T D (v - f)
    < 0}`` for ``D = I`` and for the scene controller's ``D`` at its closest approach."""
    state = analysis_state(result)
    if state is None:
        return []
    plt = pyplot()
    basis = _plane_basis(state)
    f2 = basis.T @ state.f
    scale = max(1.3 * float(np.linalg.norm(state.f)), 1e-3)
    a, b = np.meshgrid(
        np.linspace(-scale, scale * 1.4, 300), np.linspace(-scale, scale * 1.4, 300)
    )
    plane = np.stack([a, b], -1) @ basis.T
    damping = np.asarray(state.controller.damping(state.x, state.xdot, state.f))
    regions = [
        ("D = I (lemma:passivity)", np.eye(state.x.shape[0])),
        (f"{state.label}: D at x", damping),
    ]
    fig, axes = plt.subplots(1, 2, figsize=(9.5, 4.4))
    for ax, (title, d) in zip(axes, regions, strict=True):
        inside = non_passive_region(d, state.f).contains(plane)
        margin = passivity_margin(
            plane,
            np.broadcast_to(d, (*plane.shape, d.shape[-1])),
            np.broadcast_to(state.f, plane.shape),
        )
        if inside.any():
            ax.contourf(a, b, inside, levels=[0.5, 1.5], colors=[YELLOW], alpha=0.6)
            ax.contour(a, b, margin, levels=[0.0], colors="black", linewidths=1.2)
        ax.plot([], [], color="black", linewidth=1.2, label="xdot^T D (xdot - f) = 0")
        ax.add_patch(
            plt.Circle(
                (0, 0),
                np.linalg.norm(state.f),
                fill=False,
                linestyle="--",
                color=UNDISTURBED,
                label="|xdot| = |f|",
            )
        )
        ax.annotate("", xy=f2, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color=OURS, lw=2))
        ax.text(*(f2 * 1.04), "f", color=OURS)
        ax.plot([], [], color=YELLOW, lw=6, alpha=0.6, label="non-passive region")
        ax.set_aspect("equal")
        ax.set_xlim(a.min(), a.max())
        ax.set_ylim(b.min(), b.max())
        names = ("x", "y") if state.x.shape[0] == 2 else ("along f", "along n (normal part)")
        ax.set_xlabel(f"velocity {names[0]} [m/s]")
        ax.set_ylabel(f"velocity {names[1]} [m/s]")
        ax.set_title(title, fontsize=8.5)
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle(
        f"{result.scene.title}: non-passive region at x = {_fmt_point(state.x)} ({state.where})",
        fontsize=9,
    )
    fig.tight_layout()
    return save_figure(fig, out, f"{result.scene.name}_passivity_region")


def damping_basis_figure(result: SceneResult, out: Path) -> list[Path]:
    """fig:damping_basis_construction for the scene: ``q_1^f``, ``q_1^o``, ``q_2^o`` and
    ``D`` at the closest approach of its obstacle-aware run (none without one)."""
    state = analysis_state(result)
    if state is None or not isinstance(state.controller, ObstacleAwareController):
        return []
    plt = pyplot()
    diag = state.controller.diagnostics(state.x, state.xdot, state.f)
    basis = _plane_basis(state)
    q = orthonormal_basis(diag.normal_direction, diag.velocity_direction)
    radius = max(o.bounding_radius for o in state.obstacles)
    half = 1.2 * radius + 0.5
    a, b = np.meshgrid(np.linspace(-half, half, GRID), np.linspace(-half, half, GRID))
    points = state.x + np.stack([a, b], -1) @ basis.T
    fig, ax = plt.subplots(figsize=(6.0, 4.8))
    distance = state.obstacles.distance(points)
    for k, obstacle in enumerate(state.obstacles):
        _draw_obstacle(ax, a, b, distance[..., k], obstacle.margin)
    velocity = state.field(points[::8, ::8]) @ basis
    ax.quiver(
        a[::8, ::8],
        b[::8, ::8],
        velocity[..., 0],
        velocity[..., 1],
        color="#BBBBBB",
        zorder=1,
        width=0.003,
    )
    scale = 0.35 * half
    for vector, color, label in (
        (diag.velocity_direction, BASELINE, "q_1^f = f / |f|"),
        (q[:, 0], OURS, "q_1^o = n / |n|"),
        (q[:, 1], GREEN, "q_2^o ∝ q_1^f - p q_1^o"),
    ):
        tip = scale * (basis.T @ vector)
        ax.annotate(
            "",
            xy=tip,
            xytext=(0, 0),
            zorder=6,
            arrowprops=dict(arrowstyle="-|>", color=color, lw=2.2),
        )
        ax.plot([], [], color=color, lw=2.2, label=label)
    eigenvalues, vectors = np.linalg.eigh(basis.T @ diag.damping @ basis)
    angle = np.linspace(0, 2 * np.pi, 100)
    ellipse = (
        np.stack([np.cos(angle), np.sin(angle)], -1) * (eigenvalues / eigenvalues.max())
    ) @ vectors.T
    ax.plot(
        *(0.8 * scale * ellipse).T, color="black", linewidth=0.9, label="D (scaled principal axes)"
    )
    ax.plot(0, 0, "ko", markersize=4)
    ax.set_aspect("equal")
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    names = ("x - x0", "y - y0") if state.x.shape[0] == 2 else ("along f", "along n (part ⊥ f)")
    ax.set_xlabel(f"{names[0]} [m]")
    ax.set_ylabel(f"{names[1]} [m]")
    weight = float(diag.danger_weight)
    ax.set_title(
        f"{result.scene.title}: damping bases at x0 = {_fmt_point(state.x)}\n"
        f"({state.where}), w = {weight:.2f}",
        fontsize=8.5,
    )
    ax.legend(fontsize=7, loc="lower right", framealpha=0.9)
    return save_figure(fig, out, f"{result.scene.name}_damping_basis")


def scene_figures(result: SceneResult, out: Path) -> list[Path]:
    """All figures of one scene result, in any dimension."""
    kind = result.scene.experiment.kind
    draw = {
        "disturbance": disturbance_figure,
        "noise_sweep": noise_figure,
        "gain_sweep": gain_figure,
    }[kind]
    return [
        *draw(result, out),
        *passivity_figure(result, out),
        *damping_basis_figure(result, out),
    ]
