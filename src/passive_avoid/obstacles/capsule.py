"""Capsules: a segment swept by a ball (an arm, a leg, a pole with round ends), any N."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import CAPSULE
from .._validation import as_scalar, as_vector
from ..exceptions import InvalidGeometryError
from .obstacle import MIN_LENGTH, Obstacle, check_lengths, signed_distance_at
from .rotation import frame_with_axis


class Capsule(Obstacle):
    """All points within ``radius`` of the segment ``start``-``end``, inflated by ``margin``.

    The inflated shape is the capsule of radius ``radius + margin`` (a negative margin
    shrinks it). Like a box (:class:`~passive_avoid.obstacles.Cuboid`), Gamma outside is
    ``1 + sdf(x) / R0`` with ``sdf`` the exact Euclidean distance to the inflated capsule
    (distance to the segment minus the radius), the normal its gradient (the direction from
    the nearest point of the segment); inside, the ray ratio ``|x - x_r| / rho(u)``.

    The local frame has its last axis along ``end - start`` and its origin at the
    midpoint (the :attr:`center`); the other axes are arbitrary (the shape is symmetric).

    Args:
        start, end: End points of the segment [m], shape ``(N,)``, distinct.
        radius: Radius [m], > 0.
        reference_point: In the local frame (default: the midpoint); must lie strictly
            inside the inflated capsule.
        **kwargs: ``margin``, ``distance_scaling``, ``linear_velocity``,
            ``angular_velocity`` (see :class:`~passive_avoid.obstacles.obstacle.Obstacle`);
            ``rotation`` must be ``None`` (the orientation is given by the segment).
    """

    kind = CAPSULE

    def __init__(self, start: Any, end: Any, radius: float, **kwargs: Any) -> None:
        start = as_vector(start, "start")
        end = as_vector(end, "end", start.shape[0])
        if kwargs.pop("rotation", None) is not None:
            raise InvalidGeometryError(
                "rotation: a capsule's orientation is given by start and end"
            )
        axis = end - start
        length = float(np.linalg.norm(axis))
        if not length >= MIN_LENGTH:
            raise InvalidGeometryError(
                f"end: must differ from start (a zero-length capsule axis, |end - start| = "
                f"{length:.3g} m)"
            )
        check_lengths(length, "end", "|end - start|")
        radius = as_scalar(radius, "radius")
        if not radius > 0:
            raise InvalidGeometryError(f"radius: must be > 0, got {radius}")
        check_lengths(radius, "radius")
        super().__init__(0.5 * (start + end), rotation=frame_with_axis(axis / length), **kwargs)
        self._half_length = 0.5 * length
        self._radius = radius
        inflated = radius + self.margin
        if not inflated > 0:
            raise InvalidGeometryError(
                f"margin: {self.margin} makes the capsule empty (radius + margin = {inflated})"
            )
        check_lengths(inflated, "margin", "radius + margin")
        if signed_distance_at(self, self.reference_point) >= 0:
            raise InvalidGeometryError(
                f"reference_point: {self._reference} must lie strictly inside the inflated capsule"
            )

    @property
    def start(self) -> np.ndarray:
        """First end point of the segment at the current pose [m]."""
        return self._center - self._half_length * self._rotation[:, -1]

    @property
    def end(self) -> np.ndarray:
        """Second end point of the segment at the current pose [m]."""
        return self._center + self._half_length * self._rotation[:, -1]

    @property
    def radius(self) -> float:
        """Radius without margin [m]."""
        return self._radius

    @property
    def length(self) -> float:
        """Length of the segment [m]."""
        return 2.0 * self._half_length

    @property
    def bounding_radius(self) -> float:
        return self._half_length + self._radius + max(self.margin, 0.0)

    def _shape_parameters(self) -> np.ndarray:
        n = self.dimension
        block = np.zeros(n + 2)
        block[n - 1] = self._half_length
        block[n] = self._radius + self.margin
        block[n + 1] = 1.0  # Euclidean Gamma outside
        return block
