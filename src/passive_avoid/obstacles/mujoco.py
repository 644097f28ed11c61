"""Obstacles from a MuJoCo scene: geoms mapped to shapes, poses refreshed each step.

Imports :mod:`mujoco` only when a function is called (``import passive_avoid`` never
imports it). Geom types map to shapes: ``box`` -> :class:`Cuboid`, ``sphere`` and
``ellipsoid`` -> :class:`Ellipsoid`, ``capsule`` -> :class:`Capsule`, ``cylinder`` ->
:class:`Cylinder`, ``plane`` -> :class:`HalfSpace`, at the pose ``geom_xpos`` /
``geom_xmat`` and with the velocity of ``mj_objectVelocity``. The shapes' local frames are
the geoms' (capsules, cylinders and planes have their axis / normal along local z, as in
MuJoCo), so a pose update copies ``geom_xmat`` as it is.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._core import mujoco_rows
from ..exceptions import InvalidGeometryError, InvalidParameterError
from .capsule import Capsule
from .cuboid import Cuboid
from .cylinder import Cylinder
from .ellipsoid import Ellipsoid
from .half_space import HalfSpace
from .obstacle import Obstacle
from .obstacle_set import ObstacleSet

#: MuJoCo geom types that map to a shape.
SUPPORTED_GEOMS = ("box", "sphere", "ellipsoid", "capsule", "cylinder", "plane")


class MujocoSource(NamedTuple):
    """Where the moving obstacles of a set made by :func:`from_mujoco` come from: for each
    moving obstacle its row in the set, its geom id, its body and that body's root."""

    rows: np.ndarray
    geoms: np.ndarray
    bodies: np.ndarray
    roots: np.ndarray
    names: tuple[str | None, ...] = ()  # the geom of every obstacle of the set, in order

    def update(self, obstacles: ObstacleSet, data: Any) -> None:
        """Copy poses (``geom_xpos``, ``geom_xmat``) and velocities (``cvel`` moved to the
        geom's centre, as ``mj_objectVelocity``) into the set's packed rows."""
        if self.rows.size:
            mujoco_rows(obstacles._params, self.rows, self.geoms, self.bodies, self.roots,
                        data.geom_xpos, data.geom_xmat, data.cvel, data.subtree_com)  # fmt: skip


def _names(model: Any, kind: Any, count: int) -> list[str | None]:
    import mujoco

    return [mujoco.mj_id2name(model, kind, i) for i in range(count)]


def _listing(names: list[str | None]) -> str:
    named = [name for name in names if name]
    shown = ", ".join(repr(name) for name in named[:40])
    more = f" and {len(named) - 40} more" if len(named) > 40 else ""
    unnamed = len(names) - len(named)
    return f"{shown}{more}" + (f" ({unnamed} unnamed)" if unnamed else "")


def _ids(wanted: Any, names: list[str | None], what: str, argument: str) -> list[int]:
    if isinstance(wanted, str) or not hasattr(wanted, "__iter__"):
        raise InvalidParameterError(f"{argument}: expected a list of {what} names, got {wanted!r}")
    ids = []
    for name in wanted:
        if name not in names:
            raise InvalidParameterError(
                f"{argument}: the model has no {what} named {name!r}; its {what}s are "
                f"{_listing(names)}"
            )
        ids.append(names.index(name))
    return ids


def _subtree(model: Any, root: int) -> set[int]:
    inside = {root}
    for body in range(root + 1, model.nbody):
        if int(model.body_parentid[body]) in inside:
            inside.add(body)
    return inside


def _shape(model: Any, data: Any, geom: int, name: str, common: dict[str, Any]) -> Obstacle:
    import mujoco

    kind = int(model.geom_type[geom])
    size = np.array(model.geom_size[geom], dtype=np.float64)
    center = np.array(data.geom_xpos[geom], dtype=np.float64)
    rotation = np.array(data.geom_xmat[geom], dtype=np.float64).reshape(3, 3)
    velocity = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, geom, velocity, 0)
    moving = dict(linear_velocity=velocity[3:], angular_velocity=velocity[:3], **common)
    geom_types = mujoco.mjtGeom
    if kind == geom_types.mjGEOM_BOX:
        return Cuboid(center, 2.0 * size, rotation=rotation, **moving)
    if kind == geom_types.mjGEOM_SPHERE:
        return Ellipsoid(center, np.full(3, size[0]), rotation=rotation, **moving)
    if kind == geom_types.mjGEOM_ELLIPSOID:
        return Ellipsoid(center, size, rotation=rotation, **moving)
    axis = rotation[:, 2]
    if kind == geom_types.mjGEOM_CAPSULE:
        shape: Obstacle = Capsule(
            center - size[1] * axis, center + size[1] * axis, size[0], **moving
        )
    elif kind == geom_types.mjGEOM_CYLINDER:
        shape = Cylinder(center, axis, size[0], size[1], **moving)
    elif kind == geom_types.mjGEOM_PLANE:
        shape = HalfSpace(center, axis, **moving)
    else:
        type_name = mujoco.mjtGeom(kind).name.removeprefix("mjGEOM_").lower()
        raise InvalidGeometryError(
            f"geoms: geom {name!r} is a {type_name}, which has no obstacle shape; supported "
            f"geom types: {', '.join(SUPPORTED_GEOMS)}"
        )
    shape._set_pose(center, rotation)  # the geom's own frame (same axis / normal)
    return shape


def from_mujoco(
    model: Any,
    data: Any,
    *,
    geoms: Any = None,
    bodies: Any = None,
    robot: str | None = None,
    margin: float = 0.0,
    distance_scaling: float = 1.0,
) -> ObstacleSet:
    """An :class:`ObstacleSet` of the geoms of a MuJoCo scene at their current poses.

    Call after ``mj_forward`` (or ``mj_step1``) so that poses and velocities are current.
    Geoms are chosen by name (``geoms``), by body (``bodies``: every geom of these bodies),
    or, with neither, every colliding geom (``contype`` or ``conaffinity`` non-zero) not in
    the subtree of the body ``robot``. Obstacles follow the order of the geom ids. Geoms of
    bodies that can move (mocap bodies, bodies below a joint) are refreshed by
    :meth:`ObstacleSet.update_from_mujoco`.

    Args:
        model, data: ``mujoco.MjModel`` and ``mujoco.MjData``.
        geoms: Geom names (a missing name raises, listing the model's geoms).
        bodies: Body names.
        robot: Name of the robot's root body, whose subtree is left out when neither
            ``geoms`` nor ``bodies`` is given.
        margin: Margin of every obstacle [m].
        distance_scaling: ``R0`` of every obstacle [m].

    Raises:
        InvalidParameterError: a name the model does not have (the message lists the names
            it has).
        InvalidGeometryError: a selected geom of a type with no shape (mesh, height field,
            ...); the message lists the supported types.
    """
    import mujoco

    geom_names = _names(model, mujoco.mjtObj.mjOBJ_GEOM, model.ngeom)
    body_names = _names(model, mujoco.mjtObj.mjOBJ_BODY, model.nbody)
    selected: list[int] = []
    if geoms is not None:
        selected += _ids(geoms, geom_names, "geom", "geoms")
    if bodies is not None:
        chosen = set(_ids(bodies, body_names, "body", "bodies"))
        selected += [g for g in range(model.ngeom) if int(model.geom_bodyid[g]) in chosen]
    if geoms is None and bodies is None:
        excluded: set[int] = set()
        if robot is not None:
            excluded = _subtree(model, _ids([robot], body_names, "body", "robot")[0])
        selected = [
            g
            for g in range(model.ngeom)
            if int(model.geom_bodyid[g]) not in excluded
            and (model.geom_contype[g] or model.geom_conaffinity[g])
        ]
    selected = sorted(set(selected))
    common = dict(margin=margin, distance_scaling=distance_scaling)
    obstacles = [
        _shape(model, data, g, geom_names[g] or f"#{g}", common) for g in selected
    ]
    bodies_of = [int(model.geom_bodyid[g]) for g in selected]
    dynamic = [
        row
        for row, body in enumerate(bodies_of)
        if model.body_mocapid[body] >= 0 or model.body_weldid[body] != 0
    ]
    result = ObstacleSet(obstacles, dimension=3, moving=bool(dynamic))
    result._mujoco = MujocoSource(
        rows=np.array(dynamic, dtype=np.int64),
        geoms=np.array([selected[r] for r in dynamic], dtype=np.int64),
        bodies=np.array([bodies_of[r] for r in dynamic], dtype=np.int64),
        roots=np.array([int(model.body_rootid[bodies_of[r]]) for r in dynamic], dtype=np.int64),
        names=tuple(geom_names[g] for g in selected),
    )
    result._link_rows(result._mujoco.rows)
    return result


def update_from_mujoco(obstacles: ObstacleSet, data: Any) -> None:
    """:meth:`ObstacleSet.update_from_mujoco` as a function."""
    obstacles.update_from_mujoco(data)


__all__ = ["SUPPORTED_GEOMS", "MujocoSource", "from_mujoco", "update_from_mujoco"]
