"""Obstacle-avoiding velocity by modulation (eq:modulated_ds, eq:eigenvalues)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_points, flat
from ..exceptions import ShapeError
from ..obstacles import ObstacleGeometry, ObstacleSet
from ._modulation_kernel import modulate
from .base import VelocityField, as_velocity_field


class ModulationAvoider(VelocityField):
    """The avoidance velocity ``f(x)`` around the obstacles of an :class:`ObstacleSet`.

    ``f = E diag(lambda_r, lambda_e, ..., lambda_e) E^{-1} f_b`` per obstacle with
    ``lambda_r = 1 - 1/Gamma``, ``lambda_e = 1 + 1/Gamma``; several obstacles are combined
    in direction space (Huber et al. 2019). Moving obstacles are avoided in their own
    frame: the velocity relative to the obstacle is modulated, then the obstacle's
    velocity added back.

    Readings (documented deliberate choices, see ``docs/paper-mapping.md``):

    * **tail effect**: with ``tail_effect=False`` (default) a base velocity that already
      points away from an obstacle is not slowed down behind it (``lambda_r = 1``);
      ``tail_effect=True`` uses the plain formula everywhere;
    * **inside**: for ``Gamma <= 1`` the surface limit ``lambda_r = 0, lambda_e = 2`` is
      used, so the output never points into an obstacle and is never NaN.

    The output is continuous and bounded, ``|f| <= 2 |f_b| / min(r . n)``.

    Args:
        base: Base velocity ``f_b`` (a :class:`VelocityField` or any callable
            ``(..., N) -> (..., N)``) [m/s].
        obstacles: The obstacles to avoid.
        tail_effect: See above.
    """

    def __init__(self, base: Any, obstacles: ObstacleSet, *, tail_effect: bool = False):
        if not isinstance(obstacles, ObstacleSet):
            raise ShapeError(f"obstacles: expected an ObstacleSet, got {type(obstacles).__name__}")
        self.base = as_velocity_field(base)
        if self.base.dimension is not None and self.base.dimension != obstacles.dimension:
            raise ShapeError(
                f"base: dimension {self.base.dimension} does not match the obstacles' "
                f"dimension {obstacles.dimension}"
            )
        self.obstacles = obstacles
        self.dimension = obstacles.dimension
        self.tail_effect = bool(tail_effect)

    def __call__(self, x: Any, geometry: ObstacleGeometry | None = None) -> np.ndarray:
        """Avoidance velocity at ``x`` (shape ``(..., N)``) [m/s].

        Args:
            x: Points [m].
            geometry: Optional ``self.obstacles.evaluate(x)``, to share one geometry
                evaluation between the avoidance and the controller.
        """
        points = as_points(x, "x", self.dimension)
        return self.evaluate(points, geometry)

    def evaluate(self, x: np.ndarray, geometry: ObstacleGeometry | None = None) -> np.ndarray:
        """Like :meth:`__call__` on already validated float64 points."""
        base = self.base.evaluate(x)
        if len(self.obstacles) == 0:
            return base
        if geometry is None:
            geometry = self.obstacles._evaluate(x)
        elif geometry.gamma.shape != (*x.shape[:-1], len(self.obstacles)):
            raise ShapeError(
                f"geometry: gamma shape {geometry.gamma.shape} does not match x "
                f"{x.shape} and {len(self.obstacles)} obstacles"
            )
        return self.modulate(x, base, geometry)

    def modulate(self, x: np.ndarray, base: np.ndarray, geometry: ObstacleGeometry) -> np.ndarray:
        """Modulate the base velocities ``base`` at ``x`` given the obstacle geometry."""
        n, k = self.dimension, len(self.obstacles)
        bases = flat(np.asarray(base, dtype=np.float64))
        m = bases.shape[0]
        if self.obstacles.is_moving:
            velocity = self.obstacles._velocity(x).reshape(m, k, n)
        else:
            velocity = np.empty((m, 0, n))
        out = np.empty((m, n))
        modulate(
            m,
            geometry.gamma.reshape(m, k),
            geometry.normal.reshape(m, k, n),
            geometry.reference_direction.reshape(m, k, n),
            bases,
            velocity,
            self.tail_effect,
            out,
        )
        return out.reshape(x.shape)

    def __repr__(self) -> str:
        return (
            f"ModulationAvoider({self.base!r}, {self.obstacles!r}, tail_effect={self.tail_effect})"
        )
