"""The moving-obstacle study (beyond the paper): batched runs and per-run metrics.

The scene (``scenes/moving_obstacles.toml``) is a point-mass noise sweep whose obstacles
follow linear paths (:class:`~passive_avoid.obstacles.LinearMotion`). The study runs

* **main**: every controller of the scene at every obstacle speed of
  :attr:`StudySpec.speeds` (each path's direction kept, its speed set) and every noise level
  of the scene (``[experiment] levels``: without and with velocity noise);
* **gamma_critical**: the obstacle-aware controller(s) with the other values of
  :attr:`StudySpec.gamma_criticals`, at the noisy level;
* **distance_scaling**: every controller with the other values of
  :attr:`StudySpec.distance_scalings` (``R0`` of every obstacle), at the noisy level.

Every batch has ``epochs`` runs from starts drawn uniformly in a box about the scene's
start (the same starts for every batch) and the same noise seed: every controller, speed
and parameter sees the same starts and the same noise sequences (common random numbers),
so differences between batches are paired run by run.

Per run the metrics of the paper's sweeps (minimum distance, collision, maximum force,
final distance, time of closest approach) and those of the guarantees
(``docs/moving_obstacles.md``): the largest desired speed ``|f|`` and its ratio to the
bound of :func:`~passive_avoid.analysis.desired_speed_bound` with and without the
obstacles' speed, the largest speed of the agent, the energy the control force injects and
its net work (world frame), the share of steps in which it injects energy, and the largest
error of the discrete energy balance (runs without noise).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from ...analysis import desired_speed_bound
from ...exceptions import SceneError
from ...simulation import Trajectory, simulate
from ..point_mass.metrics import run_metrics
from ..reporting.runs import RunTable
from ..scenes import Scene, load_scene, with_values
from ..verify.energy import energy_balance_error

#: The built-in scene of the study.
MOVING_SCENE = "moving_obstacles"
#: Obstacle speeds of the study [m/s].
SPEEDS = (0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5)
#: Speeds whose example trajectories the figures show [m/s].
EXAMPLE_SPEEDS = (0.0, 0.75, 1.5)
#: Example runs kept per (controller, level, speed) for the figures.
EXAMPLE_RUNS = 4

MAIN, GAMMA, SCALING = "main", "gamma_critical", "distance_scaling"

#: Columns of ``data/moving_obstacles.csv`` (documented in docs/moving_obstacles.md).
RUN_COLUMNS = (
    "scene",
    "part",
    "controller",
    "noise",
    "level",
    "speed",
    "gamma_critical",
    "distance_scaling",
    "epoch",
    "seed",
    "start_x",
    "start_y",
    "min_distance",
    "collided",
    "max_force",
    "final_distance",
    "closest_time",
    "max_desired_speed",
    "bound_ratio",
    "static_bound_ratio",
    "max_speed",
    "injected_energy",
    "controller_work",
    "injecting_share",
    "energy_balance_error",
)

Progress = Callable[[int], None]


class StudySpec(NamedTuple):
    """The study's sweep (its scene holds everything else).

    Attributes:
        speeds: Obstacle speeds [m/s] (every linear path's speed; its direction kept).
        start_spread: Half-widths of the uniform box of starts about the scene's start [m],
            one per axis.
        gamma_criticals: ``Gamma_crit`` of the obstacle-aware controller in the analysis
            (the scene's own value comes from the main runs).
        distance_scalings: ``R0`` of every obstacle in the analysis [m] (likewise).
    """

    speeds: tuple[float, ...] = SPEEDS
    start_spread: tuple[float, ...] = (0.25, 0.25)
    gamma_criticals: tuple[float, ...] = (1.5, 2.0, 3.0)
    distance_scalings: tuple[float, ...] = (0.5, 1.0)


#: The study's sweep as run by ``passive-avoid reproduce``.
DEFAULT_STUDY = StudySpec()


class Batch(NamedTuple):
    """One simulated batch (``epochs`` runs)."""

    part: str
    controller: str
    level: float
    speed: float
    gamma_critical: float
    distance_scaling: float


class Example(NamedTuple):
    """Stored runs of one batch for the figures: positions ``(T + 1, R, N)`` [m] and the
    obstacles' centers ``(T + 1, K, N)`` [m]."""

    position: np.ndarray
    obstacle_centers: np.ndarray


class MovingResult(NamedTuple):
    """Everything the study produced.

    Attributes:
        scene: The scene (speeds applied per batch).
        spec: The sweep.
        runs: One row per run (:data:`RUN_COLUMNS`).
        starts: The starts of every batch, ``(epochs, N)`` [m].
        examples: Example runs by ``(controller, level, speed)`` (main part).
        epochs: Runs per batch.
        seed: Noise seed (the starts come from its first spawned child).
        elapsed: Wall time [s].
    """

    scene: Scene
    spec: StudySpec
    runs: RunTable
    starts: np.ndarray
    examples: dict[tuple[str, float, float], Example]
    epochs: int
    seed: int
    elapsed: float

    @property
    def levels(self) -> tuple[float, ...]:
        """The scene's velocity-noise levels [m/s]."""
        return tuple(self.scene.experiment.levels)

    @property
    def noisy_level(self) -> float:
        """The largest noise level (the analysis runs at it) [m/s]."""
        return max(self.levels)

    @property
    def controllers(self) -> tuple[str, ...]:
        return tuple(part.name for part in self.scene.controllers)

    @property
    def obstacle_aware(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.scene.controllers if p.type == "obstacle_aware")

    def batch(self, **conditions: Any) -> dict[str, np.ndarray]:
        """The columns of the rows that match ``conditions`` (floats compared with
        ``isclose``), ordered by epoch."""
        mask = np.ones(len(self.runs), dtype=bool)
        for name, value in conditions.items():
            column = self.runs[name]
            if isinstance(value, float):
                mask &= np.isclose(column.astype(float), value, equal_nan=True)
            else:
                mask &= column == value
        order = np.argsort(self.runs["epoch"][mask], kind="stable")
        return {name: self.runs[name][mask][order] for name in self.runs.names}


def load_study_scene() -> Scene:
    """The built-in scene of the study."""
    return load_scene(MOVING_SCENE)


def _linear_paths(scene: Scene) -> dict[int, np.ndarray]:
    """Unit directions of the obstacles' linear paths, by obstacle index."""
    directions = {}
    for index, table in enumerate(scene.obstacles):
        motion = table.data.get("motion")
        if motion is None:
            continue
        if not isinstance(motion, dict) or motion.get("type") != "linear":
            raise SceneError(
                f"{scene.source}: 'obstacles[{index}].motion' the speed sweep sets the speed "
                "of linear paths only (type = 'linear')"
            )
        velocity = np.asarray(motion.get("velocity"), dtype=float)
        norm = float(np.linalg.norm(velocity))
        if norm == 0:
            raise SceneError(
                f"{scene.source}: 'obstacles[{index}].motion.velocity' must be non-zero: it "
                "gives the path's direction"
            )
        directions[index] = velocity / norm
    if not directions:
        raise SceneError(f"{scene.source}: the speed sweep needs obstacles with a 'motion'")
    return directions


def at_speed(scene: Scene, speed: float, changes: dict[str, Any] | None = None) -> Scene:
    """``scene`` with every linear path at ``speed`` [m/s] (direction kept) and the other
    ``changes`` (key paths, as :func:`~passive_avoid.experiments.scenes.with_values`)."""
    values = {
        f"obstacles[{i}].motion.velocity": (speed * u).tolist()
        for i, u in _linear_paths(scene).items()
    }
    return with_values(scene, {**values, **(changes or {})})


def draw_starts(scene: Scene, spec: StudySpec, epochs: int, seed: int) -> np.ndarray:
    """``epochs`` starts uniform in the box ``start +- start_spread`` ``(epochs, N)``."""
    start = np.array(scene.start.positions[0])
    spread = np.broadcast_to(np.asarray(spec.start_spread, dtype=float), start.shape)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    return start + rng.uniform(-1.0, 1.0, (epochs, start.size)) * spread


def _batches(scene: Scene, spec: StudySpec) -> list[Batch]:
    levels = tuple(scene.experiment.levels)
    noisy = max(levels)
    aware = {p.name for p in scene.controllers if p.type == "obstacle_aware"}
    own_r0 = float(scene.build_obstacles()[0].distance_scaling)
    own_gamma = {
        p.name: float(p.build(scene.build_obstacles()).gamma_critical)
        for p in scene.controllers
        if p.name in aware
    }
    batches = []
    for speed in spec.speeds:
        for part in scene.controllers:
            gamma = own_gamma.get(part.name, math.nan)
            for level in levels:
                batches.append(Batch(MAIN, part.name, level, speed, gamma, own_r0))
            for value in spec.gamma_criticals:
                if part.name in aware and not math.isclose(value, gamma):
                    batches.append(Batch(GAMMA, part.name, noisy, speed, value, own_r0))
            for value in spec.distance_scalings:
                if not math.isclose(value, own_r0):
                    batches.append(Batch(SCALING, part.name, noisy, speed, gamma, value))
    return batches


def total_steps(scene: Scene, spec: StudySpec = DEFAULT_STUDY) -> int:
    """Simulation steps :func:`run_moving_study` performs (for progress bars)."""
    return len(_batches(scene, spec)) * scene.plant.steps


def _batch_scene(scene: Scene, batch: Batch) -> Scene:
    changes: dict[str, Any] = {}
    if batch.part == GAMMA:
        changes[f"controllers.{batch.controller}.gamma_critical"] = batch.gamma_critical
    if batch.part == SCALING:
        changes["obstacles[*].distance_scaling"] = batch.distance_scaling
    return at_speed(scene, batch.speed, changes)


class _Guarantees(NamedTuple):
    max_desired_speed: np.ndarray
    bound_ratio: np.ndarray
    static_bound_ratio: np.ndarray


def _ratio(speed: np.ndarray, bound: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(speed > 0, speed / bound, 0.0)


def _guarantees(scene: Scene, trajectory: Trajectory, field: Any) -> _Guarantees:
    """``|f|`` along every run against :func:`desired_speed_bound` at each state: the
    obstacles replayed on their paths (a fresh set, stepped like the simulation's)."""
    obstacles = scene.build_obstacles()
    base = getattr(field, "base", field)
    positions, desired = trajectory.position, trajectory.desired_velocity
    steps, runs = desired.shape[:2]
    ratio, static = np.zeros(runs), np.zeros(runs)
    speed = np.linalg.norm(desired, axis=-1)
    for t in range(steps):
        x = positions[t]
        geometry = obstacles.evaluate(x)
        alignment = np.einsum("bki,bki->bk", geometry.reference_direction, geometry.normal)
        alignment = np.clip(alignment.min(axis=-1), 1e-12, 1.0)
        body = np.linalg.norm(obstacles.velocity(x), axis=-1).max(axis=-1)
        base_speed = np.linalg.norm(base(x), axis=-1)
        ratio = np.maximum(
            ratio, _ratio(speed[t], desired_speed_bound(base_speed, body, alignment))
        )
        static = np.maximum(
            static, _ratio(speed[t], desired_speed_bound(base_speed, 0.0, alignment))
        )
        obstacles.step(scene.plant.dt)
    return _Guarantees(speed.max(axis=0), ratio, static)


def _energy(scene: Scene, trajectory: Trajectory, level: float) -> dict[str, np.ndarray]:
    """The control force's power ``xdot . F`` (world frame) summed into the injected
    energy, the net work and the share of injecting steps; the energy balance without
    noise (with noise the velocity's random kicks are inputs the record does not hold)."""
    dt = scene.plant.dt
    velocity, force = trajectory.velocity, trajectory.force
    power = np.einsum("tbi,tbi->tb", velocity[:-1], force)
    runs = power.shape[1]
    mass = np.asarray(scene.plant.mass, dtype=float)
    if level == 0 and mass.ndim == 0:
        balance = energy_balance_error(velocity[:-1], force, velocity[1:], float(mass), dt)
        balance = balance.max(axis=0)
    else:
        balance = np.full(runs, np.nan)
    return {
        "max_speed": np.linalg.norm(velocity, axis=-1).max(axis=0),
        "injected_energy": dt * np.maximum(power, 0.0).sum(axis=0),
        "controller_work": dt * power.sum(axis=0),
        "injecting_share": np.mean(power > 0.0, axis=0),
        "energy_balance_error": balance,
    }


def _example(scene: Scene, trajectory: Trajectory) -> Example:
    obstacles = scene.build_obstacles()
    times = trajectory.time
    centers = np.stack(
        [
            o.center_at(times) if o.motion is not None else np.tile(o.center, (times.size, 1))
            for o in obstacles
        ],
        axis=1,
    )
    return Example(np.array(trajectory.position[:, :EXAMPLE_RUNS]), centers)


def _run_batch(scene: Scene, batch: Batch, starts: np.ndarray, seed: int, progress):
    variant = _batch_scene(scene, batch)
    obstacles = variant.build_obstacles()
    field = variant.dynamics.build(obstacles)
    detailed = batch.part == MAIN
    trajectory = simulate(
        variant.controller(batch.controller).build(obstacles),
        field,
        variant.build_plant(),
        starts,
        None if variant.start.velocities is None else np.array(variant.start.velocities[0]),
        steps=variant.plant.steps,
        obstacles=obstacles,
        velocity_noise=batch.level,
        seed=seed,
        store_states=detailed,
        progress=None if progress is None else (lambda step, steps: progress(1)),
    )
    attractor = variant.dynamics.attractor
    metrics = run_metrics(trajectory, None if attractor is None else np.array(attractor))
    runs = starts.shape[0]
    columns: dict[str, Any] = {
        "scene": np.full(runs, scene.name),
        "part": np.full(runs, batch.part),
        "controller": np.full(runs, batch.controller),
        "noise": np.full(runs, "velocity"),
        "level": np.full(runs, batch.level),
        "speed": np.full(runs, batch.speed),
        "gamma_critical": np.full(runs, batch.gamma_critical),
        "distance_scaling": np.full(runs, batch.distance_scaling),
        "epoch": np.arange(runs),
        "seed": np.full(runs, seed),
        "start_x": starts[:, 0],
        "start_y": starts[:, 1] if starts.shape[1] > 1 else np.zeros(runs),
        **metrics._asdict(),
    }
    nan = np.full(runs, np.nan)
    if detailed:
        columns.update(_guarantees(variant, trajectory, field)._asdict())
        columns.update(_energy(variant, trajectory, batch.level))
    else:
        for name in RUN_COLUMNS[RUN_COLUMNS.index("max_desired_speed") :]:
            columns[name] = nan
    example = None
    if detailed and any(math.isclose(batch.speed, s) for s in EXAMPLE_SPEEDS):
        example = _example(variant, trajectory)
    return RunTable({name: columns[name] for name in RUN_COLUMNS}), example


def run_moving_study(
    scene: Scene | None = None,
    epochs: int = 1000,
    seed: int = 0,
    spec: StudySpec = DEFAULT_STUDY,
    progress: Progress | None = None,
) -> MovingResult:
    """Run the study (module docstring) on ``scene`` (default: the built-in one).

    ``progress(n)`` is called with the number of simulated steps done since its last call.
    """
    started = time.perf_counter()
    scene = load_study_scene() if scene is None else scene
    if scene.experiment.kind != "noise_sweep" or scene.experiment.noise != "velocity":
        raise SceneError(f"{scene.source}: the study needs a velocity-noise sweep scene")
    _linear_paths(scene)
    starts = draw_starts(scene, spec, int(epochs), seed)
    tables, examples = [], {}
    for batch in _batches(scene, spec):
        table, example = _run_batch(scene, batch, starts, seed, progress)
        tables.append(table)
        if example is not None:
            examples[(batch.controller, batch.level, batch.speed)] = example
    return MovingResult(
        scene,
        spec,
        RunTable.concat(tables),
        starts,
        examples,
        int(epochs),
        seed,
        time.perf_counter() - started,
    )


__all__ = [
    "DEFAULT_STUDY",
    "EXAMPLE_SPEEDS",
    "GAMMA",
    "MAIN",
    "MOVING_SCENE",
    "RUN_COLUMNS",
    "SCALING",
    "SPEEDS",
    "Batch",
    "Example",
    "MovingResult",
    "StudySpec",
    "at_speed",
    "draw_starts",
    "load_study_scene",
    "run_moving_study",
    "total_steps",
]
