"""Half-spaces: a floor, a wall, a table top (the obstacle is everything behind a plane)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._core import HALF_SPACE
from .._validation import as_vector
from ..exceptions import InvalidGeometryError
from .obstacle import MIN_LENGTH, Obstacle
from .rotation import frame_with_axis


class HalfSpace(Obstacle):
    """The obstacle ``{x : n . (x - point) <= margin}``; the free space is on the side of
    the outward ``normal`` n.

    With the signed distance ``d = n . (x - point) - margin`` (exact, Euclidean):
    ``Gamma = 1 + d / R0`` for ``d >= 0`` and ``Gamma = 1 / (1 - d / R0)`` for ``d < 0``
    (continuous, monotone, positive; 1 on the plane, 0 infinitely deep). The normal is
    ``n`` everywhere. **Reading:** the reference point lies at infinity on the side
    ``-n``, so the reference direction (eq:modulated_ds) is ``n`` everywhere;
    :attr:`reference_point` returns ``point``, on the plane.

    The local frame has its last axis along ``n`` (MuJoCo's plane geoms: z) and its origin
    at ``point``.

    Args:
        point: A point on the plane [m], shape ``(N,)``.
        normal: Outward normal, shape ``(N,)``, non-zero (normalised here).
        **kwargs: ``margin`` (moves the plane by ``margin`` along ``n``),
            ``distance_scaling``, velocities (see
            :class:`~passive_avoid.obstacles.obstacle.Obstacle`).
    """

    kind = HALF_SPACE

    def __init__(self, point: Any, normal: Any, **kwargs: Any) -> None:
        point = as_vector(point, "point")
        normal = as_vector(normal, "normal", point.shape[0])
        norm = float(np.linalg.norm(normal))
        if not norm >= MIN_LENGTH:
            raise InvalidGeometryError(f"normal: must be a non-zero vector, got {normal}")
        for key in ("rotation", "reference_point"):
            if kwargs.pop(key, None) is not None:
                raise InvalidGeometryError(
                    f"{key}: a half-space is given by its point and normal only"
                )
        super().__init__(point, rotation=frame_with_axis(normal / norm), **kwargs)

    @property
    def normal(self) -> np.ndarray:
        """Unit outward normal at the current pose."""
        return self._rotation[:, -1].copy()

    @property
    def point(self) -> np.ndarray:
        """The point on the (uninflated) plane [m]."""
        return self._center.copy()

    @property
    def bounding_radius(self) -> float:
        return math.inf

    def _shape_parameters(self) -> np.ndarray:
        block = np.zeros(self.dimension + 2)
        block[0] = self.margin
        return block
