"""The five controllers of the comparison, built from a scene's own values.

Every free value is chosen once, by a rule stated here and in ``docs/comparison.md``,
from the scene's published gains; none is tuned to make a controller win:

* ``velocity_preserving`` and ``obstacle_aware``: the scene's tables (the authors' values);
* ``authors``: :class:`~passive_avoid.experiments.baselines.AuthorsObstacleAwareController`
  with the obstacle-aware table;
* ``cbf``: :class:`~passive_avoid.control.CBFSafetyFilter` on the velocity-preserving
  controller, ``a1 = 2 lambda``, ``a0 = lambda^2`` with ``lambda = s_c / m`` (the rate at
  which the nominal controller lets a velocity error across ``f`` decay);
* ``energy_tank``: :class:`~passive_avoid.control.EnergyTankController` on the
  obstacle-aware controller, ``K = s_f^2 / (4 m)`` (the spring-damper is critically damped
  at the attractor), ``R = max_speed / gain`` (the spring takes over where the desired
  velocity is no longer saturated), tank ``initial_level = upper = m v_max^2`` (twice the
  kinetic energy at the field's speed cap).
"""

from __future__ import annotations

from typing import Any, NamedTuple

from ...control import (
    CBFSafetyFilter,
    EnergyTankController,
    ObstacleAwareController,
    VelocityPreservingController,
)
from ...obstacles import ObstacleSet
from ..baselines import AuthorsObstacleAwareController

#: Names of the controllers, in the order of the tables.
CONTROLLERS = ("velocity_preserving", "obstacle_aware", "authors", "cbf", "energy_tank")
#: Labels used in tables and figures.
LABELS = {
    "velocity_preserving": "velocity-preserving",
    "obstacle_aware": "obstacle-aware (ours)",
    "authors": "authors' formula",
    "cbf": "CBF filter on velocity-preserving",
    "energy_tank": "energy tank (obstacle-aware + spring)",
}


class Built(NamedTuple):
    """A controller and the damping controller whose ``D`` the energy metric uses."""

    name: str
    controller: Any
    damping: Any


def _table(scene, name: str) -> dict[str, Any]:
    table = dict(scene.controller(name).table.data)
    table.pop("type", None)
    return table


def _controller_names(scene) -> tuple[str, str]:
    """The scene's (velocity-preserving, obstacle-aware) controller names."""
    kinds = {part.type: part.name for part in scene.controllers}
    return kinds["velocity_preserving"], kinds["obstacle_aware"]


def cbf_gains(s_compliant: float, mass: float) -> tuple[float, float]:
    """``(a1, a0) = (2 lambda, lambda^2)`` with ``lambda = s_c / m`` [1/s, 1/s^2]."""
    rate = s_compliant / mass
    return 2.0 * rate, rate * rate


def build(name: str, scene, obstacles: ObstacleSet) -> Built:
    """Controller ``name`` of :data:`CONTROLLERS` for a point-mass ``scene``."""
    vp_name, oa_name = _controller_names(scene)
    mass = float(scene.plant.mass)
    vp = VelocityPreservingController(**_table(scene, vp_name))
    oa = ObstacleAwareController(obstacles, **_table(scene, oa_name))
    if name == "velocity_preserving":
        return Built(name, vp, vp)
    if name == "obstacle_aware":
        return Built(name, oa, oa)
    if name == "authors":
        authors = AuthorsObstacleAwareController(obstacles, **_table(scene, oa_name))
        return Built(name, authors, authors)
    if name == "cbf":
        a1, a0 = cbf_gains(vp.s_compliant, mass)
        return Built(name, CBFSafetyFilter(vp, obstacles, alpha1=a1, alpha0=a0, mass=mass), vp)
    if name == "energy_tank":
        dynamics = scene.dynamics.table.data
        speed, gain = float(dynamics["max_speed"]), float(dynamics["gain"])
        tank = EnergyTankController(
            oa,
            scene.dynamics.attractor,
            oa.s_follow**2 / (4.0 * mass),
            dt=scene.plant.dt,
            mass=mass,
            initial_level=mass * speed**2,
            stiffness_radius=speed / gain,
        )
        return Built(name, tank, oa)
    raise KeyError(name)
