"""The three conditions of tab:evaluation_on_robot_arm and the objects each one uses.

* ``obstacle-aware``: :class:`~passive_avoid.control.ObstacleAwareController` (s_o, s_f,
  s_c, Gamma_crit), pushed toward the cube;
* ``velocity-preserving``: the baseline :class:`~passive_avoid.control.\
VelocityPreservingController` (s_f, s_c), pushed identically;
* ``undisturbed``: the obstacle-aware controller without the push (the paper's reference
  column).

All three follow the same desired velocity: a :class:`~passive_avoid.avoidance.\
ModulationAvoider` around the cube (side 0.16 m, margin 0.12 m) of a capped
:class:`~passive_avoid.avoidance.LinearAttractor`.
"""

from __future__ import annotations

from typing import NamedTuple

from ...avoidance import LinearAttractor, ModulationAvoider
from ...control import DampingController, ObstacleAwareController, VelocityPreservingController
from ...exceptions import InvalidParameterError
from ...obstacles import Cuboid, ObstacleSet
from .config import PandaScene


class Condition(NamedTuple):
    """One column of the table: which controller, whether the arm is pushed."""

    name: str
    controller: str  # "obstacle-aware" or "velocity-preserving"
    pushed: bool


#: The paper's columns, in its order.
CONDITIONS: tuple[Condition, ...] = (
    Condition("obstacle-aware", "obstacle-aware", True),
    Condition("velocity-preserving", "velocity-preserving", True),
    Condition("undisturbed", "obstacle-aware", False),
)
CONDITION_NAMES = tuple(c.name for c in CONDITIONS)


def condition(name: str) -> Condition:
    """The :class:`Condition` called ``name``."""
    for candidate in CONDITIONS:
        if candidate.name == name:
            return candidate
    raise InvalidParameterError(f"condition: expected one of {CONDITION_NAMES}, got {name!r}")


def make_obstacles(scene: PandaScene) -> ObstacleSet:
    """The cube as the controller's obstacle: ``Cuboid`` with the margin (Euclidean)."""
    obstacle = scene.obstacle
    return ObstacleSet(
        [
            Cuboid(
                center=list(obstacle.center),
                axes_lengths=[obstacle.side] * 3,
                margin=obstacle.margin,
                distance_scaling=obstacle.distance_scaling,
            )
        ]
    )


def make_velocity_field(scene: PandaScene, obstacles: ObstacleSet) -> ModulationAvoider:
    """``f(x)``: the linear DS toward the attractor, modulated around the cube."""
    task = scene.task
    base = LinearAttractor(list(task.attractor), gain=task.ds_gain, max_speed=task.ds_max_speed)
    return ModulationAvoider(base, obstacles)


def make_damping(scene: PandaScene, kind: str, obstacles: ObstacleSet) -> DampingController:
    """The damping controller of a condition (validation on the first call only)."""
    gains = scene.controller
    if kind == "obstacle-aware":
        return ObstacleAwareController(
            obstacles,
            s_obstacle=gains.s_obstacle,
            s_follow=gains.s_follow,
            s_compliant=gains.s_compliant,
            gamma_critical=gains.gamma_critical,
            speed_critical=gains.speed_critical,
            strict=False,
        )
    if kind == "velocity-preserving":
        return VelocityPreservingController(
            s_follow=gains.s_follow,
            s_compliant=gains.s_compliant,
            speed_critical=gains.speed_critical,
            strict=False,
        )
    raise InvalidParameterError(
        f"kind: expected 'obstacle-aware' or 'velocity-preserving', got {kind!r}"
    )
