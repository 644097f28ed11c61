"""The velocity-preserving passive controller (Kronander & Billard 2015), the baseline."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..obstacles import ObstacleGeometry
from .controller import DampingController

_NO_KINDS = np.zeros(0, dtype=np.int64)
_NO_PARAMS = np.zeros((0, 1))


class VelocityPreservingController(DampingController):
    """``D = Q diag(s_f, s_c, ..., s_c) Q^T`` with ``q_1 = f / |f|`` (eq:damping_matrix).

    Stiff along the desired velocity, compliant across it, blind to obstacles. Equal to
    :class:`ObstacleAwareController` without obstacles. See
    :class:`~passive_avoid.control.controller.DampingController` for the arguments.
    """

    def __init__(
        self,
        s_follow: float,
        s_compliant: float,
        *,
        speed_critical: float = 0.1,
        max_force: float | None = None,
        gravity_compensation: Callable[[np.ndarray], np.ndarray] | None = None,
        strict: bool = True,
    ) -> None:
        super().__init__(
            s_obstacle=s_follow,
            s_follow=s_follow,
            s_compliant=s_compliant,
            gamma_critical=2.0,
            speed_critical=speed_critical,
            max_force=max_force,
            gravity_compensation=gravity_compensation,
            strict=strict,
        )
        self._cache_hot_attributes()

    @property
    def damping_values(self) -> tuple[float, ...]:
        return (self.s_follow, self.s_compliant)

    def _kernel_obstacles(self) -> tuple[np.ndarray, np.ndarray]:
        return _NO_KINDS, _NO_PARAMS

    def _obstacle_terms(
        self, x: np.ndarray, geometry: ObstacleGeometry | None
    ) -> tuple[np.ndarray, np.ndarray]:
        m, n = x.shape
        return np.empty((m, 0)), np.empty((m, 0, n))

    def __repr__(self) -> str:
        return (
            f"VelocityPreservingController(s_follow={self.s_follow}, "
            f"s_compliant={self.s_compliant})"
        )
