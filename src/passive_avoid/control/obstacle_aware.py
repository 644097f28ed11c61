"""The passive obstacle-aware controller (paper section III, the contribution)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..exceptions import ShapeError
from ..obstacles import CompiledObstacles, ObstacleGeometry, ObstacleSet
from .controller import DampingController


class ObstacleAwareController(DampingController):
    """Damping that stiffens toward obstacles and stays compliant elsewhere.

    ``D = (1 - w) D_f + w D_o`` (eq:damping_summation) with

    * ``w = max(0, (Gamma_crit - Gamma) / (Gamma_crit - 1)) |n|`` (eq:weight_function),
      ``Gamma = min_o Gamma_o``, ``n`` the averaged normal (eq:averaged_normal);
    * ``D_o`` with basis ``q_1 = n / |n|``, ``q_2 ∝ q_1^f - p q_1`` and values
      ``(S_1, |p| s_c + (1 - |p|) s_f, s_c, ...)`` (eq:obstacle_damping_values), where
      ``S_1 = s_o`` if ``(f - xdot) . n > 0`` else ``s_c`` (eq:leaving_compliance);
    * ``D_f`` with basis ``q_1^f = f / |f|`` and values
      ``w_p s_o + (1 - w_p) (s_f, s_c, ..., s_c)`` (eq:velocity_damping).

    Readings (deliberate, see ``docs/paper-mapping.md``):

    * **w_p**: the paper prints ``w_p = min(1, |n|^2 + dGamma^2)``; since ``|n| = 1`` for
      any single obstacle that would make ``D_f = s_o I`` everywhere. We use
      ``w_p = dGamma^2 (1 - |n|^2)``: 0 far away, 1 in a narrow passage at the surfaces,
      which gives the paper's limit ``D -> s_o I`` (sec. "Cluttered Environments").
      The paper's ``s^s`` is read as ``s^c``.
    * **w** includes the ``|n|`` factor of eq:weight_function (the authors' code drops it).
    * **zero desired velocity**: ``s_c`` is blended toward ``s_f`` below
      ``speed_critical`` everywhere it appears (continuous, isotropic at ``f = 0``).
    * **|p| = 1**: ``D`` is assembled without the arbitrary ``q_2``; the term vanishes.
    * No obstacles: equal to :class:`VelocityPreservingController`.

    Args:
        obstacles: The obstacles the damping is aware of.
        s_obstacle: Damping toward obstacles ``s^o`` [N s/m], > 0.
        s_follow: Damping along the desired velocity ``s^f`` [N s/m], > 0.
        s_compliant: Compliant damping ``s^c`` [N s/m], > 0.
        gamma_critical: ``Gamma^crit > 1``: obstacles closer than this stiffen ``D``.
        speed_critical, max_force, gravity_compensation, strict: see
            :class:`~passive_avoid.control.controller.DampingController`.
    """

    def __init__(
        self,
        obstacles: ObstacleSet,
        s_obstacle: float,
        s_follow: float,
        s_compliant: float,
        gamma_critical: float = 3.0,
        *,
        speed_critical: float = 0.1,
        max_force: float | None = None,
        gravity_compensation: Callable[[np.ndarray], np.ndarray] | None = None,
        strict: bool = True,
    ) -> None:
        if not isinstance(obstacles, ObstacleSet):
            raise ShapeError(f"obstacles: expected an ObstacleSet, got {type(obstacles).__name__}")
        super().__init__(
            s_obstacle=s_obstacle,
            s_follow=s_follow,
            s_compliant=s_compliant,
            gamma_critical=gamma_critical,
            speed_critical=speed_critical,
            max_force=max_force,
            gravity_compensation=gravity_compensation,
            strict=strict,
        )
        self._obstacles = obstacles
        self._cache_hot_attributes()

    @property
    def obstacles(self) -> ObstacleSet:
        """The obstacles the damping is aware of."""
        return self._obstacles

    def _compiled_obstacles(self) -> CompiledObstacles:
        return self._obstacles.compiled

    @property
    def damping_values(self) -> tuple[float, ...]:
        return (self.s_obstacle, self.s_follow, self.s_compliant)

    @property
    def _dimension(self) -> int | None:
        return self.obstacles.dimension

    def _kernel_obstacles(self) -> tuple[np.ndarray, np.ndarray] | None:
        compiled = self._obstacles.compiled
        if compiled is None:  # a point cloud: the geometry is evaluated first
            return None
        return compiled.kinds, compiled.parameters

    def _checked_geometry(
        self, geometry: Any, batch: tuple[int, ...], check: bool
    ) -> ObstacleGeometry:
        return self.obstacles._geometry_rows(geometry, batch, check)

    def _obstacle_terms(
        self, x: np.ndarray, geometry: ObstacleGeometry | None
    ) -> tuple[np.ndarray, np.ndarray]:
        m, n = x.shape
        k = len(self.obstacles)
        if geometry is None:
            geometry = self.obstacles._evaluate(x)
        elif geometry.gamma.size != m * k:
            raise ShapeError(
                f"geometry: gamma shape {geometry.gamma.shape} does not match {m} points "
                f"and {k} obstacles"
            )
        return geometry.gamma.reshape(m, k), geometry.normal.reshape(m, k, n)

    def __repr__(self) -> str:
        return (
            f"ObstacleAwareController({len(self.obstacles)} obstacles, "
            f"s_obstacle={self.s_obstacle}, s_follow={self.s_follow}, "
            f"s_compliant={self.s_compliant}, gamma_critical={self.gamma_critical})"
        )
