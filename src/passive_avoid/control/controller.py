"""Common machinery of the passive damping controllers (eq:control_command)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .. import _core as kernel
from .._strict import ValidationPolicy
from .._validation import (
    as_flag,
    as_float_array,
    as_points,
    as_scalar,
    broadcast_batch,
    check_finite,
    flat,
    infer_dimension,
    read_only,
    restore,
    state_rows,
)
from ..exceptions import InvalidParameterError, ShapeError
from ..obstacles import CompiledObstacles, ObstacleGeometry
from ..obstacles.obstacle_set import as_inflation

_STATE_NAMES = ("x", "xdot", "f")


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


#: Kind code of the damping law of eq:control_command (both controllers of the library).
DAMPING = kernel.LAW_DAMPING
#: Kind code of the damping formula of the authors' published code (for comparisons only;
#: see ``docs/paper-mapping.md``, "The authors' code, point by point").
AUTHORS = kernel.LAW_AUTHORS


class CompiledController(NamedTuple):
    """A controller in the form the compiled closed loop reads.

    Attributes:
        kind: Control law: :data:`DAMPING` (``D (f - xdot)``, eq:control_command) or
            :data:`AUTHORS` (the same force with the authors' published ``D``).
        parameters: Gains ``(s_o, s_f, s_c, Gamma_crit, speed_critical, max_force, kind)``,
            shape ``(7,)`` [N s/m, -, m/s, N, -] (``max_force = inf``: uncapped); the
            compiled kernels read the law from the last slot.
        obstacles: The obstacles the damping depends on, or ``None`` (the baseline).
    """

    kind: int
    parameters: np.ndarray
    obstacles: CompiledObstacles | None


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
        strict: Scan every :meth:`force` call's inputs for NaN/inf (default). ``False``
            scans only until a call has passed the scan (normally the first), for hot loops
            whose inputs are known to be finite: later NaN/inf inputs then give NaN forces.
            Shapes and dtypes are checked on every call either way; :meth:`damping` and
            :meth:`diagnostics` always scan.
    """

    #: The control law the compiled kernels evaluate (a subclass may choose another).
    law: int = DAMPING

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
        # s_follow first: the baseline passes it as s_obstacle too
        s_follow = as_scalar(s_follow, "s_follow", positive=True)
        s_compliant = as_scalar(s_compliant, "s_compliant", positive=True)
        s_obstacle = as_scalar(s_obstacle, "s_obstacle", positive=True)
        gamma_critical = as_scalar(gamma_critical, "gamma_critical", greater_than=1.0)
        speed_critical = as_scalar(speed_critical, "speed_critical", positive=True)
        self._max_force = (
            None if max_force is None else as_scalar(max_force, "max_force", positive=True)
        )
        if gravity_compensation is not None and not callable(gravity_compensation):
            raise InvalidParameterError(
                "gravity_compensation: expected a callable x (M, N) -> force (M, N) or None, "
                f"got {type(gravity_compensation).__name__}"
            )
        self._gravity_compensation = gravity_compensation
        self.strict = as_flag(strict, "strict")
        params = np.empty(kernel.N_PARAMETERS)
        params[kernel.S_OBSTACLE] = s_obstacle
        params[kernel.S_FOLLOW] = s_follow
        params[kernel.S_COMPLIANT] = s_compliant
        params[kernel.GAMMA_CRITICAL] = gamma_critical
        params[kernel.SPEED_CRITICAL] = speed_critical
        params[kernel.MAX_FORCE] = np.inf if self._max_force is None else self._max_force
        params[kernel.LAW] = self.law
        self._params = params

    # -- parameters: read-only (the compiled form is packed once, at construction) ------
    @property
    def s_follow(self) -> float:
        """Damping along the desired velocity ``s^f`` [N s/m]."""
        return float(self._params[kernel.S_FOLLOW])

    @property
    def s_compliant(self) -> float:
        """Compliant damping ``s^c`` [N s/m]."""
        return float(self._params[kernel.S_COMPLIANT])

    @property
    def s_obstacle(self) -> float:
        """Damping toward obstacles ``s^o`` [N s/m] (``s_follow`` for the baseline)."""
        return float(self._params[kernel.S_OBSTACLE])

    @property
    def gamma_critical(self) -> float:
        """``Gamma^crit`` of eq:weight_function."""
        return float(self._params[kernel.GAMMA_CRITICAL])

    @property
    def speed_critical(self) -> float:
        """Desired speed below which the compliant damping blends toward ``s_follow`` [m/s]."""
        return float(self._params[kernel.SPEED_CRITICAL])

    @property
    def max_force(self) -> float | None:
        """Cap on the norm of ``D (f - xdot)`` [N], or ``None``."""
        return self._max_force

    @property
    def gravity_compensation(self) -> Callable[[np.ndarray], np.ndarray] | None:
        """``g(x)`` added to the force, or ``None``."""
        return self._gravity_compensation

    @property
    def compiled(self) -> CompiledController | None:
        """The controller as the compiled closed loop reads it (``None`` with a gravity
        compensation, which is Python code)."""
        if self._gravity_compensation is not None or self._obstacle_arrays is None:
            return None
        obstacles = self._compiled_obstacles()
        return CompiledController(self.law, read_only(self._params), obstacles)

    def _compiled_obstacles(self) -> CompiledObstacles | None:
        return None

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
        self,
        x: Any,
        xdot: Any,
        f: Any,
        geometry: ObstacleGeometry | None = None,
        *,
        inflation: Any = None,
    ) -> np.ndarray:
        """Control force ``tau_c = g(x) + D (f - xdot)`` [N], shape ``(..., N)``.

        Args:
            x: Positions [m], ``(..., N)``.
            xdot: Measured velocities [m/s], ``(..., N)``.
            f: Desired velocities [m/s], ``(..., N)``.
            geometry: Optional ``obstacles.evaluate(x)`` to reuse (obstacle-aware only);
                otherwise the geometry is computed inside the same compiled kernel.
            inflation: Optional radius per point [m], shape ``(...)`` or a scalar: the
                damping sees the obstacles grown by each point's radius (a sphere around
                it, e.g. a control point of a robot link; see ``ObstacleSet.evaluate``).
                Not with ``geometry``.
        """
        dim = self._fixed_dimension
        like = None
        if dim is None:
            dim = f.shape[-1] if type(f) is np.ndarray and f.ndim else infer_dimension(f, "f")
            like = "f"
        xs, vs, fs = state_rows(x, xdot, f, dim, _STATE_NAMES, like)
        check = self.strict or not self._validated
        if geometry is not None:
            batch = x.shape[:-1] if type(x) is np.ndarray else np.shape(x)[:-1]
            geometry = self._checked_geometry(geometry, batch, check)
        radii = None
        if inflation is not None:
            if geometry is not None:
                raise InvalidParameterError(
                    "inflation: give it to obstacles.evaluate(x, inflation=...) when passing "
                    "geometry"
                )
            batch = x.shape[:-1] if type(x) is np.ndarray else np.shape(x)[:-1]
            radii = as_inflation(inflation, batch)
        out = self._force(xs, vs, fs, geometry, check, radii)
        self._validated = True  # a call passed the scan (see ValidationPolicy)
        return restore(out, x)

    def _force(
        self,
        xs: np.ndarray,
        vs: np.ndarray,
        fs: np.ndarray,
        geometry: ObstacleGeometry | None,
        check: bool = False,
        radii: np.ndarray | None = None,
    ) -> np.ndarray:
        """:meth:`force` on flattened float64 ``(M, N)`` arrays (validated shapes);
        ``radii``: validated ``(M,)`` inflation radii or ``None``."""
        out = np.empty_like(fs)
        if geometry is None and self._obstacle_arrays is None:  # no compiled obstacles
            if check:
                check_finite(xs, "x")
            geometry = self._obstacles._evaluate(xs, radii)
        if geometry is None:
            kinds, params = self._obstacle_arrays
            bad = kernel.forces(xs.shape[0], xs, vs, fs, kinds, params, self._params, check, out,
                                radii)  # fmt: skip
            if bad >= 0:
                check_finite((xs, vs, fs)[bad], ("x", "xdot", "f")[bad])
        else:
            if check:  # this kernel does not scan its inputs
                for values, name in ((xs, "x"), (vs, "xdot"), (fs, "f")):
                    check_finite(values, name)
            gamma, normal = self._obstacle_terms(xs, geometry)
            kernel.forces_from_geometry(xs.shape[0], gamma, normal, fs, vs, self._params, out)
        if self.gravity_compensation is not None:
            gravity = as_float_array(self.gravity_compensation(xs), "gravity_compensation(x)")
            if gravity.shape != out.shape and gravity.shape != out.shape[1:]:
                raise ShapeError(
                    f"gravity_compensation(x): expected shape {out.shape} (or {out.shape[1:]}) "
                    f"for x of shape {xs.shape}, got {tuple(gravity.shape)}"
                )
            if check:
                check_finite(gravity, "gravity_compensation(x)")
            out += gravity
        return out

    def damping(
        self, x: Any, xdot: Any, f: Any, geometry: ObstacleGeometry | None = None
    ) -> np.ndarray:
        """Damping matrix ``D(x, xdot)`` [N s/m], shape ``(..., N, N)``; symmetric PD."""
        batch, xs, vs, fs = self._inputs(x, xdot, f)
        if geometry is not None:
            geometry = self._checked_geometry(geometry, batch, True)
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
        if geometry is not None:
            geometry = self._checked_geometry(geometry, batch, True)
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

    def _checked_geometry(self, geometry: Any, batch: tuple[int, ...], check: bool) -> Any:
        """A caller's ``geometry`` validated for points of batch shape ``batch`` (only the
        obstacle-aware controller reads it)."""
        return geometry

    def _cache_hot_attributes(self) -> None:
        """Read on every call of the hot path; set at the end of a subclass __init__."""
        self._fixed_dimension = self._dimension
        self._obstacle_arrays = self._kernel_obstacles()

    def _inputs(self, x: Any, xdot: Any, f: Any, check: bool = True):
        like = None if self._dimension is not None else "f"
        dim = self._dimension if like is None else infer_dimension(f, "f")
        xs = as_points(x, "x", dim, check=check, like=like)
        vs = as_points(xdot, "xdot", dim, check=check, like=like)
        fs = as_points(f, "f", dim, check=check, like=like)
        batch = broadcast_batch((xs, vs, fs), ("x", "xdot", "f"))
        return batch, flat(xs), flat(vs), flat(fs)
