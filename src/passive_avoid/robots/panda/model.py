"""The MuJoCo model of a torque-controlled Franka Panda, with a floor and obstacles.

The robot is the URDF of the PyPI package ``example-robot-data`` (collision STL meshes),
loaded with :class:`mujoco.MjSpec` and edited in memory; nothing is downloaded. The URDF
import needs these edits (each one fails or silently misbehaves without it):

1. mesh files are ``package://`` URIs: every mesh gets its basename and ``meshdir`` the
   ``meshes/collision`` folder (the ``.dae`` visuals cannot be decoded and are skipped);
2. the URDF compiler defaults ``discardvisual=True`` (would delete visual-only geoms) and
   ``fusestatic=True`` (would fuse ``panda_hand`` into ``panda_link7``, leaving no hand
   body to push) are switched off;
3. the finger ``<mimic>`` becomes a joint equality that must be deleted before the finger
   joints are (the fingers are then welded, closed);
4. the URDF joint damping (0.003 N m s/rad; a 3-vector in MuJoCo >= 3.14) is zeroed so
   that the controller is the only dissipation.

Robot geoms collide with the floor and the obstacles but not with each other (contype 1,
conaffinity 0). :func:`add_obstacle` adds an obstacle of the library as a MuJoCo body: its
core collides, its margin-inflated shape is drawn translucent (group 1) and collides with
nothing.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...exceptions import InvalidParameterError
from ...obstacles import Capsule, Cuboid, Cylinder, Obstacle
from ._deps import panda_description_dir, require_mujoco

mujoco = require_mujoco()

#: The seven arm joints, base to flange.
ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
HAND_BODY = "panda_hand"
BASE_BODY = "panda_link0"
EE_SITE = "ee_site"
ACTUATOR_PREFIX = "tau_"

#: Franka Emika Panda joint torque limits [N m] (datasheet; also the URDF <limit effort>).
TORQUE_LIMITS = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
#: TCP along the ``panda_hand`` z axis [m] (the URDF's ``panda_hand_tcp_joint``).
TCP_OFFSET = 0.1034

ROBOT_RGBA = (0.92, 0.92, 0.95, 1.0)
OBSTACLE_RGBA = (0.55, 0.36, 0.2, 1.0)
MARGIN_RGBA = (0.95, 0.6, 0.1, 0.13)
SUPPORT_RGBA = (0.4, 0.4, 0.42, 1.0)


def _edit_urdf_import(spec: Any, description: Any) -> None:
    for mesh in spec.meshes:  # pitfall 1
        mesh.file = mesh.file.rsplit("/", 1)[-1]
    spec.meshdir = str(description / "meshes" / "collision")
    spec.compiler.discardvisual = False  # pitfall 2
    spec.compiler.fusestatic = False
    for equality in list(spec.equalities):  # pitfall 3 (the finger <mimic>)
        spec.delete(equality)
    for name in FINGER_JOINTS:
        spec.delete(spec.joint(name))
    for name in ARM_JOINTS:  # pitfall 4
        joint = spec.joint(name)
        joint.damping = np.zeros_like(np.atleast_1d(np.asarray(joint.damping, dtype=float)))
        joint.frictionloss = 0.0
        joint.armature = 0.0


def _add_environment(spec: Any) -> None:
    world = spec.worldbody
    world.add_light(name="top", pos=[0.3, 0.0, 2.5], dir=[0, 0, -1], diffuse=[0.7, 0.7, 0.7])
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.55, 0.55, 0.55]
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.85, 0.88, 0.92],
        rgb2=[0.55, 0.6, 0.68],
        width=256,
        height=256,
    )
    texture = spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.25, 0.3, 0.35],
        rgb2=[0.35, 0.4, 0.45],
        width=256,
        height=256,
    )
    material = spec.add_material(name="grid", texrepeat=[8, 8])
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = texture.name
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2, 2, 0.05],
        material="grid",
        contype=1,
        conaffinity=1,
    )


def panda_spec(
    *,
    timestep: float = 0.002,
    gravity: Sequence[float] = (0.0, 0.0, -9.81),
    tcp_offset: float = TCP_OFFSET,
    torque_limits: Sequence[float] = TORQUE_LIMITS,
) -> Any:
    """The Panda on a floor as an editable :class:`mujoco.MjSpec` (see the module docstring).

    Args:
        timestep: Physics time step [s] (500 Hz: 0.002).
        gravity: Gravity vector [m/s^2].
        tcp_offset: TCP site along the ``panda_hand`` z axis [m].
        torque_limits: Motor torque limits of the seven joints [N m].
    """
    limits = np.asarray(torque_limits, dtype=np.float64)
    if limits.shape != (7,) or not np.all(limits > 0):
        raise InvalidParameterError(
            f"torque_limits: expected 7 positive values [N m], got {torque_limits!r}"
        )
    if not 0 < timestep <= 0.01:
        raise InvalidParameterError(f"timestep: must be in (0, 0.01] s, got {timestep!r}")
    if not 0 <= tcp_offset < 1:
        raise InvalidParameterError(f"tcp_offset: must be in [0, 1) m, got {tcp_offset!r}")
    description = panda_description_dir()
    spec = mujoco.MjSpec.from_file(str(description / "urdf" / "panda.urdf"))
    _edit_urdf_import(spec, description)
    spec.modelname = "panda_passive_avoid"
    spec.option.timestep = float(timestep)
    spec.option.gravity = [float(g) for g in gravity]
    for geom in spec.geoms:  # every geom so far belongs to the robot
        geom.contype, geom.conaffinity = 1, 0
        geom.rgba = ROBOT_RGBA
    spec.body(HAND_BODY).add_site(
        name=EE_SITE, pos=[0, 0, float(tcp_offset)], size=[0.01, 0, 0], rgba=[0.1, 0.8, 0.1, 1]
    )
    _add_environment(spec)
    for name, limit in zip(ARM_JOINTS, limits, strict=True):
        actuator = spec.add_actuator(
            name=ACTUATOR_PREFIX + name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        actuator.set_to_motor()
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = [-float(limit), float(limit)]
    return spec


def _shape(obstacle: Obstacle) -> tuple[Any, list[float], list[float], float]:
    """MuJoCo geom type, core size, margin-inflated size and half height (along the
    obstacle's local z, for the support) of a supported obstacle."""
    margin = max(obstacle.margin, 0.0)
    geom = mujoco.mjtGeom
    if isinstance(obstacle, Cuboid):
        half = 0.5 * obstacle.axes_lengths
        return geom.mjGEOM_BOX, list(half), list(half + margin), float(half[2])
    if isinstance(obstacle, Cylinder):
        r, h = obstacle.radius, obstacle.half_length
        return geom.mjGEOM_CYLINDER, [r, h], [r + margin, h + margin], h
    if isinstance(obstacle, Capsule):
        r, h = obstacle.radius, 0.5 * obstacle.length
        return geom.mjGEOM_CAPSULE, [r, h], [r + margin, h], h + r
    raise InvalidParameterError(
        "obstacle: only 3-D Cuboid, Cylinder and Capsule obstacles can be added to the MuJoCo "
        f"scene, got {obstacle!r}"
    )


def add_obstacle(
    spec: Any,
    obstacle: Obstacle,
    name: str,
    *,
    rgba: Sequence[float] = OBSTACLE_RGBA,
    support: bool = False,
) -> None:
    """Add ``obstacle`` to ``spec`` as a static body ``name`` with a colliding geom ``name``.

    The margin-inflated shape the controller avoids is drawn as the translucent geom
    ``name + "_margin"`` (group 1, no collisions; a box enclosing the rounded box, a
    cylinder enclosing the rounded cylinder, a capsule). With ``support`` a visual-only
    column stands under the obstacle down to the floor (for an upright obstacle).
    Supported: :class:`~passive_avoid.obstacles.Cuboid`,
    :class:`~passive_avoid.obstacles.Cylinder`, :class:`~passive_avoid.obstacles.Capsule`
    (the local z axis is the axis of the cylinder or capsule, as in MuJoCo).
    """
    if obstacle.dimension != 3:
        raise InvalidParameterError(f"obstacle: expected a 3-D obstacle, got {obstacle!r}")
    kind, size, inflated, half_height = _shape(obstacle)
    quaternion = np.empty(4)
    mujoco.mju_mat2Quat(quaternion, np.ascontiguousarray(obstacle.rotation).reshape(9))
    body = spec.worldbody.add_body(name=name, pos=list(obstacle.center), quat=list(quaternion))
    body.add_geom(name=name, type=kind, size=size, rgba=list(rgba), contype=1, conaffinity=1)
    body.add_geom(
        name=name + "_margin",
        type=kind,
        size=inflated,
        rgba=list(MARGIN_RGBA),
        contype=0,
        conaffinity=0,
        group=1,
        mass=0,
    )
    upright = abs(obstacle.rotation[2, 2]) > 1.0 - 1e-9
    stand = obstacle.center[2] - half_height
    if support and upright and stand > 1e-3:
        width = 0.25 * min(size[:2]) if kind == mujoco.mjtGeom.mjGEOM_BOX else 0.5 * size[0]
        body.add_geom(
            name=name + "_support",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[0, 0, -half_height - 0.5 * stand],
            size=[width, width, 0.5 * stand],
            rgba=list(SUPPORT_RGBA),
            contype=0,
            conaffinity=0,
            mass=0,
        )
