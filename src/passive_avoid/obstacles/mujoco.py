"""Obstacles from a MuJoCo scene: geoms mapped to shapes, poses refreshed each step.

Reads the ``MjModel`` / ``MjData`` it is given and never imports :mod:`mujoco`
itself (``import passive_avoid`` does not import it). Geom types map to shapes:
``box`` -> :class:`Cuboid`, ``sphere`` and
``ellipsoid`` -> :class:`Ellipsoid`, ``capsule`` -> :class:`Capsule`, ``cylinder`` ->
:class:`Cylinder`, ``plane`` -> :class:`HalfSpace`, at the pose ``geom_xpos`` /
``geom_xmat`` and with the velocity of ``mj_objectVelocity``. The shapes' local frames are
the geoms' (capsules, cylinders and planes have their axis / normal along local z, as in
MuJoCo), so a pose update copies ``geom_xmat`` as it is.

MuJoCo has no velocity for a mocap body (it is moved by writing ``mocap_pos`` /
``mocap_quat``; its ``cvel`` stays 0): the velocities of geoms on mocap bodies are the
backward differences of their poses between two updates at different ``data.time``
(:class:`MocapVelocities`), what a motion-capture tracker gives.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._core import mocap_rows, mujoco_rows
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
#: MuJoCo's geom type codes (``mjtGeom``), stable across its versions.
GEOM_TYPES = {0: "plane", 1: "hfield", 2: "sphere", 3: "capsule", 4: "ellipsoid",
              5: "cylinder", 6: "box", 7: "mesh", 8: "sdf"}  # fmt: skip


class MocapVelocities:
    """Velocities of the geoms on mocap bodies, from their poses at successive updates.

    Between two updates at times ``t0 < t1`` the linear velocity is ``(c1 - c0) / (t1 -
    t0)`` and the angular velocity (world frame) the rotation vector of ``R1 R0^T`` over
    ``t1 - t0``: exact for constant velocities, and the velocity at ``t1 - dt / 2``
    otherwise (a backward difference, as a tracker computes it). The first update, and one
    after the time went back (a reset), gives 0; an update at the same time keeps the last
    estimate.

    Args:
        rows: The set's rows of the geoms on mocap bodies.
    """

    def __init__(self, rows: np.ndarray) -> None:
        self.rows = np.ascontiguousarray(rows, dtype=np.int64)
        self._time: float | None = None
        self._center = np.zeros((self.rows.size, 3))
        self._rotation = np.zeros((self.rows.size, 9))
        self._velocity = np.zeros((self.rows.size, 6))  # linear, angular

    def update(self, params: np.ndarray, time: float) -> None:
        """Estimate the velocities from the poses just written into ``params[rows]`` at
        ``time`` [s], and write them there (one compiled call: the rotation vector of the
        turn between the poses, ``rotation_vector`` of the core)."""
        time = float(time)
        if self._time is None or time < self._time:
            mode, step = 0, 0.0
        elif time > self._time:
            mode, step = 1, time - self._time
        else:
            mode, step = 2, 0.0
        mocap_rows(params, self.rows, self._center, self._rotation, self._velocity, step, mode)
        if mode != 2:
            self._time = time


class MujocoSource(NamedTuple):
    """Where the moving obstacles of a set made by :func:`from_mujoco` come from: for each
    moving obstacle its row in the set, its geom id, its body and that body's root; the
    velocities of those on mocap bodies (:class:`MocapVelocities`)."""

    rows: np.ndarray
    geoms: np.ndarray
    bodies: np.ndarray
    roots: np.ndarray
    names: tuple[str | None, ...] = ()  # the geom of every obstacle of the set, in order
    mocap: MocapVelocities | None = None

    def update(self, obstacles: ObstacleSet, data: Any) -> None:
        """Copy poses (``geom_xpos``, ``geom_xmat``) and velocities (``cvel`` moved to the
        geom's centre, as ``mj_objectVelocity``; differences of poses on mocap bodies) into
        the set's packed rows."""
        if self.rows.size:
            mujoco_rows(obstacles._params, self.rows, self.geoms, self.bodies, self.roots,
                        data.geom_xpos, data.geom_xmat, data.cvel, data.subtree_com)  # fmt: skip
        if self.mocap is not None:
            self.mocap.update(obstacles._params, float(data.time))


def _names(view: Any, count: int) -> list[str | None]:
    """Names of ``model.geom(i)`` / ``model.body(i)`` (``None`` for unnamed ones)."""
    return [view(i).name or None for i in range(count)]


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
    """The shape of geom ``geom`` at its pose (velocities are filled in afterwards)."""
    kind = GEOM_TYPES.get(int(model.geom_type[geom]), f"type {int(model.geom_type[geom])}")
    size = np.array(model.geom_size[geom], dtype=np.float64)
    center = np.array(data.geom_xpos[geom], dtype=np.float64)
    rotation = np.array(data.geom_xmat[geom], dtype=np.float64).reshape(3, 3)
    if kind == "box":
        return Cuboid(center, 2.0 * size, rotation=rotation, **common)
    if kind == "sphere":
        return Ellipsoid(center, np.full(3, size[0]), rotation=rotation, **common)
    if kind == "ellipsoid":
        return Ellipsoid(center, size, rotation=rotation, **common)
    axis = rotation[:, 2]
    if kind == "capsule":
        shape: Obstacle = Capsule(
            center - size[1] * axis, center + size[1] * axis, size[0], **common
        )
    elif kind == "cylinder":
        shape = Cylinder(center, axis, size[0], size[1], **common)
    elif kind == "plane":
        shape = HalfSpace(center, axis, **common)
    else:
        type_name = kind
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
    geom_names = _names(model.geom, model.ngeom)
    body_names = _names(model.body, model.nbody)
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
    obstacles = [_shape(model, data, g, geom_names[g] or f"#{g}", common) for g in selected]
    bodies_of = [int(model.geom_bodyid[g]) for g in selected]
    dynamic = [
        row
        for row, body in enumerate(bodies_of)
        if model.body_mocapid[body] >= 0 or model.body_weldid[body] != 0
    ]
    result = ObstacleSet(obstacles, dimension=3, moving=bool(dynamic))
    mocap = [row for row in dynamic if model.body_mocapid[bodies_of[row]] >= 0]
    result._mujoco = MujocoSource(
        rows=np.array(dynamic, dtype=np.int64),
        geoms=np.array([selected[r] for r in dynamic], dtype=np.int64),
        bodies=np.array([bodies_of[r] for r in dynamic], dtype=np.int64),
        roots=np.array([int(model.body_rootid[bodies_of[r]]) for r in dynamic], dtype=np.int64),
        names=tuple(geom_names[g] for g in selected),
        mocap=MocapVelocities(np.array(mocap, dtype=np.int64)) if mocap else None,
    )
    # velocities of every geom from cvel, as mj_objectVelocity computes them
    every = np.arange(len(selected), dtype=np.int64)
    MujocoSource(
        every,
        np.array(selected, dtype=np.int64),
        np.array(bodies_of, dtype=np.int64),
        np.array([int(model.body_rootid[b]) for b in bodies_of], dtype=np.int64),
    ).update(result, data)
    if result._mujoco.mocap is not None:  # the tracker's first pose
        result._mujoco.mocap.update(result._params, float(data.time))
    result._link_rows(every)
    result._moving = result._moving or any(o.is_moving for o in obstacles)
    return result


def update_from_mujoco(obstacles: ObstacleSet, data: Any) -> None:
    """:meth:`ObstacleSet.update_from_mujoco` as a function."""
    obstacles.update_from_mujoco(data)


__all__ = [
    "SUPPORTED_GEOMS",
    "MocapVelocities",
    "MujocoSource",
    "from_mujoco",
    "update_from_mujoco",
]
