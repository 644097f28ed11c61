"""Boundary obstacles: the free space is the inside of a bounded shape (a room, a cell, the
reachable workspace box)."""

from __future__ import annotations

import numpy as np

from .._core import BOUNDARY, inflated_shape
from .._validation import as_scalar
from ..exceptions import InvalidGeometryError
from .obstacle import MAX_LENGTH, Obstacle


class Boundary(Obstacle):
    """The outside of ``shape`` is the obstacle, its inside the free space.

    **Reading (boundary).** With the shape's own ray geometry from its reference point
    (``t = |x - x_r| / rho(u)``, ``t < 1`` inside the shape):

    * in the free space, ``Gamma = 1 + rho (1 - t) / (R0 t)``: 1 on the wall, about
      ``1 + (distance to the wall along the ray) / R0`` near it, growing to infinity at the
      reference point (capped at ``passive_avoid._core.MAX_GAMMA``), so that the wall's
      influence fades toward the middle of the room;
    * in the wall (outside the shape), ``Gamma = 1 / Gamma_shape`` (positive, < 1);
    * the normal is ``grad Gamma / |grad Gamma|``, pointing into the free space, and is
      continuous across the wall; the reference direction is ``(x_r - x) / |x_r - x|``
      (toward the reference point), so that ``r . n > 0`` in the free space;
    * ``distance`` is the shape's signed distance with the opposite sign (positive in the
      free space; Euclidean for boxes, capsules and cylinders).

    ``shape`` keeps its own margin (which grows the shape); the boundary's ``margin``
    moves the wall into the free space (the shape shrunk by ``margin``: exact for boxes,
    capsules and cylinders, semi-axes / radius minus ``margin`` for ellipsoids and star
    shapes) and must stay below half the depth of the reference point in the shape.

    Args:
        shape: A bounded obstacle (ellipsoid, box, capsule, cylinder, star shape); its
            pose, reference point, ``distance_scaling`` and velocities are the boundary's.
        margin: Safety margin inside the wall [m], >= 0.
    """

    def __init__(self, shape: Obstacle, *, margin: float = 0.0) -> None:
        if not isinstance(shape, Obstacle):
            raise InvalidGeometryError(f"shape: expected an Obstacle, got {type(shape).__name__}")
        if isinstance(shape, Boundary) or not shape.is_bounded or shape.kind < 0:
            raise InvalidGeometryError(
                f"shape: a boundary needs a bounded shape (ellipsoid, box, capsule, cylinder, "
                f"star shape), got {type(shape).__name__}"
            )
        inward = as_scalar(margin, "margin", nonnegative=True)
        if inward > MAX_LENGTH:
            raise InvalidGeometryError(f"margin: must be <= {MAX_LENGTH:.0e} m, got {inward}")
        moves_on_path = shape.motion is not None  # the room follows the shape's path
        super().__init__(
            shape.anchor if moves_on_path else shape.center,
            rotation=shape.rotation,
            reference_point=shape.local_reference_point,
            distance_scaling=shape.distance_scaling,
            linear_velocity=None if moves_on_path else shape.linear_velocity,
            angular_velocity=shape.angular_velocity if shape.dimension in (2, 3) else None,
            motion=shape.motion,
        )
        self._margin = inward
        self._shape = shape
        self.kind = BOUNDARY + shape.kind
        block = np.ascontiguousarray(shape._shape_parameters(), dtype=np.float64)
        self._block = np.empty_like(block)
        rest = inflated_shape(shape.kind, True, block, self._reference, inward, self._block)
        if rest > 0:
            raise InvalidGeometryError(
                f"margin: {inward} m moves the wall past half the depth of the reference "
                f"point in the shape ({inward - rest:.3g} m at most)"
            )

    @property
    def shape(self) -> Obstacle:
        """The shape whose inside is the free space (its pose as at construction)."""
        return self._shape

    @property
    def bounding_radius(self) -> float:
        return self._shape.bounding_radius

    @property
    def is_bounded(self) -> bool:
        return False  # the obstacle is the outside of the shape

    def _shape_parameters(self) -> np.ndarray:
        return self._block.copy()

    def __repr__(self) -> str:
        return f"Boundary({self._shape!r}, margin={self._margin})"
