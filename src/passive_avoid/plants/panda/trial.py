"""One closed-loop trial of the robot experiment at 500 Hz.

Per 2 ms step: ``mj_step1`` (state, contacts, bias at time t), the torque law of
:mod:`.task_control`, the push (if active), ``mj_step2``. Everything the metrics and the
figures need is logged; nothing is stored on the objects between trials.
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from .arm import PandaArm
from .conditions import Condition, make_damping, make_obstacles, make_velocity_field
from .config import PandaScene
from .ik import solve_ik
from .metrics import TrialLog, TrialMetrics, box_distance, trial_metrics
from .push import TrialDraw
from .task_control import TaskSpaceController


class TrialResult(NamedTuple):
    """One trial of one condition.

    Attributes:
        condition: Condition name.
        draw: The trial's random draw (start, push); the push is unused if not pushed.
        pushed: Whether the push was applied.
        push_direction: Unit direction of the applied push (zeros if not pushed).
        metrics: The table's metrics.
        log: Time series.
        wall_time: Wall-clock time of the control loop [s].
        controller_time: Part of it spent in the torque law (DS + damping + J^T map) [s].
        steps: Number of 2 ms steps.
    """

    condition: str
    draw: TrialDraw
    pushed: bool
    push_direction: np.ndarray
    metrics: TrialMetrics
    log: TrialLog
    wall_time: float
    controller_time: float
    steps: int

    @property
    def real_time_factor(self) -> float:
        """Simulated time / wall-clock time."""
        return self.log.time[-1] / self.wall_time if self.wall_time > 0 else math.inf


def make_controller(scene: PandaScene, kind: str) -> TaskSpaceController:
    """The torque law with the damping controller ``kind`` and the scene's gains."""
    obstacles = make_obstacles(scene)
    gains = scene.controller
    return TaskSpaceController(
        make_damping(scene, kind, obstacles),
        make_velocity_field(scene, obstacles),
        obstacles,
        orientation=scene.task.orientation,
        p_alpha=gains.p_alpha,
        d_alpha=gains.d_alpha,
        rest_posture=scene.robot.rest_posture,
        rest_follows_tcp=scene.robot.rest_follows_tcp,
        null_stiffness=gains.null_stiffness,
        null_damping=gains.null_damping,
        compensation=gains.compensation,
    )


def start_configuration(arm: PandaArm, scene: PandaScene, position: np.ndarray) -> np.ndarray:
    """Joint configuration with the TCP at ``position``, pointing down (IK)."""
    seed = np.array(scene.robot.rest_posture)
    azimuth = float(np.arctan2(position[1], position[0]))
    seed[0] += azimuth
    seed[6] += azimuth
    return solve_ik(arm, position, scene.task.orientation, seed).q


def run_trial(
    arm: PandaArm,
    controller: TaskSpaceController,
    condition: Condition,
    draw: TrialDraw,
    q_start: np.ndarray,
) -> TrialResult:
    """Simulate one trial from rest at ``q_start`` for the scene's duration."""
    scene = arm.scene
    dt = scene.simulation.timestep
    steps = round(scene.simulation.duration / dt)
    push = draw.push
    pushed = condition.pushed and push.magnitude > 0
    cube_center = np.asarray(scene.obstacle.center, dtype=np.float64)
    times = np.empty(steps)
    position = np.empty((steps, 3))
    velocity = np.empty((steps, 3))
    desired = np.empty((steps, 3))
    force = np.empty((steps, 3))
    push_force = np.zeros((steps, 3))
    qpos = np.empty((steps, 7))
    saturated = np.zeros(steps, dtype=bool)
    contact = np.zeros(steps, dtype=bool)
    limits = arm.torque_limits
    direction = np.zeros(3)
    deepest = 0.0
    zero = np.zeros(3)
    controller_time = 0.0
    arm.reset(q_start)
    started = time.perf_counter()
    for k in range(steps):
        arm.forward()
        t = arm.data.time
        tic = time.perf_counter()
        command = controller.command(arm)
        controller_time += time.perf_counter() - tic
        arm.apply_torque(command.torque)
        saturated[k] = bool(np.any(np.abs(command.torque) >= limits))
        if pushed and push.start <= t < push.end:
            if not direction.any():
                direction = push.direction(command.position, cube_center)
            push_force[k] = push.magnitude * direction
            arm.apply_push(push_force[k])
        elif pushed:
            arm.apply_push(zero)
        if arm.data.ncon:
            touching = arm.cube_contacts()
            if touching:
                contact[k] = True
                deepest = min(deepest, min(d for _, d in touching))
        arm.integrate()
        times[k] = t
        position[k] = command.position
        velocity[k] = command.velocity
        desired[k] = command.desired_velocity
        force[k] = command.force
        qpos[k] = arm.data.qpos[arm.qpos_index]
    wall = time.perf_counter() - started
    log = TrialLog(
        time=times,
        position=position,
        velocity=velocity,
        desired_velocity=desired,
        force=force,
        push_force=push_force,
        box_distance=box_distance(position, cube_center, scene.obstacle.side),
        qpos=qpos,
        torque_saturated=saturated,
        cube_contact=contact,
    )
    metrics = trial_metrics(
        log,
        np.asarray(scene.task.attractor),
        force_window_start=scene.metrics.force_window_start,
        reach_tolerance=scene.metrics.reach_tolerance,
        max_penetration=max(0.0, -deepest),
        timestep=dt,
    )
    return TrialResult(
        condition.name, draw, pushed, direction, metrics, log, wall, controller_time, steps
    )
