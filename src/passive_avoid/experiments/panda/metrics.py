"""Metrics of tab:evaluation_on_robot_arm, per trial and per condition.

* **closest distance**: ``min_t`` signed Euclidean distance of the TCP to the cube
  surface *without* the margin [m] (negative inside);
* **maximum force**: ``max_t |D (f - xdot)|`` over ``t >= force_window_start`` [N] (the
  robot starts at rest while the DS asks for full speed; that start-up transient,
  ``s_f |f(x_0)|`` ~ 16 N, is not part of the experiment and the paper's 2.86 N
  undisturbed peak shows it was not in theirs either);
* **collision**: any MuJoCo contact between a robot geom and the cube;
* **time to reach**: first time with ``|x - x_a| < reach_tolerance`` [s];
* **closest geom distance**: ``min_t`` distance of any robot collision geom to any obstacle
  (``mj_geomDistance``, no margin) [m]; the table's closest distance when the scene's
  ``[metrics] distance = "geoms"`` (a link, not the TCP, at risk);
* **energy**: per step the power of the damping terms ``qdot . tau_d`` (the TCP's
  ``J^T D (f - xdot)`` plus, whole-arm, the body spheres' ``sum J_i^T F_i``), of the
  motors, of the push and of the contacts; *energy injected* is the integral of the
  damping power's positive part (0 for a controller that only dissipates), and the
  energy balance ``Delta(KE + PE) - (W_motor + W_push + W_contact)`` checks the
  bookkeeping against MuJoCo's integration (its residual is the integrator's error).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from ..reporting.statistics import bootstrap_mean_ci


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
        qvel: Joint velocities (T, 7) [rad/s] (for replaying the torque law).
        torque_saturated: Whether any joint torque hit its limit (T,).
        cube_contact: Whether a robot geom touched an obstacle (T,).
        geom_distance: Distance of the closest robot geom to the obstacles (T,) [m]
            (capped at 0.25 m).
        closest_geom: That robot geom's id (T,) (-1 beyond the cap).
        damping_power: ``qdot . tau_d`` of the damping terms (T,) [W].
        motor_power: ``qdot . tau`` of the applied motor torques (T,) [W].
        push_power: Power of the push (T,) [W].
        contact_power: ``qdot . qfrc_constraint`` (contacts, joint limits) (T,) [W].
        energy: ``KE + PE`` at each step (T + 1,) [J] (the last after the final step).
        body_weight: ``w_i`` of the body spheres (T, S) (S = 0 without body terms).
        mocap_pos: Positions of the scene's mocap bodies (T, M, 3) [m] (obstacles that
            move on a path; ``None`` in a scene without them), for rendering.
    """

    time: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    desired_velocity: np.ndarray
    force: np.ndarray
    push_force: np.ndarray
    box_distance: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    torque_saturated: np.ndarray
    cube_contact: np.ndarray
    geom_distance: np.ndarray
    closest_geom: np.ndarray
    damping_power: np.ndarray
    motor_power: np.ndarray
    push_power: np.ndarray
    contact_power: np.ndarray
    energy: np.ndarray
    body_weight: np.ndarray
    mocap_pos: np.ndarray | None = None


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
        closest_geom_distance: [m] (see the module docstring).
        closest_geom_time: When it occurred [s].
        energy_injected: Integral of the damping power's positive part [J].
        damping_work: Net work of the damping terms [J] (negative: dissipated).
        energy_change: ``Delta(KE + PE)`` over the trial [J].
        motor_work, push_work, contact_work: Work of the motors, the push, the contacts
            and joint limits [J].
        energy_residual: ``energy_change - (motor_work + push_work + contact_work)`` [J].
        table_distance: The table's closest distance: ``closest_distance`` (TCP) or
            ``closest_geom_distance`` (geoms), as the scene's ``[metrics] distance`` says.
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
    closest_geom_distance: float
    closest_geom_time: float
    energy_injected: float
    damping_work: float
    energy_change: float
    motor_work: float
    push_work: float
    contact_work: float
    energy_residual: float
    table_distance: float


def trial_metrics(
    log: TrialLog,
    attractor: np.ndarray,
    *,
    force_window_start: float,
    reach_tolerance: float,
    max_penetration: float,
    timestep: float,
    distance: str = "tcp",
) -> TrialMetrics:
    """Compute :class:`TrialMetrics` from a :class:`TrialLog` (``distance``: ``"tcp"`` or
    ``"geoms"``, the table's closest distance)."""
    closest = int(np.argmin(log.box_distance))
    force_norm = np.linalg.norm(log.force, axis=1)
    window = log.time >= force_window_start
    window_index = np.flatnonzero(window)
    peak = int(window_index[np.argmax(force_norm[window])])
    error = np.linalg.norm(log.position - attractor, axis=1)
    reached = np.flatnonzero(error < reach_tolerance)
    geom_closest = int(np.argmin(log.geom_distance))
    work = {
        name: float(np.sum(getattr(log, f"{name}_power")) * timestep)
        for name in ("damping", "motor", "push", "contact")
    }
    change = float(log.energy[-1] - log.energy[0])
    tcp_distance = float(log.box_distance[closest])
    geom_distance = float(log.geom_distance[geom_closest])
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
        closest_geom_distance=geom_distance,
        closest_geom_time=float(log.time[geom_closest]),
        energy_injected=float(np.sum(np.maximum(log.damping_power, 0.0)) * timestep),
        damping_work=work["damping"],
        energy_change=change,
        motor_work=work["motor"],
        push_work=work["push"],
        contact_work=work["contact"],
        energy_residual=change - (work["motor"] + work["push"] + work["contact"]),
        table_distance=geom_distance if distance == "geoms" else tcp_distance,
    )


class ConditionSummary(NamedTuple):
    """Mean and (sample, ddof = 1) standard deviation of the metrics over the trials.

    Attributes:
        condition: Condition name.
        trials: Number of trials.
        closest_distance_mean, closest_distance_std: The table's closest distance [m]
            (the TCP's, or any geom's with ``[metrics] distance = "geoms"``).
        max_force_mean, max_force_std: [N].
        collisions: Trials with a robot-cube contact.
        reached: Trials that reached the attractor.
        time_to_reach_mean, time_to_reach_std: Over the trials that reached it [s].
        closest_distance_ci_low, closest_distance_ci_high: 95 % bootstrap CI of the mean
            closest distance [m].
        tcp_distance_mean, tcp_distance_std: The TCP's closest distance [m].
        geom_distance_mean, geom_distance_std: Any geom's closest distance [m].
        energy_injected_mean, energy_injected_std: [J].
        energy_residual_max: Largest ``|energy_residual|`` of a trial [J].
        saturated_fraction_max: Largest fraction of steps with a saturated torque.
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
    closest_distance_ci_low: float
    closest_distance_ci_high: float
    tcp_distance_mean: float
    tcp_distance_std: float
    geom_distance_mean: float
    geom_distance_std: float
    energy_injected_mean: float
    energy_injected_std: float
    energy_residual_max: float
    saturated_fraction_max: float


def _mean_std(values: Sequence[float]) -> tuple[float, float]:
    array = np.asarray(values, dtype=np.float64)
    if array.size == 0:
        return math.nan, math.nan
    std = float(array.std(ddof=1)) if array.size > 1 else 0.0
    return float(array.mean()), std


def summarize(condition: str, metrics: Sequence[TrialMetrics]) -> ConditionSummary:
    """:class:`ConditionSummary` of one condition's trials."""
    table = [m.table_distance for m in metrics]
    distance = _mean_std(table)
    interval = bootstrap_mean_ci(table) if table else (math.nan, math.nan)
    tcp = _mean_std([m.closest_distance for m in metrics])
    geoms = _mean_std([m.closest_geom_distance for m in metrics])
    injected = _mean_std([m.energy_injected for m in metrics])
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
        closest_distance_ci_low=float(interval[0]),
        closest_distance_ci_high=float(interval[1]),
        tcp_distance_mean=tcp[0],
        tcp_distance_std=tcp[1],
        geom_distance_mean=geoms[0],
        geom_distance_std=geoms[1],
        energy_injected_mean=injected[0],
        energy_injected_std=injected[1],
        energy_residual_max=max((abs(m.energy_residual) for m in metrics), default=math.nan),
        saturated_fraction_max=max((m.saturated_fraction for m in metrics), default=math.nan),
    )
