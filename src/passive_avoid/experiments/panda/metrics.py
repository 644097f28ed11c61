"""Metrics of tab:evaluation_on_robot_arm, per trial and per condition.

* **closest distance**: ``min_t`` signed Euclidean distance of the TCP to the cube
  surface *without* the margin [m] (negative inside);
* **maximum force**: ``max_t |D (f - xdot)|`` over ``t >= force_window_start`` [N] (the
  robot starts at rest while the DS asks for full speed; that start-up transient,
  ``s_f |f(x_0)|`` ~ 16 N, is not part of the experiment and the paper's 2.86 N
  undisturbed peak shows it was not in theirs either);
* **collision**: any MuJoCo contact between a robot geom and the cube;
* **time to reach**: first time with ``|x - x_a| < reach_tolerance`` [s].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np


class TrialLog(NamedTuple):
    """Time series of one trial, one row per 2 ms control step.

    Attributes:
        time: (T,) [s].
        position: TCP positions (T, 3) [m].
        velocity: TCP velocities (T, 3) [m/s].
        desired_velocity: ``f(x)`` (T, 3) [m/s].
        force: ``D (f - xdot)`` (T, 3) [N].
        push_force: External force on the hand (T, 3) [N].
        box_distance: TCP distance to the obstacles without margin (T,) [m].
        qpos: Joint positions (T, 7) [rad] (for rendering).
        torque_saturated: Whether any joint torque hit its limit (T,).
        cube_contact: Whether a robot geom touched the cube (T,).
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    desired_velocity: np.ndarray
    force: np.ndarray
    push_force: np.ndarray
    box_distance: np.ndarray
    qpos: np.ndarray
    torque_saturated: np.ndarray
    cube_contact: np.ndarray


class TrialMetrics(NamedTuple):
    """The table's metrics (and a few diagnostics) of one trial.

    Attributes:
        closest_distance: [m] (see the module docstring).
        closest_time: When it occurred [s].
        max_force: [N].
        max_force_time: When it occurred [s].
        collided: Robot-cube contact at any step.
        contact_time: Total time in contact [s].
        max_penetration: Deepest robot-cube penetration [m] (0 without contact).
        time_to_reach: [s]; NaN if never reached.
        final_error: ``|x(T) - x_a|`` [m].
        saturated_fraction: Fraction of steps with a joint torque at its limit.
    """

    closest_distance: float
    closest_time: float
    max_force: float
    max_force_time: float
    collided: bool
    contact_time: float
    max_penetration: float
    time_to_reach: float
    final_error: float
    saturated_fraction: float


def trial_metrics(
    log: TrialLog,
    attractor: np.ndarray,
    *,
    force_window_start: float,
    reach_tolerance: float,
    max_penetration: float,
    timestep: float,
) -> TrialMetrics:
    """Compute :class:`TrialMetrics` from a :class:`TrialLog`."""
    closest = int(np.argmin(log.box_distance))
    force_norm = np.linalg.norm(log.force, axis=1)
    window = log.time >= force_window_start
    window_index = np.flatnonzero(window)
    peak = int(window_index[np.argmax(force_norm[window])])
    error = np.linalg.norm(log.position - attractor, axis=1)
    reached = np.flatnonzero(error < reach_tolerance)
    return TrialMetrics(
        closest_distance=float(log.box_distance[closest]),
        closest_time=float(log.time[closest]),
        max_force=float(force_norm[peak]),
        max_force_time=float(log.time[peak]),
        collided=bool(log.cube_contact.any()),
        contact_time=float(log.cube_contact.sum() * timestep),
        max_penetration=float(max_penetration),
        time_to_reach=float(log.time[reached[0]]) if reached.size else math.nan,
        final_error=float(error[-1]),
        saturated_fraction=float(log.torque_saturated.mean()),
    )


class ConditionSummary(NamedTuple):
    """Mean and (sample, ddof = 1) standard deviation of the metrics over the trials.

    Attributes:
        condition: Condition name.
        trials: Number of trials.
        closest_distance_mean, closest_distance_std: [m].
        max_force_mean, max_force_std: [N].
        collisions: Trials with a robot-cube contact.
        reached: Trials that reached the attractor.
        time_to_reach_mean, time_to_reach_std: Over the trials that reached it [s].
    """

    condition: str
    trials: int
    closest_distance_mean: float
    closest_distance_std: float
    max_force_mean: float
    max_force_std: float
    collisions: int
    reached: int
    time_to_reach_mean: float
    time_to_reach_std: float


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    array = np.asarray(values, dtype=np.float64)
    if array.size == 0:
        return math.nan, math.nan
    std = float(array.std(ddof=1)) if array.size > 1 else 0.0
    return float(array.mean()), std


def summarize(condition: str, metrics: Sequence[TrialMetrics]) -> ConditionSummary:
    """:class:`ConditionSummary` of one condition's trials."""
    distance = _mean_std([m.closest_distance for m in metrics])
    force = _mean_std([m.max_force for m in metrics])
    times = [m.time_to_reach for m in metrics if not math.isnan(m.time_to_reach)]
    reach = _mean_std(times)
    return ConditionSummary(
        condition=condition,
        trials=len(metrics),
        closest_distance_mean=distance[0],
        closest_distance_std=distance[1],
        max_force_mean=force[0],
        max_force_std=force[1],
        collisions=sum(m.collided for m in metrics),
        reached=len(times),
        time_to_reach_mean=reach[0],
        time_to_reach_std=reach[1],
    )
