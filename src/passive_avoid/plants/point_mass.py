"""Point-mass plant ``M xddot = tau_c + tau_e`` in any dimension, batched over agents."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._core import EULER, SEMI_IMPLICIT, TRAPEZOID, integrate
from .._validation import (
    as_float_array,
    as_points,
    as_scalar,
    check_finite,
    infer_dimension,
    read_only,
    restore,
    state_rows,
)
from ..analysis.discrete import smallest_mass
from ..exceptions import InvalidParameterError, ShapeError
from .protocol import POINT_MASS, CompiledPlant


class PlantState(NamedTuple):
    """Positions [m] and velocities [m/s], each of shape ``(..., N)``."""

    position: np.ndarray
    velocity: np.ndarray


_STATE_NAMES = ("x", "xdot", "force")

#: Position/velocity update rules by name (see ``point_mass.h`` in :mod:`passive_avoid._core`).
INTEGRATORS: dict[str, int] = {
    "euler": EULER,
    "semi-implicit": SEMI_IMPLICIT,
    "trapezoid": TRAPEZOID,
}


class PointMass:
    """A point mass integrated with a fixed time step.

    Args:
        mass: Mass [kg], a scalar or an SPD ``(N, N)`` matrix ``M``.
        dt: Time step [s].
        integrator: ``"euler"`` (explicit Euler, the paper's eq:discrete_time_dynamics:
            ``x += dt v``, ``v += dt M^{-1} tau`` with both right-hand sides at step t),
            ``"semi-implicit"`` (velocity first, then position with the new velocity), or
            ``"trapezoid"`` (position with the mean of old and new velocity, as in the
            authors' scripts).
    """

    def __init__(self, mass: Any = 1.0, dt: float = 0.01, integrator: str = "euler"):
        self._dt = as_scalar(dt, "dt", positive=True)
        m = as_float_array(mass, "mass")
        check_finite(m, "mass")
        self._smallest_mass = smallest_mass(m)
        self._mass: float | np.ndarray = float(m) if m.ndim == 0 else np.array(m)
        self.dimension: int | None = None if m.ndim == 0 else m.shape[0]
        self._inverses: dict[int, np.ndarray] = {}
        if not isinstance(integrator, str) or integrator not in INTEGRATORS:
            raise InvalidParameterError(
                f"integrator: expected one of {sorted(INTEGRATORS)}, got {integrator!r}"
            )
        self._integrator = integrator
        inverse = 1.0 / self._mass if m.ndim == 0 else np.linalg.inv(self._mass)
        inverse = read_only(np.asarray(inverse, dtype=np.float64))
        self._compiled = CompiledPlant(POINT_MASS, inverse, self._dt, INTEGRATORS[integrator])

    mass = property(lambda self: self._mass, doc="Mass [kg]: a scalar or an SPD matrix.")
    dt = property(lambda self: self._dt, doc="Time step [s].")
    integrator = property(lambda self: self._integrator, doc="The update rule's name.")
    smallest_mass = property(lambda self: self._smallest_mass, doc="``min eig(M)`` [kg].")
    compiled = property(lambda self: self._compiled, doc="The compiled form (CompiledPlant).")

    def _inverse(self, dimension: int) -> np.ndarray:
        inverse = self._inverses.get(dimension)
        if inverse is None:
            if self.dimension is not None and dimension != self.dimension:
                raise ShapeError(
                    f"x: expected shape (..., {self.dimension}) for the "
                    f"{self.dimension}-D mass matrix, got (..., {dimension})"
                )
            inverse = self._compiled.inverse_matrix(dimension)
            self._inverses[dimension] = inverse
        return inverse

    def acceleration(self, force: Any) -> np.ndarray:
        """``M^{-1} tau`` [m/s^2], shape ``(..., N)``."""
        dim = self.dimension
        if dim is None:
            dim = infer_dimension(force, "force")
        fs = as_points(force, "force", dim, like="mass")
        return fs @ self._inverse(fs.shape[-1]).T

    def step(self, x: Any, xdot: Any, force: Any, *, check: bool = True) -> PlantState:
        """One time step under the total force ``tau_c + tau_e`` [N], shapes ``(..., N)``.

        ``check=False`` skips the NaN/inf scan (shapes are always checked).
        """
        dim = self.dimension  # a mass matrix fixes N
        like = "mass"
        if dim is None:
            dim = x.shape[-1] if type(x) is np.ndarray and x.ndim else infer_dimension(x, "x")
            like = "x"
        xs, vs, fs = state_rows(x, xdot, force, dim, _STATE_NAMES, like)
        inverse = self._inverses.get(dim)
        if inverse is None:
            inverse = self._inverse(dim)
        x_out, v_out = np.empty_like(xs), np.empty_like(vs)
        bad = integrate(xs.shape[0], xs, vs, fs, inverse, self._dt, self._compiled.scheme,
                        check, x_out, v_out)  # fmt: skip
        if bad >= 0:
            check_finite((xs, vs, fs)[bad], ("x", "xdot", "force")[bad])
        return PlantState(restore(x_out, x), restore(v_out, x))

    def __repr__(self) -> str:
        return f"PointMass(mass={self.mass}, dt={self.dt}, integrator={self.integrator!r})"
