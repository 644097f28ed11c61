"""The MuJoCo scene: Franka Panda (torque-controlled, 500 Hz), floor and the cube obstacle.

The robot is the URDF of the PyPI package ``example-robot-data`` (collision STL meshes),
loaded with :class:`mujoco.MjSpec` and edited in memory; nothing is downloaded. The URDF
import needs these edits (each one fails or silently misbehaves without it):

1. mesh files are ``package://`` URIs: every mesh gets its basename and ``meshdir`` the
   ``meshes/collision`` folder (the ``.dae`` visuals cannot be decoded and are skipped);
2. the URDF compiler defaults ``discardvisual=True`` (would delete the visual-only margin
   box) and ``fusestatic=True`` (would fuse ``panda_hand`` into ``panda_link7``, leaving
   no hand body to push) are switched off;
3. the finger ``<mimic>`` becomes a joint equality that must be deleted before the finger
   joints are (the fingers are then welded, closed);
4. the URDF joint damping (0.003 N m s/rad; a 3-vector in MuJoCo >= 3.14) is zeroed so
   that the controller is the only dissipation.

Robot geoms collide with the floor and the cube but not with each other (contype 1,
conaffinity 0); the margin box (group 1) collides with nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._deps import panda_description_dir, require_mujoco
from .config import PandaScene, load_scene

mujoco = require_mujoco()

#: The seven arm joints, base to flange.
ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
FINGER_JOINTS = ("panda_finger_joint1", "panda_finger_joint2")
HAND_BODY = "panda_hand"
BASE_BODY = "panda_link0"
EE_SITE = "ee_site"
OBSTACLE_BODY = "obstacle"
CUBE_GEOM = "cube"
MARGIN_GEOM = "cube_margin"
ACTUATOR_PREFIX = "tau_"

ROBOT_RGBA = (0.92, 0.92, 0.95, 1.0)
CUBE_RGBA = (0.55, 0.36, 0.2, 1.0)
MARGIN_RGBA = (0.95, 0.6, 0.1, 0.13)
PEDESTAL_RGBA = (0.4, 0.4, 0.42, 1.0)


def _edit_urdf_import(spec: Any, description: Path) -> None:
    for mesh in spec.meshes:  # pitfall 1
        mesh.file = Path(mesh.file).name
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


def _add_environment(spec: Any, scene: PandaScene) -> None:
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
    obstacle = scene.obstacle
    body = world.add_body(name=OBSTACLE_BODY, pos=list(obstacle.center))
    half = 0.5 * obstacle.side
    body.add_geom(
        name=CUBE_GEOM,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half] * 3,
        rgba=CUBE_RGBA,
        contype=1,
        conaffinity=1,
    )
    # The controller's obstacle is the cube Minkowski-inflated by the margin (rounded);
    # drawn as the enclosing box, which differs from it only at edges and corners.
    stand = obstacle.center[2] - half  # visual-only pedestal from the floor to the cube
    if stand > 1e-3:
        body.add_geom(
            name="pedestal",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            pos=[0, 0, -half - 0.5 * stand],
            size=[0.25 * half, 0.25 * half, 0.5 * stand],
            rgba=PEDESTAL_RGBA,
            contype=0,
            conaffinity=0,
            mass=0,
        )
    body.add_geom(
        name=MARGIN_GEOM,
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[half + obstacle.margin] * 3,
        rgba=MARGIN_RGBA,
        contype=0,
        conaffinity=0,
        group=1,
        mass=0,
    )


def build_spec(scene: PandaScene | None = None) -> Any:
    """The scene as an editable :class:`mujoco.MjSpec` (see the module docstring)."""
    scene = load_scene() if scene is None else scene
    description = panda_description_dir()
    spec = mujoco.MjSpec.from_file(str(description / "urdf" / "panda.urdf"))
    _edit_urdf_import(spec, description)
    spec.modelname = "panda_passive_avoid"
    spec.option.timestep = scene.simulation.timestep
    spec.option.gravity = list(scene.simulation.gravity)
    for geom in spec.geoms:  # every geom so far belongs to the robot
        geom.contype, geom.conaffinity = 1, 0
        geom.rgba = ROBOT_RGBA
    spec.body(HAND_BODY).add_site(
        name=EE_SITE,
        pos=[0, 0, scene.robot.tcp_offset],
        size=[0.01, 0, 0],
        rgba=[0.1, 0.8, 0.1, 1],
    )
    _add_environment(spec, scene)
    for name, limit in zip(ARM_JOINTS, scene.robot.torque_limits, strict=True):
        actuator = spec.add_actuator(
            name=ACTUATOR_PREFIX + name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        actuator.set_to_motor()
        actuator.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        actuator.ctrlrange = [-limit, limit]
    return spec


def build_model(scene: PandaScene | None = None) -> Any:
    """The compiled :class:`mujoco.MjModel` of :func:`build_spec`."""
    return build_spec(scene).compile()
