"""The sphere model of the Panda's links: control points for whole-arm avoidance.

Each robot body (link) is approximated by a few spheres, centre fixed in the body frame,
radius ``r_i`` (the convention of geometric fabrics and of OSCBF). The model is the data
file ``panda_spheres.toml`` shipped with the package, fitted once to the collision geoms
of the ``example-robot-data`` Panda by ``tools/fit_panda_spheres.py``: every vertex of every
collision mesh lies inside a sphere of its body, and no sphere sticks out of its body's
collision geoms by more than 2 cm (``tests/test_whole_arm.py`` checks both).

:func:`link_spheres` reads the file (no MuJoCo needed); :func:`body_geom_vertices` gives the
vertices the fit and the test use (needs MuJoCo).
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ...exceptions import InvalidParameterError

#: The shipped sphere model.
SPHERE_FILE = Path(__file__).with_name("panda_spheres.toml")


class LinkSpheres(NamedTuple):
    """Spheres of a robot's links.

    Attributes:
        bodies: Name of each sphere's body, length S.
        centers: Centres in the body frames [m], (S, 3).
        radii: Radii [m], (S,).
    """

    bodies: tuple[str, ...]
    centers: np.ndarray
    radii: np.ndarray

    def __len__(self) -> int:  # type: ignore[override]
        return len(self.bodies)

    def without(self, bodies: Any) -> LinkSpheres:
        """The spheres of every body except ``bodies`` (names)."""
        drop = set(bodies)
        keep = np.array([b not in drop for b in self.bodies], dtype=bool)
        return LinkSpheres(
            tuple(b for b, k in zip(self.bodies, keep, strict=True) if k),
            self.centers[keep].copy(),
            self.radii[keep].copy(),
        )


def link_spheres(path: Path | str | None = None) -> LinkSpheres:
    """Read a sphere model (default: the shipped Panda model, :data:`SPHERE_FILE`).

    The file holds ``[[spheres]]`` tables with ``body`` (name), ``center`` (3 numbers, body
    frame [m]) and ``radius`` (> 0 [m]).
    """
    source = Path(SPHERE_FILE if path is None else path)
    with source.open("rb") as handle:
        data = tomllib.load(handle)
    rows = data.get("spheres")
    if not isinstance(rows, list) or not rows:
        raise InvalidParameterError(f"{source}: expected [[spheres]] tables")
    bodies, centers, radii = [], [], []
    for index, row in enumerate(rows):
        try:
            body, center, radius = str(row["body"]), row["center"], float(row["radius"])
            center = np.asarray(center, dtype=np.float64)
        except (KeyError, TypeError, ValueError) as error:
            raise InvalidParameterError(
                f"{source}: spheres[{index}] needs body, center (3 numbers), radius ({error})"
            ) from None
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise InvalidParameterError(f"{source}: spheres[{index}].center: 3 finite numbers")
        if not 0 < radius < 1:
            raise InvalidParameterError(f"{source}: spheres[{index}].radius: in (0, 1) m")
        bodies.append(body)
        centers.append(center)
        radii.append(radius)
    return LinkSpheres(tuple(bodies), np.array(centers), np.array(radii))


def body_geom_vertices(arm: Any) -> dict[str, list[np.ndarray]]:
    """Vertices of each robot body's collision geoms in the body frame [m]: per body name,
    one ``(V, 3)`` array per geom (a mesh's vertices, a box's corners)."""
    from ._deps import require_mujoco

    mujoco = require_mujoco()
    model = arm.model
    out: dict[str, list[np.ndarray]] = {}
    rotation = np.empty(9)
    for geom in arm.robot_geoms:
        geom = int(geom)
        kind = model.geom_type[geom]
        if kind == mujoco.mjtGeom.mjGEOM_MESH:
            mesh = model.geom_dataid[geom]
            start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            local = np.array(model.mesh_vert[start : start + count], dtype=np.float64)
        elif kind == mujoco.mjtGeom.mjGEOM_BOX:
            signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
            local = signs * model.geom_size[geom]
        else:  # pragma: no cover - the Panda has meshes and boxes only
            raise InvalidParameterError(f"geom {geom}: unsupported collision geom type {kind}")
        mujoco.mju_quat2Mat(rotation, model.geom_quat[geom])
        vertices = local @ rotation.reshape(3, 3).T + model.geom_pos[geom]
        name = model.body(int(model.geom_bodyid[geom])).name
        out.setdefault(name, []).append(vertices)
    return out
