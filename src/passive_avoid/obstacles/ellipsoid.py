"""Ellipsoid obstacles, any dimension."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import ELLIPSOID
from .._validation import as_vector
from ..exceptions import InvalidGeometryError
from .obstacle import Obstacle, check_lengths


class Ellipsoid(Obstacle):
    """Ellipsoid with semi-axes ``semi_axes`` (local frame), inflated by ``margin``.

    The inflated shape has semi-axes ``semi_axes + margin``, so that
    ``rho(u) = 1 / |A^{-1} R^T u|`` with ``A = diag(semi_axes + margin)`` for a centered
    reference point. ``distance`` is the ray distance ``|x - x_r| - rho(u)`` (the paper's
    ``|x - x_b|``), negative inside.

    Args:
        center: Center [m], shape ``(N,)``.
        semi_axes: Semi-axis lengths [m], shape ``(N,)``.
        **kwargs: See :class:`~passive_avoid.obstacles.obstacle.Obstacle`.
    """

    kind = ELLIPSOID

    def __init__(self, center: Any, semi_axes: Any, **kwargs: Any) -> None:
        super().__init__(center, **kwargs)
        self._semi_axes = as_vector(semi_axes, "semi_axes", self.dimension)
        if np.any(self._semi_axes <= 0):
            raise InvalidGeometryError(f"semi_axes: must all be > 0, got {self._semi_axes}")
        check_lengths(self._semi_axes, "semi_axes")
        inflated = self._semi_axes + self.margin
        if np.any(inflated <= 0):
            raise InvalidGeometryError(
                f"margin: {self.margin} makes the ellipsoid empty (semi_axes + margin = "
                f"{inflated})"
            )
        check_lengths(inflated, "margin", "semi_axes + margin")
        if float(np.sum((self._reference / inflated) ** 2)) >= 1.0:
            raise InvalidGeometryError(
                f"reference_point: {self._reference} must lie strictly inside the "
                "inflated ellipsoid"
            )

    @property
    def semi_axes(self) -> np.ndarray:
        """Semi-axis lengths without margin [m]."""
        return self._semi_axes.copy()

    @property
    def bounding_radius(self) -> float:
        return float(np.max(self._semi_axes + self.margin))

    def _shape_parameters(self) -> np.ndarray:
        return np.concatenate([self._semi_axes + self.margin, [0.0, 0.0]])
