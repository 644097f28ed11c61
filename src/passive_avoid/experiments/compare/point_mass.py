"""Batched point-mass runs of the five controllers with the comparison's metrics.

Each controller runs through :func:`~passive_avoid.simulate`'s public loop behind a meter
that records, per agent and step, what the trajectory does not: the control time, the
tracking error ``|xdot - f|`` and the energy the controller injects: the positive part of
the power it puts in beyond what its damping dissipates, ``max(0, xdot^T tau_c) dt`` (for
a damping controller ``xdot^T D f - xdot^T D xdot``: positive inside the paper's
non-passive region only), plus for the CBF filter the energy of its correction alone,
``max(0, xdot^T (tau_c - tau_nom)) dt`` (beyond the velocity-preserving term). All controllers
see the same noise (common random numbers: one seed per scene).
"""

from __future__ import annotations

import time
from typing import Any, NamedTuple

import numpy as np

from ...simulation import Impulse, simulate
from ..reporting.statistics import summarize, wilson_interval
from .controllers import CONTROLLERS, build


class _Meter:
    """Wraps a controller; accumulates the metrics per agent (see the module docstring)."""

    def __init__(self, built, dt: float, batch: int) -> None:
        self.inner = built.controller
        self.damping = built.damping
        self.dt = dt
        self.energy = np.zeros(batch)
        self.filter_energy = np.zeros(batch)
        self.tracking = np.zeros(batch)
        self.steps = 0
        self.seconds = 0.0
        self.obstacles = getattr(built.controller, "obstacles", None)

    @property
    def damping_values(self):
        return getattr(self.inner, "damping_values", None)

    def force(self, x, xdot, f):
        started = time.perf_counter()
        tau = self.inner.force(x, xdot, f)
        self.seconds += time.perf_counter() - started
        power = np.einsum("bi,bi->b", xdot, tau)
        self.energy += self.dt * np.maximum(power, 0.0)
        if self.inner is not self.damping and hasattr(self.inner, "nominal"):
            correction = tau - self.damping.force(x, xdot, f)
            self.filter_energy += self.dt * np.maximum(np.einsum("bi,bi->b", xdot, correction), 0)
        self.tracking += np.linalg.norm(xdot - f, axis=-1)
        self.steps += 1
        return tau


class Row(NamedTuple):
    """Statistics of one controller at one level (or start) of a scene."""

    scene: str
    controller: str
    level: float
    n: int
    collisions: int
    collision_rate: float
    rate_low: float
    rate_high: float
    min_distance: float
    distance_low: float
    distance_high: float
    max_force: float
    tracking_error: float
    energy: float
    filter_energy: float
    control_us: float


class SceneRuns(NamedTuple):
    """Per-run arrays of one scene and controller (``(R,)`` each) and the row summaries."""

    scene: str
    unit: str
    levels: tuple[float, ...]
    rows: list[Row]
    runs: dict[str, dict[str, np.ndarray]]
    seed: int
    epochs: int
    elapsed: dict[str, float]


def _single_agent_time(built, field, x: np.ndarray, v: np.ndarray, repeats: int = 3) -> float:
    """Median time of one single-agent ``force`` call [us] over the given states."""
    controller = built.controller
    reset = getattr(controller, "reset", None)
    times = []
    for _ in range(repeats):
        if reset is not None:
            reset()
        for xi, vi in zip(x, v, strict=True):
            fi = field(xi[None])[0]
            started = time.perf_counter()
            controller.force(xi[None], vi[None], fi[None])
            times.append(time.perf_counter() - started)
    if reset is not None:
        reset()
    return 1e6 * float(np.median(times))


def run_scene(scene, epochs: int, seed: int, names=CONTROLLERS, progress=None) -> SceneRuns:
    """Every controller of ``names`` on a point-mass ``scene`` (disturbance: one run per
    start; noise sweep: ``levels x epochs`` runs in one batch)."""
    kind = scene.experiment.kind
    starts = np.array(scene.start.positions)
    dt = scene.plant.dt
    if kind == "disturbance":
        x0 = starts
        levels = tuple(float(i) for i in range(len(starts)))
        level_of_run = np.arange(len(starts), dtype=float)
        forces = np.zeros((scene.plant.steps, len(starts), starts.shape[1]))
        for d in scene.disturbances:
            forces[d.step, d.start] += d.force
        options: dict[str, Any] = {
            "impulses": [
                Impulse(s, forces[s]) for s in sorted({d.step for d in scene.disturbances})
            ]
        }
        runs_per_level, unit = 1, "start"
    else:
        experiment = scene.experiment
        levels = tuple(experiment.levels)
        level_of_run = np.repeat(np.array(levels), epochs)
        x0 = np.tile(starts[0], (level_of_run.size, 1))
        options = {f"{experiment.noise}_noise": level_of_run}
        runs_per_level, unit = epochs, experiment.unit
    rows: list[Row] = []
    runs: dict[str, dict[str, np.ndarray]] = {}
    elapsed: dict[str, float] = {}
    for name in names:
        started = time.perf_counter()
        obstacles = scene.build_obstacles()
        built = build(name, scene, obstacles)
        field = scene.dynamics.build(obstacles)
        meter = _Meter(built, dt, x0.shape[0])
        run = simulate(meter, field, scene.build_plant(), x0, steps=scene.plant.steps,
                       obstacles=obstacles, seed=seed, store_states=[0], **options)  # fmt: skip
        min_distance = run.distance.min(axis=0)
        per_run = {
            "level": level_of_run,
            "epoch": np.arange(level_of_run.size) % runs_per_level,
            "min_distance": min_distance,
            "collided": min_distance < 0,
            "max_force": run.force_norm.max(axis=0),
            "tracking_error": meter.tracking / max(meter.steps, 1),
            "energy": meter.energy,
            "filter_energy": meter.filter_energy,
        }
        runs[name] = per_run
        # control time per step: single-agent calls on the states of the first run
        sample = np.linspace(0, scene.plant.steps - 1, 40).astype(int)
        control_us = _single_agent_time(
            build(name, scene, scene.build_obstacles()), field,
            run.position[sample, 0], run.velocity[sample, 0],
        )  # fmt: skip
        for index, level in enumerate(levels):
            rows_of = slice(index * runs_per_level, (index + 1) * runs_per_level)
            distances = min_distance[rows_of]
            hits = int(np.count_nonzero(distances < 0))
            rate = wilson_interval(hits, distances.size)
            stats = summarize(distances, seed=seed + index)
            rows.append(
                Row(
                    scene.name, name, float(level), distances.size, hits,
                    hits / distances.size, rate.low, rate.high, stats.mean, stats.ci.low,
                    stats.ci.high, float(np.mean(per_run["max_force"][rows_of])),
                    float(np.mean(per_run["tracking_error"][rows_of])),
                    float(np.mean(per_run["energy"][rows_of])),
                    float(np.mean(per_run["filter_energy"][rows_of])), control_us,
                )
            )  # fmt: skip
        elapsed[name] = time.perf_counter() - started
        if progress is not None:
            progress(f"{scene.name}: {name} ({elapsed[name]:.1f} s)")
    return SceneRuns(scene.name, unit, levels, rows, runs, seed, runs_per_level, elapsed)
