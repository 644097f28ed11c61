"""Box obstacles (hyper-rectangles), any dimension, Minkowski-inflated by the margin."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from .._jit import jit
from .._validation import as_vector
from ..exceptions import InvalidGeometryError, InvalidParameterError
from ._geometry import LOCAL, OFFSET, POINT, WORK_ROWS, G, U
from .obstacle import Obstacle, check_lengths

CUBOID = 1
_NEWTON_STEPS = 60


@jit
def rounded_box_distance(work, source, params, k, shape_at):
    """Exact signed Euclidean distance from ``work[source]`` to the rounded box.

    ``params[k, shape_at:]`` holds the core half lengths ``h`` (N) and the rounding
    radius. Writes ``work[OFFSET] = p - clamp(p, -h, h)``, the vector from the nearest
    core-box point to ``p``.
    """
    n = work.shape[1]
    radius = params[k, shape_at + n]
    outside = 0.0
    inside = -np.inf
    for i in range(n):
        p = work[source, i]
        excess = abs(p) - params[k, shape_at + i]
        if excess > 0.0:
            work[OFFSET, i] = excess if p >= 0.0 else -excess
            outside += excess * excess
        else:
            work[OFFSET, i] = 0.0
        inside = max(inside, excess)
    if outside > 0.0:
        return np.sqrt(outside) - radius
    return inside - radius


@jit
def rounded_box_gradient(work, source, params, k, shape_at):
    """Unit gradient of :func:`rounded_box_distance` at ``work[source]`` -> ``work[G]``.

    Uses ``work[OFFSET]`` from that call; on the core box (zero offset) the face normal
    of the axis with the largest excess.
    """
    n = work.shape[1]
    norm2 = 0.0
    for i in range(n):
        norm2 += work[OFFSET, i] * work[OFFSET, i]
    if norm2 > 0.0:
        scale = 1.0 / np.sqrt(norm2)
        for i in range(n):
            work[G, i] = work[OFFSET, i] * scale
        return
    best = 0
    best_excess = -np.inf
    for i in range(n):
        work[G, i] = 0.0
        excess = abs(work[source, i]) - params[k, shape_at + i]
        if excess > best_excess:
            best, best_excess = i, excess
    work[G, best] = 1.0 if work[source, best] >= 0.0 else -1.0


@jit
def rounded_box_boundary(work, params, k, reference_at, shape_at):
    """Ray from the reference point along ``u = work[U]`` to the rounded box; ``rho``.

    Starts at the exit point of the box grown by the radius (slab method), which lies on
    or outside the rounded box, then runs Newton steps on the signed distance along the
    ray. That function is convex with a single root, so Newton converges monotonically
    from the outside (typically in 2-4 steps). Writes the surface gradient into ``work[G]``.
    """
    n = work.shape[1]
    radius = params[k, shape_at + n]
    rho = np.inf
    largest = 0.0
    for i in range(n):
        half = params[k, shape_at + i]
        largest = max(largest, half)
        u = work[U, i]
        if u > 0.0:
            rho = min(rho, (half + radius - params[k, reference_at + i]) / u)
        elif u < 0.0:
            rho = min(rho, (-half - radius - params[k, reference_at + i]) / u)
    tolerance = 1e-14 * (radius + largest)
    for _ in range(_NEWTON_STEPS):
        for i in range(n):
            work[POINT, i] = params[k, reference_at + i] + rho * work[U, i]
        signed = rounded_box_distance(work, POINT, params, k, shape_at)
        if signed <= tolerance:
            break
        rounded_box_gradient(work, POINT, params, k, shape_at)
        slope = 0.0
        for i in range(n):
            slope += work[G, i] * work[U, i]
        rho -= signed / slope
    rounded_box_gradient(work, POINT, params, k, shape_at)
    return rho


def box_signed_distance(point: np.ndarray, half_lengths: np.ndarray, radius: float) -> float:
    """:func:`rounded_box_distance` of one point (Python entry, for validation)."""
    n = point.shape[0]
    work = np.zeros((WORK_ROWS, n))
    work[LOCAL] = point
    return float(
        rounded_box_distance(work, LOCAL, np.concatenate([half_lengths, [radius]])[None], 0, 0)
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
