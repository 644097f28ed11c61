"""Ellipsoid obstacles, any dimension."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._jit import jit
from .._validation import as_vector
from ..exceptions import InvalidGeometryError
from ._geometry import G, U
from .obstacle import Obstacle, check_lengths

ELLIPSOID = 0


@jit
def ellipsoid_boundary(work, params, k, reference_at, axes_at):
    """Ray from the reference point along ``u = work[U]`` to ``sum (p_i / a_i)^2 = 1``.

    ``params[k, reference_at:]`` holds the reference point and ``params[k, axes_at:]`` the
    (inflated) semi-axes. Solves the quadratic for the positive root (stable form) and
    writes the surface gradient ``p / a^2`` at the boundary point into ``work[G]``.
    Returns ``rho``.
    """
    n = work.shape[1]
    a = 0.0
    b = 0.0
    c = -1.0
    for i in range(n):
        ui = work[U, i] / params[k, axes_at + i]
        ri = params[k, reference_at + i] / params[k, axes_at + i]
        a += ui * ui
        b += 2.0 * ri * ui
        c += ri * ri
    root = np.sqrt(max(b * b - 4.0 * a * c, 0.0))
    rho = -2.0 * c / (b + root) if b > 0.0 else (root - b) / (2.0 * a)
    for i in range(n):
        axis = params[k, axes_at + i]
        work[G, i] = (params[k, reference_at + i] + rho * work[U, i]) / (axis * axis)
    return rho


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
