"""Obstacle-avoiding velocity by modulation (eq:modulated_ds, eq:eigenvalues)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import GIVEN, avoid, modulate
from .._strict import ValidationPolicy
from .._validation import as_flag, as_points, as_rows, behaved, check_finite, flat, restore
from ..exceptions import InvalidParameterError, ShapeError
from ..obstacles import ObstacleGeometry, ObstacleSet
from ..obstacles.obstacle_set import as_inflation
from .base import CompiledField, VelocityField, as_velocity_field

_NO_PARAMETERS = np.zeros(1)


class ModulationAvoider(ValidationPolicy, VelocityField):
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

    The output is continuous and bounded, ``|f| <= 2 |f_b| / min(r . n)`` around static
    obstacles and ``|f| <= 2 (|f_b| + V) / min(r . n) + V`` around obstacles moving at up to
    ``V`` (:func:`passive_avoid.analysis.desired_speed_bound`).

    Args:
        base: Base velocity ``f_b`` (a :class:`VelocityField` or any callable
            ``(..., N) -> (..., N)``) [m/s].
        obstacles: The obstacles to avoid.
        tail_effect: See above.
        strict: Scan every call's points for NaN/inf (default); ``False`` scans only until
            a call has passed the scan (normally the first), for hot loops whose inputs are
            known to be finite: later NaN/inf inputs then give NaN outputs. Shapes and
            dtypes are checked on every call either way.
    """

    def __init__(
        self, base: Any, obstacles: ObstacleSet, *, tail_effect: bool = False, strict: bool = True
    ):
        if not isinstance(obstacles, ObstacleSet):
            raise ShapeError(f"obstacles: expected an ObstacleSet, got {type(obstacles).__name__}")
        self._base = as_velocity_field(base)
        if self._base.dimension is not None and self._base.dimension != obstacles.dimension:
            raise ShapeError(
                f"base: dimension {self._base.dimension} does not match the obstacles' "
                f"dimension {obstacles.dimension}"
            )
        self._obstacles = obstacles
        self.dimension = obstacles.dimension
        self._tail_effect = as_flag(tail_effect, "tail_effect")
        self.strict = as_flag(strict, "strict")
        # read on every call: live views of the obstacle arrays, the base field's form
        compiled = obstacles.compiled
        self._kernel_inputs = (
            None if compiled is None else (compiled.kinds, compiled.parameters),
            self._base.compiled,
        )

    base = property(lambda self: self._base, doc="The base velocity ``f_b``.")
    obstacles = property(lambda self: self._obstacles, doc="The obstacles avoided.")
    tail_effect = property(lambda self: self._tail_effect, doc="The tail-effect option.")

    @property
    def compiled(self) -> CompiledField | None:
        """The compiled form: the base field's, modulated around :attr:`obstacles`
        (``None`` if the base field is Python code or the obstacles have no compiled form,
        e.g. a point cloud)."""
        base = self._base.compiled
        if base is None or self._obstacles.compiled is None:
            return None
        return CompiledField(
            base.kind, base.parameters, self._obstacles.compiled, self._tail_effect
        )

    def __call__(
        self, x: Any, geometry: ObstacleGeometry | None = None, *, inflation: Any = None
    ) -> np.ndarray:
        """Avoidance velocity at ``x`` (shape ``(..., N)``) [m/s].

        Args:
            x: Points [m].
            geometry: Optional ``self.obstacles.evaluate(x)`` to reuse (otherwise the
                geometry is computed inside the same compiled kernel).
            inflation: Optional radius per point [m], shape ``(...)`` or a scalar: each
                point avoids the obstacles grown by its radius (a sphere around it, e.g. a
                control point of a robot link); see :meth:`ObstacleSet.evaluate`. Not
                with ``geometry`` (evaluate it with the same ``inflation`` instead).
        """
        if geometry is None and inflation is None and self._kernel_inputs[0] is not None:
            xs = as_rows(x, "x", self.dimension)
            out = self._avoid_rows(xs, self.strict or not self._validated)
            self._validated = True  # a call passed the scan (see ValidationPolicy)
            return restore(out, x)
        points = as_points(x, "x", self.dimension, check=False)
        out = self._avoid(points, geometry, self._should_check(), inflation)
        self._passed()
        return out

    def evaluate(
        self, x: np.ndarray, geometry: ObstacleGeometry | None = None, *, inflation: Any = None
    ) -> np.ndarray:
        """Like :meth:`__call__` without the finiteness scan (shapes and dtypes are checked),
        for points already known to be finite."""
        points = as_points(x, "x", self.dimension, check=False)
        return self._avoid(points, geometry, False, inflation)

    def _avoid(
        self, x: np.ndarray, geometry: ObstacleGeometry | None, check: bool, inflation: Any = None
    ) -> np.ndarray:
        xs = flat(x)
        radii = None if inflation is None else as_inflation(inflation, x.shape[:-1])
        if geometry is not None and radii is not None:
            raise InvalidParameterError(
                "inflation: give it to obstacles.evaluate(x, inflation=...) when passing geometry"
            )
        if geometry is None and self._kernel_inputs[0] is None:
            if check:
                check_finite(xs, "x")
            geometry = self._obstacles._evaluate(xs, radii)
            return self._from_geometry(xs, xs, geometry, False).reshape(x.shape)
        if geometry is not None:
            return self._from_geometry(x, xs, geometry, check)
        return self._avoid_rows(xs, check, radii).reshape(x.shape)

    def _avoid_rows(
        self, xs: np.ndarray, check: bool, radii: np.ndarray | None = None
    ) -> np.ndarray:
        """The fused kernel on ``(M, N)`` rows (``radii``: validated ``(M,)`` inflation)."""
        m = xs.shape[0]
        out = np.empty_like(xs)
        (kinds, params), base_field = self._kernel_inputs
        moving = self._obstacles.is_moving
        if base_field is not None:
            base_kind, base_params, given = base_field.kind, base_field.parameters, xs
        else:
            if check:
                check_finite(xs, "x")
            base_kind, base_params = GIVEN, _NO_PARAMETERS
            given = behaved(np.asarray(self.base.evaluate(xs), dtype=np.float64))
        status = avoid(m, xs, kinds, params, moving, base_kind, base_params, given,
                       self._tail_effect, check, out, radii)  # fmt: skip
        if status >= 0:
            check_finite(xs, "x")
        return out

    def _from_geometry(self, x, xs, geometry: ObstacleGeometry, check: bool) -> np.ndarray:
        m, n = xs.shape
        rows = self.obstacles._geometry_rows(geometry, x.shape[:-1], check)
        if check:
            check_finite(xs, "x")
        base = behaved(np.asarray(self.base.evaluate(xs), dtype=np.float64))
        velocity = (
            self.obstacles._velocity(xs) if self.obstacles.is_moving else np.empty((m, 0, n))
        )
        out = np.empty_like(xs)
        modulate(m, rows.gamma, rows.normal, rows.reference_direction, base, velocity,
                 self.tail_effect, out)  # fmt: skip
        return out.reshape(x.shape)

    def __repr__(self) -> str:
        return (
            f"ModulationAvoider({self.base!r}, {self.obstacles!r}, tail_effect={self.tail_effect})"
        )
