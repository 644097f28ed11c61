"""Common machinery of the passive damping controllers (eq:control_command)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .._strict import ValidationPolicy
from .._validation import (
    as_points,
    as_rows,
    as_scalar,
    broadcast_batch,
    check_finite,
    flat,
    restore,
)
from ..obstacles import ObstacleGeometry
from . import _damping_kernel as kernel


class DampingDiagnostics(NamedTuple):
    """Intermediate terms of the damping design at a batch of states (shape ``(...)``).

    Attributes:
        force: Control force ``D (f - xdot)`` (+ gravity compensation) [N], ``(..., N)``.
        damping: ``D`` of eq:damping_summation [N s/m], ``(..., N, N)``.
        velocity_damping: ``D_f`` of eq:velocity_damping, ``(..., N, N)``.
        obstacle_damping: ``D_o`` (eq:obstacle_damping_values, eq:leaving_compliance).
        danger_weight: ``w`` of eq:weight_function, ``(...)``.
        passage_weight: ``w_p`` of eq:velocity_damping (our reading), ``(...)``.
        averaged_normal: ``n`` of eq:averaged_normal, ``(..., N)``.
        velocity_direction: ``q_1^f = f / |f|`` (zero where ``f = 0``), ``(..., N)``.
        normal_direction: ``q_1^o = n / |n|`` (zero where ``n = 0``), ``(..., N)``.
        min_gamma: ``Gamma = min_o Gamma_o`` (``inf`` without obstacles), ``(...)``.
        first_obstacle_damping: ``S_1^o``: ``s_o`` when pushed toward the obstacle,
            else the compliant value, ``(...)``.
        compliant_damping: ``s_c'``, the compliant value after the zero-speed blend.
    """

    force: np.ndarray
    damping: np.ndarray
    velocity_damping: np.ndarray
    obstacle_damping: np.ndarray
    danger_weight: np.ndarray
    passage_weight: np.ndarray
    averaged_normal: np.ndarray
    velocity_direction: np.ndarray
    normal_direction: np.ndarray
    min_gamma: np.ndarray
    first_obstacle_damping: np.ndarray
    compliant_damping: np.ndarray


class DampingController(ValidationPolicy, ABC):
    """``tau_c = g(x) + D(x, xdot) (f(x) - xdot)`` (eq:control_command).

    Subclasses define which obstacle terms enter ``D``. All methods take batches:
    ``x``, ``xdot``, ``f`` of shape ``(..., N)`` with equal batch shapes.

    Args:
        s_follow: Damping along the desired velocity ``s^f`` [N s/m] (or [1/s] for unit
            mass), > 0.
        s_compliant: Damping in the other directions ``s^c`` [N s/m], > 0.
        speed_critical: Below this desired speed [m/s] the compliant damping is blended
            toward ``s_follow`` so that ``D`` is isotropic and continuous at ``f = 0``
            (our reading, ``s_c' = s_c + v (s_f - s_c)``, ``v = max(0, 1 - |f|/speed)``).
        max_force: Optional cap on the norm of ``D (f - xdot)`` [N] (paper sec. IV).
        gravity_compensation: Optional ``g(x)`` added to the force [N].
        strict: Scan every call's inputs for NaN/inf (default). ``False`` scans the first
            call only, for hot loops whose inputs are known to be finite.
    """

    def __init__(
        self,
        *,
        s_obstacle: float,
        s_follow: float,
        s_compliant: float,
        gamma_critical: float,
        speed_critical: float,
        max_force: float | None,
        gravity_compensation: Callable[[np.ndarray], np.ndarray] | None,
        strict: bool,
    ) -> None:
        self.s_obstacle = as_scalar(s_obstacle, "s_obstacle", positive=True)
        self.s_follow = as_scalar(s_follow, "s_follow", positive=True)
        self.s_compliant = as_scalar(s_compliant, "s_compliant", positive=True)
        self.gamma_critical = as_scalar(gamma_critical, "gamma_critical", greater_than=1.0)
        self.speed_critical = as_scalar(speed_critical, "speed_critical", positive=True)
        self.max_force = (
            None if max_force is None else as_scalar(max_force, "max_force", positive=True)
        )
        self.gravity_compensation = gravity_compensation
        self.strict = bool(strict)
        params = np.empty(kernel.N_PARAMETERS)
        params[kernel.S_OBSTACLE] = self.s_obstacle
        params[kernel.S_FOLLOW] = self.s_follow
        params[kernel.S_COMPLIANT] = self.s_compliant
        params[kernel.GAMMA_CRITICAL] = self.gamma_critical
        params[kernel.SPEED_CRITICAL] = self.speed_critical
        params[kernel.MAX_FORCE] = np.inf if self.max_force is None else self.max_force
        self._params = params

    @property
    @abstractmethod
    def damping_values(self) -> tuple[float, ...]:
        """The damping values the matrix ``D`` is built from [N s/m].

        Every eigenvalue of ``D`` lies between their minimum and maximum; the
        discrete-time bound (appendix lemma) applies to the maximum.
        """

    @abstractmethod
    def _kernel_obstacles(self) -> tuple[np.ndarray, np.ndarray]:
        """``(kinds, parameters)`` of the obstacles the damping depends on (may be empty)."""

    @abstractmethod
    def _obstacle_terms(
        self, x: np.ndarray, geometry: ObstacleGeometry | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(gamma (M, K), normal (M, K, N))`` at flattened points ``x (M, N)``."""

    # -- public API --------------------------------------------------------------------
    def force(
        self, x: Any, xdot: Any, f: Any, geometry: ObstacleGeometry | None = None
    ) -> np.ndarray:
        """Control force ``tau_c = g(x) + D (f - xdot)`` [N], shape ``(..., N)``.

        Args:
            x: Positions [m], ``(..., N)``.
            xdot: Measured velocities [m/s], ``(..., N)``.
            f: Desired velocities [m/s], ``(..., N)``.
            geometry: Optional ``obstacles.evaluate(x)`` to reuse (obstacle-aware only);
                otherwise the geometry is computed inside the same compiled kernel.
        """
        dim = self._fixed_dimension
        if dim is None:
            dim = f.shape[-1] if type(f) is np.ndarray and f.ndim else np.shape(f)[-1]
        xs = as_rows(x, "x", dim)
        vs = as_rows(xdot, "xdot", dim)
        fs = as_rows(f, "f", dim)
        if vs.shape != xs.shape or fs.shape != xs.shape:
            self._inputs(x, xdot, f, check=False)  # raises the shape error
        return restore(self._force(xs, vs, fs, geometry, self._should_check()), x)

    def _force(
        self,
        xs: np.ndarray,
        vs: np.ndarray,
        fs: np.ndarray,
        geometry: ObstacleGeometry | None,
        check: bool = False,
    ) -> np.ndarray:
        """:meth:`force` on flattened float64 ``(M, N)`` arrays (validated shapes)."""
        out = np.empty_like(fs)
        if geometry is None:
            kinds, params = self._obstacle_arrays
            bad = kernel.forces(xs.shape[0], xs, vs, fs, kinds, params, self._params, check, out)
            if bad >= 0:
                check_finite((xs, vs, fs)[bad], ("x", "xdot", "f")[bad])
        else:
            gamma, normal = self._obstacle_terms(xs, geometry)
            kernel.forces_from_geometry(xs.shape[0], gamma, normal, fs, vs, self._params, out)
        if self.gravity_compensation is not None:
            out += np.asarray(self.gravity_compensation(xs), dtype=np.float64).reshape(out.shape)
        return out

    def damping(
        self, x: Any, xdot: Any, f: Any, geometry: ObstacleGeometry | None = None
    ) -> np.ndarray:
        """Damping matrix ``D(x, xdot)`` [N s/m], shape ``(..., N, N)``; symmetric PD."""
        batch, xs, vs, fs = self._inputs(x, xdot, f)
        gamma, normal = self._obstacle_terms(xs, geometry)
        n = xs.shape[1]
        out = np.empty((xs.shape[0], 1, n, n))
        kernel.damping_matrices(xs.shape[0], gamma, normal, fs, vs, self._params, out)
        return out.reshape(*batch, n, n)

    def diagnostics(
        self, x: Any, xdot: Any, f: Any, geometry: ObstacleGeometry | None = None
    ) -> DampingDiagnostics:
        """All intermediate terms of the damping design (nothing is stored on ``self``)."""
        batch, xs, vs, fs = self._inputs(x, xdot, f)
        gamma, normal = self._obstacle_terms(xs, geometry)
        m, n = xs.shape
        matrices = np.empty((m, 3, n, n))
        vectors = np.empty((m, 3, n))
        scalars = np.empty((m, 6))
        kernel.diagnostics(m, gamma, normal, fs, vs, self._params, matrices, vectors, scalars)
        force = self._force(xs, vs, fs, geometry)
        return DampingDiagnostics(
            force=force.reshape(*batch, n),
            damping=matrices[:, 2].reshape(*batch, n, n),
            velocity_damping=matrices[:, 0].reshape(*batch, n, n),
            obstacle_damping=matrices[:, 1].reshape(*batch, n, n),
            danger_weight=scalars[:, 0].reshape(batch),
            passage_weight=scalars[:, 1].reshape(batch),
            averaged_normal=vectors[:, 0].reshape(*batch, n),
            velocity_direction=vectors[:, 1].reshape(*batch, n),
            normal_direction=vectors[:, 2].reshape(*batch, n),
            min_gamma=scalars[:, 2].reshape(batch),
            first_obstacle_damping=scalars[:, 4].reshape(batch),
            compliant_damping=scalars[:, 5].reshape(batch),
        )

    # -- helpers -----------------------------------------------------------------------
    @property
    def _dimension(self) -> int | None:
        return None

    def _cache_hot_attributes(self) -> None:
        """Read on every call of the hot path; set at the end of a subclass __init__."""
        self._fixed_dimension = self._dimension
        self._obstacle_arrays = self._kernel_obstacles()

    def _inputs(self, x: Any, xdot: Any, f: Any, check: bool = True):
        dim = self._dimension if self._dimension is not None else np.shape(f)[-1]
        xs = as_points(x, "x", dim, check=check)
        vs = as_points(xdot, "xdot", dim, check=check)
        fs = as_points(f, "f", dim, check=check)
        batch = broadcast_batch((xs, vs, fs), ("x", "xdot", "f"))
        return batch, flat(xs), flat(vs), flat(fs)
