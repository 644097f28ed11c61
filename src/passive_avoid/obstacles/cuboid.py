"""Box obstacles (hyper-rectangles), any dimension, Minkowski-inflated by the margin."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from .._core import CUBOID
from .._core import box_signed_distance as _box_signed_distance
from .._validation import as_vector
from ..exceptions import InvalidGeometryError, InvalidParameterError
from .obstacle import Obstacle, check_lengths


def box_signed_distance(point: np.ndarray, half_lengths: np.ndarray, radius: float) -> float:
    """Exact signed Euclidean distance from ``point`` to the box of core half lengths
    ``half_lengths`` grown by ``radius`` (the geometry kernel's box distance, for
    validation)."""
    return float(
        _box_signed_distance(
            np.ascontiguousarray(point, dtype=np.float64),
            np.ascontiguousarray(half_lengths, dtype=np.float64),
            float(radius),
        )
    )


class Cuboid(Obstacle):
    """Box with full side lengths ``axes_lengths`` (local frame), inflated by ``margin``.

    The inflated shape is the Minkowski sum of the box and a ball of radius ``margin``
    (rounded edges and corners). A negative margin shrinks the box (sharp corners).

    **Reading (box distance).** With ``distance="euclidean"`` (default) Gamma outside is
    ``1 + sdf(x) / R0`` with ``sdf`` the exact Euclidean distance to the inflated box and
    the normal its gradient, i.e. the direction from the nearest core-box point. This is
    what the authors' box experiments compute, and only it reproduces their numbers.
    ``distance="ray"`` uses the paper's ray formula ``1 + (|x - x_r| - rho(u)) / R0``.
    Inside, both use ``Gamma = |x - x_r| / rho(u)``. :meth:`ObstacleSet.distance` is always
    the exact signed Euclidean distance for boxes.

    Args:
        center: Box center [m], shape ``(N,)``.
        axes_lengths: Full side lengths [m], shape ``(N,)``.
        distance: ``"euclidean"`` or ``"ray"`` (see above).
        **kwargs: See :class:`~passive_avoid.obstacles.obstacle.Obstacle`.
    """

    kind = CUBOID

    def __init__(
        self,
        center: Any,
        axes_lengths: Any,
        *,
        distance: Literal["euclidean", "ray"] = "euclidean",
        **kwargs: Any,
    ) -> None:
        super().__init__(center, **kwargs)
        self._axes_lengths = as_vector(axes_lengths, "axes_lengths", self.dimension)
        if np.any(self._axes_lengths <= 0):
            raise InvalidGeometryError(f"axes_lengths: must all be > 0, got {self._axes_lengths}")
        check_lengths(self._axes_lengths, "axes_lengths")
        if distance not in ("euclidean", "ray"):
            raise InvalidParameterError(
                f"distance: expected 'euclidean' or 'ray', got {distance!r}"
            )
        self._distance_mode = distance
        self._core = 0.5 * self._axes_lengths + min(self.margin, 0.0)
        self._radius = max(self.margin, 0.0)
        if np.any(self._core <= 0):
            raise InvalidGeometryError(
                f"margin: {self.margin} makes the box empty (half lengths "
                f"{0.5 * self._axes_lengths})"
            )
        check_lengths(self._core, "margin", "half lengths + negative margin")
        if box_signed_distance(self._reference, self._core, self._radius) >= 0:
            raise InvalidGeometryError(
                f"reference_point: {self._reference} must lie strictly inside the inflated box"
            )

    @property
    def axes_lengths(self) -> np.ndarray:
        """Full side lengths without margin [m]."""
        return self._axes_lengths.copy()

    @property
    def distance_mode(self) -> str:
        """``"euclidean"`` or ``"ray"``."""
        return self._distance_mode

    @property
    def bounding_radius(self) -> float:
        return float(np.linalg.norm(self._core) + self._radius)

    def _shape_parameters(self) -> np.ndarray:
        euclidean = 1.0 if self._distance_mode == "euclidean" else 0.0
        return np.concatenate([self._core, [self._radius, euclidean]])
