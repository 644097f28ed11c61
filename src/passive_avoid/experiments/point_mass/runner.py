"""Run a scene as one batched Monte-Carlo simulation per controller.

* ``disturbance``: every controller with and without the scene's impulses (one run each);
* ``noise_sweep``: every noise level x epoch of a controller in a single
  :func:`~passive_avoid.simulate` call (one agent per run); both controllers use the same
  seed, so they see the same noise sequences (common random numbers);
* ``gain_sweep``: the velocity-preserving baseline with damping ``k m / dt`` for every
  factor ``k`` (beyond the discrete-time bound on purpose).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ...analysis import discrete_stability
from ...avoidance import LinearAttractor, ModulationAvoider, RotatedLinear
from ...control import VelocityPreservingController
from ...plants import PointMass
from ...simulation import Impulse, Trajectory, simulate
from ..reporting.runs import RunTable
from ..reporting.statistics import summarize, wilson_interval
from ..scenes import Scene
from .metrics import (
    OPEN_ORBIT,
    PERIOD_TOLERANCE,
    SETTLE_TOLERANCE,
    ErrorMetrics,
    OrbitMetrics,
    error_metrics,
    orbit_metrics,
    run_metrics,
)

#: Runs kept with full states per (controller, level) for the example-trajectory panels.
EXAMPLE_RUNS = 10

Progress = Callable[[int], None]

#: Columns of the run table (and of ``data/<scene>.csv``) by experiment kind.
RUN_COLUMNS = {
    "disturbance": ("scene", "controller", "condition", "start", "start_label", "epoch", "seed",
                    "min_distance", "collided", "max_force", "final_distance", "closest_time"),
    "noise_sweep": ("scene", "controller", "noise", "level", "epoch", "seed", "min_distance",
                    "collided", "max_force", "final_distance", "closest_time"),
    "gain_sweep": ("scene", "controller", "integrator", "gain_factor", "s_follow", "s_compliant",
                   "spectral_radius", "initial_error", "error_after_one_step", "final_error",
                   "final_apparent_error", "final_distance", "behaviour", "error_growth",
                   "error_alternation", "bounded", "orbit_spread", "orbit_period", "orbit_closure",
                   "tail_distance_min", "tail_distance_max", "settle_step"),
}  # fmt: skip


class LevelSummary(NamedTuple):
    """Statistics of the minimum distance over the runs of one controller and level."""

    controller: str
    level: float
    n: int
    mean: float
    std: float
    ci_low: float
    ci_high: float
    collisions: int
    collision_rate: float
    rate_low: float
    rate_high: float
    mean_max_force: float


class GainRun(NamedTuple):
    """One run of a gain sweep (discrete-time scenes); errors in m/s, distances in m.

    ``error_growth`` and ``error_alternation`` are :class:`~.metrics.ErrorMetrics` of
    the velocity error; ``bounded`` to ``settle_step`` the :class:`~.metrics.OrbitMetrics`
    of the positions (``tail_distance`` split into its min and max).
    """

    integrator: str
    factor: float
    s_follow: float
    s_compliant: float
    spectral_radius: float
    initial_error: float
    error_after_one_step: float
    final_error: float
    final_apparent_error: float
    final_distance: float
    behaviour: str
    error_growth: float = float("nan")
    error_alternation: float = float("nan")
    bounded: bool = True
    orbit_spread: float = float("nan")
    orbit_period: int = 0
    orbit_closure: float = float("inf")
    tail_distance_min: float = float("nan")
    tail_distance_max: float = float("nan")
    settle_step: int = -1


class SceneResult(NamedTuple):
    """Everything a scene run produced.

    Attributes:
        scene: The scene that was run.
        runs: One row per run (see ``docs/results.md`` for the columns).
        levels: Per (controller, level) statistics (noise sweeps and disturbances).
        gains: Per factor results (gain sweeps).
        trajectories: Example trajectories for the figures, by label.
        epochs: Epochs per noise level.
        seed: Seed of the noise.
        elapsed: Wall time of the simulations [s].
    """

    scene: Scene
    runs: RunTable
    levels: list[LevelSummary]
    gains: list[GainRun]
    trajectories: dict[str, Trajectory]
    epochs: int
    seed: int
    elapsed: float


def _attractor(scene: Scene) -> np.ndarray | None:
    if scene.dynamics.attractor is None:
        return None
    return np.array(scene.dynamics.attractor)


def total_steps(scene: Scene, epochs: int) -> int:
    """Simulation steps :func:`run_scene` performs (for progress bars)."""
    kind = scene.experiment.kind
    if kind == "disturbance":
        return 2 * len(scene.controllers) * scene.plant.steps
    if kind == "noise_sweep":
        return len(scene.controllers) * scene.plant.steps
    integrators = scene.experiment.integrators or (scene.plant.integrator,)
    return len(integrators) * len(scene.experiment.gain_factors) * scene.plant.steps


def _ticker(progress: Progress | None):
    if progress is None:
        return None
    return lambda step, steps: progress(1)


def _simulate(scene: Scene, spec, x0, v0, seed: int, progress: Progress | None, **options):
    """One batched run of controller ``spec`` in a fresh copy of the scene."""
    obstacles = scene.build_obstacles()
    return simulate(
        spec.build(obstacles),
        scene.dynamics.build(obstacles),
        scene.build_plant(),
        x0,
        v0,
        steps=scene.plant.steps,
        obstacles=obstacles,
        seed=seed,
        progress=_ticker(progress),
        **options,
    )


def _level_summary(controller: str, level: float, metrics_rows, seed: int) -> LevelSummary:
    distances, collided, forces = metrics_rows
    stats = summarize(distances, seed=seed)
    hits = int(np.count_nonzero(collided))
    rate = wilson_interval(hits, len(distances))
    return LevelSummary(
        controller,
        float(level),
        stats.n,
        stats.mean,
        stats.std,
        stats.ci.low,
        stats.ci.high,
        hits,
        hits / max(len(distances), 1),
        rate.low,
        rate.high,
        float(np.mean(forces)),
    )


def _disturbance(scene: Scene, seed: int, progress: Progress | None) -> SceneResult:
    starts = np.array(scene.start.positions)
    velocities = None if scene.start.velocities is None else np.array(scene.start.velocities)
    count, dim = starts.shape
    forces = np.zeros((scene.plant.steps, count, dim))
    for disturbance in scene.disturbances:
        forces[disturbance.step, disturbance.start] += disturbance.force
    impulses = [
        Impulse(step, forces[step]) for step in np.unique([d.step for d in scene.disturbances])
    ]
    attractor = _attractor(scene)
    columns: dict[str, list[Any]] = {k: [] for k in RUN_COLUMNS["disturbance"]}
    levels, trajectories = [], {}
    labels = scene.start.labels or tuple(f"start {i}" for i in range(count))
    for spec in scene.controllers:
        for condition, kicks in (("disturbed", impulses), ("undisturbed", [])):
            result = _simulate(scene, spec, starts, velocities, seed, progress, impulses=kicks)
            trajectories[f"{spec.name}/{condition}"] = result
            metrics = run_metrics(result, attractor)
            for i in range(count):
                for key, value in (
                    ("scene", scene.name),
                    ("controller", spec.name),
                    ("condition", condition),
                    ("start", i),
                    ("start_label", labels[i]),
                    ("epoch", 0),
                    ("seed", seed),
                    ("min_distance", metrics.min_distance[i]),
                    ("collided", metrics.collided[i]),
                    ("max_force", metrics.max_force[i]),
                    ("final_distance", metrics.final_distance[i]),
                    ("closest_time", metrics.closest_time[i]),
                ):
                    columns[key].append(value)
                if condition == "disturbed":
                    levels.append(
                        _level_summary(
                            spec.name,
                            i,
                            (
                                [metrics.min_distance[i]],
                                [metrics.collided[i]],
                                [metrics.max_force[i]],
                            ),
                            seed,
                        )
                    )
    return SceneResult(scene, RunTable(columns), levels, [], trajectories, 1, seed, 0.0)


def noise_sweep_runs(
    scene: Scene,
    epochs: int,
    seed: int,
    progress: Progress | None = None,
    *,
    examples: int = EXAMPLE_RUNS,
) -> tuple[RunTable, dict[str, Trajectory]]:
    """The run table of a ``noise_sweep`` scene: every level x epoch of each controller
    in one batched :func:`~passive_avoid.simulate` call with ``seed`` (all controllers see
    the same noise), and the trajectories with the states of the first ``examples`` runs
    at the scene's example level."""
    experiment = scene.experiment
    levels_array = np.array(experiment.levels)
    runs = len(levels_array) * epochs
    level_of_run = np.repeat(levels_array, epochs)
    epoch_of_run = np.tile(np.arange(epochs), len(levels_array))
    start = np.array(scene.start.positions[0])
    x0 = np.tile(start, (runs, 1))
    v0 = None if scene.start.velocities is None else np.array(scene.start.velocities[0])
    example = int(np.flatnonzero(levels_array == experiment.example_level)[0])
    keep = example * epochs + np.arange(min(epochs, examples))
    attractor = _attractor(scene)
    noise = {f"{experiment.noise}_noise": level_of_run}
    tables, trajectories = [], {}
    for spec in scene.controllers:
        result = _simulate(scene, spec, x0, v0, seed, progress, store_states=keep, **noise)
        trajectories[spec.name] = result
        metrics = run_metrics(result, attractor)
        tables.append(
            RunTable(
                {
                    "scene": np.full(runs, scene.name),
                    "controller": np.full(runs, spec.name),
                    "noise": np.full(runs, experiment.noise),
                    "level": level_of_run,
                    "epoch": epoch_of_run,
                    "seed": np.full(runs, seed),
                    "min_distance": metrics.min_distance,
                    "collided": metrics.collided,
                    "max_force": metrics.max_force,
                    "final_distance": metrics.final_distance,
                    "closest_time": metrics.closest_time,
                }
            )
        )
    return RunTable.concat(tables), trajectories


def _noise_sweep(scene: Scene, epochs: int, seed: int, progress: Progress | None) -> SceneResult:
    runs, trajectories = noise_sweep_runs(scene, epochs, seed, progress)
    summaries = []
    for spec in scene.controllers:
        for index, level in enumerate(scene.experiment.levels):
            rows = runs.where(controller=spec.name, level=level)
            summaries.append(
                _level_summary(
                    spec.name,
                    level,
                    (runs["min_distance"][rows], runs["collided"][rows], runs["max_force"][rows]),
                    seed + index,
                )
            )
    return SceneResult(scene, runs, summaries, [], trajectories, epochs, seed, 0.0)


def _errors(field, trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """Velocity error vectors ``xdot - f(x)`` ``(T + 1, N)`` and the norm of the error
    visible in the positions, ``|(x_{t+1} - x_t) / dt - f(x_t)|`` ``(T,)``, along a
    single-agent trajectory (inf where the run has diverged)."""
    with np.errstate(all="ignore"):
        positions = trajectory.position[:, 0]
        velocities = trajectory.velocity[:, 0]
        ok = np.all(np.abs(positions) < 1e100, axis=-1) & np.all(
            np.abs(velocities) < 1e100, axis=-1
        )
        desired = np.full(positions.shape, np.nan)
        if ok.any():
            desired[ok] = field.evaluate(np.ascontiguousarray(positions[ok]))
        error = velocities - desired
        dt = trajectory.time[1] - trajectory.time[0]
        apparent = np.linalg.norm(np.diff(positions, axis=0) / dt - desired[:-1], axis=-1)
    error = np.where(np.isfinite(error), error, np.inf)
    return error, np.where(np.isfinite(apparent), apparent, np.inf)


def _behaviour(
    error: np.ndarray, errors: ErrorMetrics, orbit: OrbitMetrics, has_attractor: bool
) -> str:
    """A label of a gain-sweep run for the tables and figures (the claims use the
    numbers, not this label)."""
    initial = max(error[0], 1e-12)
    if not orbit.bounded or not np.isfinite(errors.growth) or error[-1] > 1e3 * initial:
        return "diverges"
    if has_attractor:
        if orbit.settle_step >= 0:
            return f"converges (within {SETTLE_TOLERANCE:g} m from step {orbit.settle_step})"
        if orbit.period:
            return f"limit cycle (period {orbit.period} steps)"
        if orbit.closure <= PERIOD_TOLERANCE:
            return "limit cycle (closed orbit)"
        if orbit.closure <= OPEN_ORBIT:
            return "bounded, nearly closed orbit"
        return "bounded, does not settle"
    if error[1] < 1e-9 * initial:
        return "deadbeat (corrected in one step)"
    if error[-1] < 1e-6 * initial:
        return "converges"
    if error[-1] > 0.5 * initial:
        return "oscillates without decaying"
    return "decays slowly"


def _gain_sweep(scene: Scene, seed: int, progress: Progress | None) -> SceneResult:
    experiment = scene.experiment
    start = np.array(scene.start.positions[0])
    v0 = None if scene.start.velocities is None else np.array(scene.start.velocities[0])
    field = scene.dynamics.build(scene.build_obstacles())
    attractor = _attractor(scene)
    has_attractor = isinstance(field, LinearAttractor | RotatedLinear | ModulationAvoider)
    gains, trajectories = [], {}
    columns: dict[str, list[Any]] = {k: [] for k in RUN_COLUMNS["gain_sweep"]}
    for integrator in experiment.integrators or (scene.plant.integrator,):
        plant = PointMass(scene.plant.mass, scene.plant.dt, integrator)
        scale = plant.smallest_mass / plant.dt
        for factor in experiment.gain_factors:
            s_f = experiment.follow_factor * factor * scale
            s_c = experiment.compliant_factor * factor * scale
            controller = VelocityPreservingController(s_f, s_c)
            with np.errstate(all="ignore"):
                result = simulate(
                    controller,
                    field,
                    plant,
                    start,
                    v0,
                    steps=scene.plant.steps,
                    allow_unstable=True,
                    seed=seed,
                    progress=_ticker(progress),
                )
            trajectories[f"{integrator}/k={factor:g}"] = result
            error_vectors, apparent = _errors(field, result)
            with np.errstate(all="ignore"):
                error = np.linalg.norm(error_vectors, axis=-1)
            errors = error_metrics(error_vectors)
            orbit = orbit_metrics(result.position[:, 0], attractor)
            with np.errstate(all="ignore"):
                final = (
                    float(np.linalg.norm(result.final_position[0] - attractor))
                    if attractor is not None
                    else float("nan")
                )
            radius = discrete_stability((s_f, s_c), plant.mass, plant.dt).spectral_radius
            run = GainRun(
                integrator,
                float(factor),
                s_f,
                s_c,
                radius,
                float(error[0]),
                float(error[1]),
                float(error[-1]),
                float(apparent[-1]),
                final,
                _behaviour(error, errors, orbit, has_attractor),
                errors.growth,
                errors.alternation,
                orbit.bounded,
                orbit.spread,
                orbit.period,
                orbit.closure,
                *orbit.tail_distance,
                orbit.settle_step,
            )
            gains.append(run)
            for key, value in zip(columns, (scene.name, "baseline", *run), strict=True):
                columns[key].append(value)
    return SceneResult(scene, RunTable(columns), [], gains, trajectories, 1, seed, 0.0)


def run_scene(
    scene: Scene, epochs: int = 10, seed: int = 0, progress: Progress | None = None
) -> SceneResult:
    """Run ``scene``; ``epochs`` applies to noise sweeps; ``progress(n)`` counts steps."""
    started = time.perf_counter()
    kind = scene.experiment.kind
    if kind == "disturbance":
        result = _disturbance(scene, seed, progress)
    elif kind == "noise_sweep":
        result = _noise_sweep(scene, int(epochs), seed, progress)
    else:
        result = _gain_sweep(scene, seed, progress)
    return result._replace(elapsed=time.perf_counter() - started)
