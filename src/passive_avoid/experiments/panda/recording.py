"""A 3-D recording of the Panda experiment for the rerun viewer (``pip install
"passive-avoid[viz]"``, ``rerun-sdk``; open the file with ``rerun PATH.rrd``).

The first trial of each condition is replayed from its logged joint positions and
velocities (the simulation is not re-run; the torque law is evaluated again at each replayed
state, which gives the forces it applied), at the video's frame rate, on the timeline
``time`` [s]. Each condition has its own root ``/<condition>``, placed side by side
(``CONDITION_SPACING`` apart along y), with:

* ``robot/<body>``: the robot's collision meshes, one entity per body, posed per frame;
* ``spheres``: the body spheres of the whole-arm controller (every condition of a scene
  with a whole-arm condition, so that the danger the TCP-only controllers do not see is
  visible), radius ``r_i``, coloured by ``w_i`` (viridis, 0 to 1);
* ``forces/tcp`` and ``forces/body``: the TCP's force ``D (f - xdot)`` and the body spheres'
  forces ``c_i F_i`` as arrows (``FORCE_SCALE`` m per N);
* ``push``: the push while it acts;
* ``obstacles/<i>``: the obstacles' cores (static).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from ...exceptions import PassiveAvoidError
from ...obstacles import Capsule, Cuboid, Cylinder
from ...robots.panda._deps import require_mujoco
from ...robots.panda.arm import PandaArm
from .figures import COLORS
from .results import PandaResults
from .trial import build_model, make_controller

CONDITION_SPACING = 1.4  # [m] between the conditions' roots, along y
FORCE_SCALE = 0.01  # [m/N]
APPLICATION = "passive_avoid_panda"


class RecordingUnavailableError(PassiveAvoidError, ImportError):
    """rerun-sdk is not installed."""


def require_rerun():
    """The ``rerun`` module, or :class:`RecordingUnavailableError` with the install hint."""
    try:
        import rerun
    except ImportError as error:
        raise RecordingUnavailableError(
            f'--rerun needs rerun-sdk: pip install "passive-avoid[viz]" ({error})'
        ) from error
    return rerun


def _rgb(hex_color: str) -> list[int]:
    return [int(hex_color[i : i + 2], 16) for i in (1, 3, 5)]


def _viridis(values: np.ndarray) -> np.ndarray:
    """RGB (0-255) of viridis at ``values`` in [0, 1] (5 anchor colours, interpolated)."""
    anchors = np.array(
        [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]], float
    )
    t = np.clip(values, 0.0, 1.0) * (len(anchors) - 1)
    low = np.minimum(t.astype(int), len(anchors) - 2)
    frac = (t - low)[:, None]
    return ((1 - frac) * anchors[low] + frac * anchors[low + 1]).astype(np.uint8)


def _log_meshes(rr, rec, arm: PandaArm, root: str, color: list[int]) -> dict[int, str]:
    """Static meshes of the robot's collision geoms, one entity per body (in body frames)."""
    mujoco = require_mujoco()
    model = arm.model
    paths: dict[int, str] = {}
    rotation = np.empty(9)
    for geom in arm.robot_geoms.tolist():
        body = int(model.geom_bodyid[geom])
        path = f"{root}/robot/{model.body(body).name}"
        paths[body] = path
        mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
        frame = rotation.reshape(3, 3)
        if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_MESH:
            mesh = model.geom_dataid[geom]
            v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
            vertices = model.mesh_vert[v0 : v0 + nv] @ frame.T + model.geom_pos[geom]
            rec.log(f"{path}/geom_{geom}", rr.Mesh3D(vertex_positions=vertices,
                    triangle_indices=model.mesh_face[f0 : f0 + nf], albedo_factor=color),
                    static=True)  # fmt: skip
        else:  # the finger boxes
            rec.log(f"{path}/geom_{geom}", rr.Boxes3D(half_sizes=[model.geom_size[geom]],
                    centers=[model.geom_pos[geom]], quaternions=[rr.Quaternion(
                        xyzw=np.roll(model.geom_quat[geom], -1))], colors=[color],
                    fill_mode="solid"), static=True)  # fmt: skip
    return paths


def _log_obstacles(rr, rec, scene, root: str) -> None:
    for index, obstacle in enumerate(scene.build_obstacles(without_margin=True)):
        path = f"{root}/obstacles/{index}"
        quaternion = rr.Quaternion(xyzw=_quaternion_xyzw(obstacle.rotation))
        if isinstance(obstacle, Cuboid):
            rec.log(path, rr.Boxes3D(half_sizes=[0.5 * obstacle.axes_lengths],
                    centers=[obstacle.center], quaternions=[quaternion],
                    colors=[[140, 92, 51]], fill_mode="solid"), static=True)  # fmt: skip
        elif isinstance(obstacle, Cylinder):
            rec.log(path, rr.Cylinders3D(lengths=[2 * obstacle.half_length],
                    radii=[obstacle.radius], centers=[obstacle.center],
                    quaternions=[quaternion], colors=[[80, 80, 80]]), static=True)  # fmt: skip
        elif isinstance(obstacle, Capsule):  # Capsules3D: from its origin along local +z
            rec.log(path, rr.Capsules3D(lengths=[obstacle.length], radii=[obstacle.radius],
                    translations=[obstacle.start], quaternions=[quaternion],
                    colors=[[80, 80, 80]]), static=True)  # fmt: skip


def _quaternion_xyzw(rotation: np.ndarray) -> np.ndarray:
    mujoco = require_mujoco()
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(rotation).reshape(9))
    return np.roll(quaternion, -1)


def write_recording(
    results: PandaResults, path: Path, *, progress: Callable[[str], None] | None = print
) -> Path:
    """Write the recording of the first trial of each condition to ``path`` (``.rrd``)."""
    rr = require_rerun()
    scene = results.scene
    arm = PandaArm(build_model(scene))
    whole = next((c for c in scene.conditions if c.whole_arm), None)
    probe = make_controller(scene, whole) if whole is not None else None
    radii = None if probe is None else probe.spheres_for(arm).radii
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream(APPLICATION)
    rec.save(str(path))
    rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    every = max(1, round(1.0 / (scene.video.fps * scene.timestep)))
    for number, condition in enumerate(scene.conditions):
        trial = results.condition_trials(condition.name)[0]
        root = f"/{condition.name}"
        color = _rgb(COLORS.get(condition.name, "#4D4D4D"))
        rec.log(root, rr.Transform3D(translation=[0.0, CONDITION_SPACING * number, 0.0]),
                static=True)  # fmt: skip
        bodies = _log_meshes(rr, rec, arm, root, color)
        _log_obstacles(rr, rec, scene, root)
        own = condition.whole_arm
        controller = make_controller(scene, condition)
        for k in range(0, trial.steps, every):
            rec.set_time("time", duration=float(trial.log.time[k]))
            arm.reset(trial.log.qpos[k], trial.log.qvel[k])
            data = arm.data
            for body, entity in bodies.items():
                rec.log(entity, rr.Transform3D(translation=data.xpos[body],
                        mat3x3=data.xmat[body].reshape(3, 3)))  # fmt: skip
            command = controller.command(arm)
            if probe is not None:
                points = command.body if own else probe.command(arm).body
                rec.log(f"{root}/spheres", rr.Points3D(points.position, radii=radii,
                        colors=_viridis(points.weight)))  # fmt: skip
            tcp = getattr(command, "tcp", command)
            rec.log(f"{root}/forces/tcp", rr.Arrows3D(origins=[tcp.position],
                    vectors=[FORCE_SCALE * tcp.force], colors=[color]))  # fmt: skip
            if own:
                rec.log(f"{root}/forces/body", rr.Arrows3D(origins=points.position,
                        vectors=FORCE_SCALE * points.force, colors=[[0, 158, 115]]))  # fmt: skip
            push = trial.log.push_force[k]
            if np.any(push):
                body = arm.body_id(scene.push.body)
                com = data.xipos[body]
                rec.log(f"{root}/push", rr.Arrows3D(origins=[com - FORCE_SCALE * push],
                        vectors=[FORCE_SCALE * push], colors=[[204, 121, 167]]))  # fmt: skip
            else:
                rec.log(f"{root}/push", rr.Clear(recursive=False))
        if progress is not None:
            progress(f"[panda] recording: {condition.name} done")
    rec.flush()
    return path
