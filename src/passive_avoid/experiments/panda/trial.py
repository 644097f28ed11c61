"""One closed-loop trial of the robot experiment at 500 Hz.

Per 2 ms step: obstacles that move on a path placed at time t (mocap bodies, by the trial's
``world``, which also refreshes the controllers' tracked obstacle sets from MuJoCo after
the next call), ``mj_step1`` (state, contacts, bias at time t), the torque law of
:class:`~passive_avoid.robots.panda.TaskSpaceController` (or, for a whole-arm condition,
:class:`~passive_avoid.robots.panda.WholeArmController`), the push (if active),
``mj_step2``. Everything the metrics and the figures need is logged (the closest robot
geom, the powers of the energy balance, the body spheres' weights); nothing is stored on
the objects between trials.
"""

from __future__ import annotations

import math
import time
from typing import Any, NamedTuple

import numpy as np

from ...robots.panda.arm import PandaArm
from ...robots.panda.ik import solve_ik
from ...robots.panda.model import add_obstacle, panda_spec
from ...robots.panda.posture import posture_toward
from ...robots.panda.task_control import TaskSpaceController
from ...robots.panda.whole_arm import WholeArmController
from ..scenes import PandaScene
from ..scenes.panda import Condition
from ..scenes.reader import _relative_path, build_obstacles, mjcf_obstacles
from .metrics import TrialLog, TrialMetrics, trial_metrics
from .push import TrialDraw

#: Name of the MuJoCo body and geom of the scene's obstacle ``i``.
OBSTACLE_NAME = "obstacle_{}"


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


def build_model(scene: PandaScene) -> Any:
    """The scene's MuJoCo model: the Panda of ``[robot]`` and every obstacle: a shape table
    as a body of its own (on a support), an ``mjcf`` table as its file's world body
    attached to the scene (every body, geom and asset of the file, names prefixed), its
    obstacle geoms renamed ``obstacle_<index>``. An obstacle with a ``motion`` is a mocap
    body (no support) at its pose at t = 0, moved along its path by the trial's ``world``."""
    import mujoco

    spec = panda_spec(**scene.robot)
    spec.option.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    index = 0
    for number, table in enumerate(scene.obstacles):
        if table.data.get("type") != "mjcf":
            obstacle = build_obstacles([table], scene.dimension)[0]
            name = OBSTACLE_NAME.format(index)
            moving = obstacle.motion is not None
            add_obstacle(spec, obstacle, name, support=not moving)
            if moving:
                spec.body(name).mocap = True
            index += 1
            continue
        names = mjcf_obstacles(table, scene.dimension)._mujoco.names
        child = mujoco.MjSpec.from_file(str(_relative_path(table, table.data["file"])))
        prefix = f"mjcf{number}_"
        spec.attach(child, frame=spec.worldbody.add_frame(), prefix=prefix)
        for name in names:
            spec.geom(prefix + name).name = OBSTACLE_NAME.format(index)
            index += 1
    return spec.compile()


def make_controller(
    scene: PandaScene,
    condition: Condition,
    obstacles: Any = None,
    body_obstacles: Any = None,
) -> TaskSpaceController | WholeArmController:
    """The torque law with the condition's damping controller and the scene's gains; for a
    whole-arm condition wrapped with the body spheres of ``[whole_arm]``. ``obstacles`` and
    ``body_obstacles`` replace the scene's (fresh) sets, e.g. by sets tracked from MuJoCo
    (:meth:`~passive_avoid.obstacles.ObstacleSet.from_mujoco`)."""
    obstacles = scene.build_obstacles() if obstacles is None else obstacles
    damping = scene.controller(condition.controller).build(obstacles)
    damping.strict = False  # the scan of the first call suffices in this closed loop
    field = scene.dynamics.build(obstacles)
    task = TaskSpaceController(damping, field, obstacles, **scene.task_control)
    if not condition.whole_arm:
        return task
    spec = scene.whole_arm
    body_obstacles = scene.body_obstacles() if body_obstacles is None else body_obstacles
    body = scene.controller(spec.controller).build(body_obstacles)
    return WholeArmController(
        task,
        body,
        damped_least_squares=spec.damped_least_squares,
        average_links=spec.average_links,
    )


def start_configuration(arm: PandaArm, scene: PandaScene, position: np.ndarray) -> np.ndarray:
    """Joint configuration with the TCP at ``position``, pointing down (IK)."""
    rest = scene.task_control.get("rest_posture")
    seed = posture_toward(position) if rest is None else posture_toward(position, rest)
    return solve_ik(arm, position, scene.task_control["orientation"], seed).q


def _push_direction(scene: PandaScene, arm: PandaArm, push, body: int, tcp: np.ndarray):
    """The push's direction at its onset: toward the target obstacle's centre from the TCP
    (``toward = "center"``), or toward its surface from the pushed body's centre of mass."""
    cores = scene.build_obstacles(without_margin=True)
    target = scene.push.target
    if scene.push.toward == "center":
        return push.direction(tcp, cores[target].center)
    com = arm.data.xipos[body].copy()
    normal = cores.evaluate(com).normal[target]
    return push.direction(com, com - normal)


def trial_steps(scene: PandaScene) -> int:
    """Control steps of one trial: the scene's duration over its time step."""
    return round(scene.experiment.duration / scene.timestep)


def run_trial(
    scene: PandaScene,
    arm: PandaArm,
    controller: TaskSpaceController | WholeArmController,
    condition: Condition,
    draw: TrialDraw,
    q_start: np.ndarray,
    world: Any = None,
) -> TrialResult:
    """Simulate one trial from rest at ``q_start`` for the scene's duration.

    ``world``: the scene's obstacles that move on paths (a
    :class:`~passive_avoid.experiments.moving.world.MovingWorld`, prepared for the trial
    with ``start``): before each step it places them at time t (``move(data)``), after
    ``mj_step1`` it refreshes the tracked obstacle sets the controller reads
    (``observe(data)``, counted in the torque law's time), and it gives the TCP's distances
    to the obstacle cores where they were (``distances(positions)``); the log records the
    mocap positions."""
    dt = scene.timestep
    steps = trial_steps(scene)
    push = draw.push
    pushed = condition.pushed and push.magnitude > 0
    cores = scene.build_obstacles(without_margin=True)
    geoms = np.array([arm.geom_id(OBSTACLE_NAME.format(i)) for i in range(len(cores))])
    measured = (
        list(range(len(cores)))
        if scene.metrics.obstacles is None
        else list(scene.metrics.obstacles)
    )  # the obstacles the closest distances are measured to
    push_body = arm.body_id(scene.push.body)
    whole_arm = isinstance(controller, WholeArmController)
    spheres = len(controller._kinematics(arm)[1]) if whole_arm else 0
    times = np.empty(steps)
    position = np.empty((steps, 3))
    velocity = np.empty((steps, 3))
    desired = np.empty((steps, 3))
    force = np.empty((steps, 3))
    push_force = np.zeros((steps, 3))
    qpos = np.empty((steps, 7))
    qvel = np.empty((steps, 7))
    saturated = np.zeros(steps, dtype=bool)
    contact = np.zeros(steps, dtype=bool)
    geom_distance = np.empty(steps)
    closest_geom = np.empty(steps, dtype=np.int64)
    powers = np.zeros((4, steps))  # damping, motor, push, contact
    energy = np.empty(steps + 1)
    body_weight = np.zeros((steps, spheres), dtype=np.float32)
    mocap = np.empty((steps, arm.model.nmocap, 3)) if world is not None else None
    limits = arm.torque_limits
    direction = np.zeros(3)
    deepest = 0.0
    zero = np.zeros(3)
    controller_time = 0.0
    data = arm.data
    arm.reset(q_start)
    started = time.perf_counter()
    for k in range(steps):
        if world is not None:
            world.move(data)
        arm.forward()
        t = data.time
        tic = time.perf_counter()
        if world is not None:
            world.observe(data)
        command = controller.command(arm)
        controller_time += time.perf_counter() - tic
        applied = arm.apply_torque(command.torque)
        saturated[k] = bool(np.any(np.abs(command.torque) >= limits))
        qdot = arm.qdot
        jacobian = command.tcp.jacobian if whole_arm else command.jacobian
        damping_torque = jacobian[:3].T @ command.force
        if whole_arm:
            damping_torque += command.body_torque
            body_weight[k] = command.body.weight
        push_torque = None
        if pushed and push.start <= t < push.end:
            if not direction.any():
                direction = _push_direction(scene, arm, push, push_body, command.position)
            push_force[k] = push.magnitude * direction
            arm.apply_push(push_force[k], body=push_body)
            push_torque = arm.push_joint_torque(push_force[k], push_body)
        elif pushed:
            arm.apply_push(zero, body=push_body)
        if data.ncon:
            touching = [d for geom in geoms.tolist() for _, d in arm.contacts_with(geom)]
            if touching:
                contact[k] = True
                deepest = min(deepest, *touching)
        geom_distance[k], closest_geom[k] = arm.geom_distances(geoms[measured])
        energy[k] = data.energy[0] + data.energy[1]
        arm.integrate()
        # powers at the step's mean velocity: semi-implicit Euler changes the kinetic energy
        # by exactly (qdot_k + qdot_k+1) / 2 . (total joint force) dt
        mean = 0.5 * (qdot + arm.qdot)
        powers[0, k] = mean @ damping_torque
        powers[1, k] = mean @ applied
        if push_torque is not None:
            powers[2, k] = mean @ push_torque
        powers[3, k] = mean @ data.qfrc_constraint[arm.dof_index]
        times[k] = t
        position[k] = command.position
        velocity[k] = command.velocity
        desired[k] = command.desired_velocity
        force[k] = command.force
        qpos[k] = data.qpos[arm.qpos_index]
        qvel[k] = data.qvel[arm.dof_index]
        if world is not None:
            mocap[k] = data.mocap_pos
    arm.forward()
    energy[steps] = data.energy[0] + data.energy[1]
    wall = time.perf_counter() - started
    log = TrialLog(
        time=times,
        position=position,
        velocity=velocity,
        desired_velocity=desired,
        force=force,
        push_force=push_force,
        box_distance=(cores.distance(position) if world is None else world.distances(position))[
            :, measured
        ].min(axis=1),
        qpos=qpos,
        qvel=qvel,
        torque_saturated=saturated,
        cube_contact=contact,
        geom_distance=geom_distance,
        closest_geom=closest_geom,
        damping_power=powers[0],
        motor_power=powers[1],
        push_power=powers[2],
        contact_power=powers[3],
        energy=energy,
        body_weight=body_weight,
        mocap_pos=mocap,
    )
    metrics = trial_metrics(
        log,
        np.asarray(scene.dynamics.attractor),
        force_window_start=scene.metrics.force_window_start,
        reach_tolerance=scene.metrics.reach_tolerance,
        max_penetration=max(0.0, -deepest),
        timestep=dt,
        distance=scene.metrics.distance,
    )
    return TrialResult(
        condition.name, draw, pushed, direction, metrics, log, wall, controller_time, steps
    )
