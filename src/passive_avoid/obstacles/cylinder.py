"""Finite cylinders (3-D): a pole, a column, a bottle, a cylindrical MuJoCo geom."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import CYLINDER
from .._validation import as_scalar, as_vector
from ..exceptions import InvalidGeometryError, ShapeError
from .obstacle import MIN_LENGTH, Obstacle, check_lengths, signed_distance_at
from .rotation import frame_with_axis


class Cylinder(Obstacle):
    """A solid cylinder of ``radius`` and ``half_length`` about ``axis``, inflated by
    ``margin``.

    The inflated shape is the Minkowski sum of the cylinder and a ball of radius
    ``margin``: the margin rounds its edges (a negative margin shrinks the cylinder, sharp
    edges). Gamma outside is ``1 + sdf(x) / R0`` with ``sdf`` the exact Euclidean distance to
    the inflated cylinder, the normal its gradient; inside, the ray ratio
    ``|x - x_r| / rho(u)`` (as for boxes, :class:`~passive_avoid.obstacles.Cuboid`).

    The local frame has its z axis along ``axis`` (MuJoCo's convention for cylinder geoms)
    and its origin at ``center``.

    Args:
        center: Centre of the cylinder [m], shape ``(3,)``.
        axis: Direction of the cylinder's axis, shape ``(3,)``, non-zero (normalised here).
        radius: Radius [m], > 0.
        half_length: Half of the length along the axis [m], > 0.
        reference_point: In the local frame (default: the centre).
        **kwargs: ``margin``, ``distance_scaling``, velocities (see
            :class:`~passive_avoid.obstacles.obstacle.Obstacle`); ``rotation`` must be
            ``None`` (the orientation is given by ``axis``).
    """

    kind = CYLINDER

    def __init__(
        self, center: Any, axis: Any, radius: float, half_length: float, **kwargs: Any
    ) -> None:
        center = as_vector(center, "center")
        if center.shape[0] != 3:
            raise ShapeError(f"center: Cylinder is 3-D, got N = {center.shape[0]}")
        axis = as_vector(axis, "axis", 3)
        norm = float(np.linalg.norm(axis))
        if not norm >= MIN_LENGTH:
            raise InvalidGeometryError(f"axis: must be a non-zero vector, got {axis}")
        if kwargs.pop("rotation", None) is not None:
            raise InvalidGeometryError("rotation: a cylinder's orientation is given by axis")
        radius = as_scalar(radius, "radius")
        half_length = as_scalar(half_length, "half_length")
        for name, value in (("radius", radius), ("half_length", half_length)):
            if not value > 0:
                raise InvalidGeometryError(f"{name}: must be > 0, got {value}")
            check_lengths(value, name)
        super().__init__(center, rotation=frame_with_axis(axis / norm), **kwargs)
        self._radius, self._half_length = radius, half_length
        shrink = min(self.margin, 0.0)
        self._core = np.array([radius + shrink, half_length + shrink])
        if np.any(self._core <= 0):
            raise InvalidGeometryError(
                f"margin: {self.margin} makes the cylinder empty (radius {radius}, half "
                f"length {half_length})"
            )
        check_lengths(self._core, "margin", "radius and half length + negative margin")
        if signed_distance_at(self, self.reference_point) >= 0:
            raise InvalidGeometryError(
                f"reference_point: {self._reference} must lie strictly inside the inflated "
                "cylinder"
            )

    @property
    def axis(self) -> np.ndarray:
        """Unit axis at the current pose (world frame)."""
        return self._rotation[:, 2].copy()

    @property
    def radius(self) -> float:
        """Radius without margin [m]."""
        return self._radius

    @property
    def half_length(self) -> float:
        """Half length without margin [m]."""
        return self._half_length

    @property
    def bounding_radius(self) -> float:
        return float(np.hypot(*self._core) + max(self.margin, 0.0))

    def _shape_parameters(self) -> np.ndarray:
        return np.array([self._core[0], self._core[1], 0.0, max(self.margin, 0.0), 1.0])
