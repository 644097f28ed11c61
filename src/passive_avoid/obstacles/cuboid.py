"""Box obstacles (hyper-rectangles), any dimension, Minkowski-inflated by the margin."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from .._jit import jit
from .._validation import as_vector
from ..exceptions import InvalidGeometryError, InvalidParameterError
from .obstacle import Obstacle

CUBOID = 1
_NEWTON_STEPS = 60


@jit
def rounded_box_distance(p, half_lengths, radius, offset):
    """Exact signed Euclidean distance from ``p`` to the box rounded by ``radius``.

    Writes ``offset = p - clamp(p, -h, h)`` (from the nearest core-box point to ``p``).
    """
    outside = 0.0
    inside = -np.inf
    for i in range(p.shape[0]):
        excess = abs(p[i]) - half_lengths[i]
        if excess > 0.0:
            offset[i] = excess if p[i] >= 0.0 else -excess
            outside += excess * excess
        else:
            offset[i] = 0.0
        inside = max(inside, excess)
    if outside > 0.0:
        return np.sqrt(outside) - radius
    return inside - radius


@jit
def rounded_box_gradient(p, half_lengths, offset, g):
    """Unit gradient of :func:`rounded_box_distance` at ``p`` (``offset`` from it)."""
    norm2 = 0.0
    for i in range(p.shape[0]):
        norm2 += offset[i] * offset[i]
    if norm2 > 0.0:
        scale = 1.0 / np.sqrt(norm2)
        for i in range(p.shape[0]):
            g[i] = offset[i] * scale
        return
    best = 0
    for i in range(p.shape[0]):
        g[i] = 0.0
        if abs(p[i]) - half_lengths[i] > abs(p[best]) - half_lengths[best]:
            best = i
    g[best] = 1.0 if p[best] >= 0.0 else -1.0


@jit
def rounded_box_boundary(u, reference, half_lengths, radius, point, offset, g):
    """Ray from ``reference`` along ``u`` to the rounded box surface; returns ``rho``.

    Starts at the exit point of the box grown by ``radius`` (slab method), which lies on or
    outside the rounded box, then runs Newton steps on the signed distance along the ray.
    That function is convex with a single root, so Newton converges monotonically from
    the outside (typically in 2-4 steps). Writes the surface gradient into ``g``.
    """
    n = u.shape[0]
    rho = np.inf
    for i in range(n):
        if u[i] > 0.0:
            rho = min(rho, (half_lengths[i] + radius - reference[i]) / u[i])
        elif u[i] < 0.0:
            rho = min(rho, (-half_lengths[i] - radius - reference[i]) / u[i])
    tolerance = 1e-14 * (radius + half_lengths.max())
    for _ in range(_NEWTON_STEPS):
        for i in range(n):
            point[i] = reference[i] + rho * u[i]
        signed = rounded_box_distance(point, half_lengths, radius, offset)
        if signed <= tolerance:
            break
        rounded_box_gradient(point, half_lengths, offset, g)
        slope = 0.0
        for i in range(n):
            slope += g[i] * u[i]
        rho -= signed / slope
    rounded_box_gradient(point, half_lengths, offset, g)
    return rho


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
        offset = np.empty(self.dimension)
        if rounded_box_distance(self._reference, self._core, self._radius, offset) >= 0:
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

    def _shape_parameters(self) -> np.ndarray:
        euclidean = 1.0 if self._distance_mode == "euclidean" else 0.0
        return np.concatenate([self._core, [self._radius, euclidean]])
