"""The Panda push scene for the comparison: pushed trials of four task-space controllers.

The torque law is :class:`~passive_avoid.robots.panda.TaskSpaceController` with its
task-space force from velocity-preserving, obstacle-aware, the authors' formula, or the
CBF filter on the velocity-preserving damping. The filter models the TCP as a point mass
with the translational operational-space inertia ``Lambda = (J M^-1 J^T)^-1`` of the
start configuration of the first trial [kg] (the arm is a varying inertia; the filter does
not know it, nor the push). Every trial of every controller gets the same seeded draw.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from ...control import CBFSafetyFilter
from ...robots.panda.arm import PandaArm
from ...robots.panda.task_control import TaskSpaceController
from ..baselines import AuthorsObstacleAwareController
from ..panda.push import draw_trials
from ..panda.trial import build_model, run_trial, start_configuration
from ..reporting.statistics import summarize, wilson_interval
from ..scenes.panda import Condition
from .controllers import cbf_gains

#: Controllers of the Panda comparison, in table order.
PANDA_CONTROLLERS = ("velocity_preserving", "obstacle_aware", "authors", "cbf")


class PandaRow(NamedTuple):
    controller: str
    trials: int
    collisions: int
    rate_low: float
    rate_high: float
    closest_mm: float
    closest_low_mm: float
    closest_high_mm: float
    max_force: float
    tracking_error: float
    energy: float
    control_us: float


def _task_inertia(arm: PandaArm, q: np.ndarray) -> np.ndarray:
    arm.reset(q)
    arm.forward()
    jacobian = arm.jacobian()[:3]
    return np.linalg.inv(arm.solve_mass(jacobian) @ jacobian.T)


def _controller(name: str, scene, mass: np.ndarray) -> TaskSpaceController:
    obstacles = scene.build_obstacles()
    kinds = {part.type: part.name for part in scene.controllers}
    vp = scene.controller(kinds["velocity_preserving"]).build(obstacles)
    oa_table = dict(scene.controller(kinds["obstacle_aware"]).table.data)
    oa_table.pop("type")
    field = scene.dynamics.build(obstacles)
    damping = {
        "velocity_preserving": vp,
        "obstacle_aware": scene.controller(kinds["obstacle_aware"]).build(obstacles),
        "authors": AuthorsObstacleAwareController(obstacles, **oa_table),
    }.get(name, vp)
    damping.strict = False
    law = TaskSpaceController(damping, field, obstacles, **scene.task_control)
    if name == "cbf":
        a1, a0 = cbf_gains(vp.s_compliant, float(np.min(np.linalg.eigvalsh(mass))))
        # the torque law only calls damping.force(x, xdot, f, geometry)
        law.damping = CBFSafetyFilter(vp, obstacles, alpha1=a1, alpha0=a0, mass=mass)
    return law


def run_panda(scene, trials: int, seed: int, progress=None) -> tuple[list[PandaRow], float]:
    """Pushed trials of :data:`PANDA_CONTROLLERS`; returns the rows and the wall time."""
    started = time.perf_counter()
    arm = PandaArm(build_model(scene))
    draws = draw_trials(scene, trials, seed)
    starts = [start_configuration(arm, scene, d.start) for d in draws]
    mass = _task_inertia(arm, starts[0])
    dt = scene.timestep
    rows = []
    for name in PANDA_CONTROLLERS:
        law = _controller(name, scene, mass)
        condition = Condition(name, name, True)
        results = [
            run_trial(scene, arm, law, condition, d, q) for d, q in zip(draws, starts, strict=True)
        ]
        closest = np.array([r.metrics.closest_distance for r in results])
        hits = sum(bool(r.metrics.collided) for r in results)
        rate = wilson_interval(hits, len(results))
        stats = summarize(1000 * closest, seed=seed)
        power = [np.einsum("ti,ti->t", r.log.velocity, r.log.force) for r in results]
        rows.append(
            PandaRow(
                name, len(results), hits, rate.low, rate.high, stats.mean, stats.ci.low,
                stats.ci.high, float(np.mean([r.metrics.max_force for r in results])),
                float(np.mean([np.mean(np.linalg.norm(r.log.velocity - r.log.desired_velocity,
                                                      axis=-1)) for r in results])),
                float(np.mean([dt * np.sum(np.maximum(p, 0.0)) for p in power])),
                1e6 * sum(r.controller_time for r in results) / sum(r.steps for r in results),
            )
        )  # fmt: skip
        if progress is not None:
            progress(f"panda: {name} ({len(results)} pushed trials)")
    return rows, time.perf_counter() - started
