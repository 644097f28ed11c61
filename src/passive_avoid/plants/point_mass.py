"""Point-mass plant ``M xddot = tau_c + tau_e`` in any dimension, batched over agents."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .._validation import as_float_array, as_points, as_scalar, broadcast_batch, check_finite
from ..analysis.discrete import smallest_mass
from ..exceptions import InvalidParameterError, ShapeError


class PlantState(NamedTuple):
    """Positions [m] and velocities [m/s], each of shape ``(..., N)``."""

    position: np.ndarray
    velocity: np.ndarray


def _explicit_euler(x, v, a, dt):
    # eq:discrete_time_dynamics: both updates use the values at step t
    return x + dt * v, v + dt * a


def _semi_implicit_euler(x, v, a, dt):
    v_next = v + dt * a
    return x + dt * v_next, v_next


def _trapezoid(x, v, a, dt):
    # the authors' scripts: position by the mean of old and new velocity
    v_next = v + dt * a
    return x + 0.5 * dt * (v + v_next), v_next


Integrator = Callable[[np.ndarray, np.ndarray, np.ndarray, float], tuple[np.ndarray, np.ndarray]]

#: Position/velocity update rules by name.
INTEGRATORS: dict[str, Integrator] = {
    "euler": _explicit_euler,
    "semi-implicit": _semi_implicit_euler,
    "trapezoid": _trapezoid,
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
        self.dt = as_scalar(dt, "dt", positive=True)
        m = as_float_array(mass, "mass")
        check_finite(m, "mass")
        self.smallest_mass = smallest_mass(m)
        self._inverse: np.ndarray | float
        if m.ndim == 0:
            self.mass: float | np.ndarray = float(m)
            self._inverse = 1.0 / float(m)
        else:
            self.mass = np.array(m)
            self._inverse = np.linalg.inv(self.mass)
        if integrator not in INTEGRATORS:
            raise InvalidParameterError(
                f"integrator: expected one of {sorted(INTEGRATORS)}, got {integrator!r}"
            )
        self.integrator = integrator
        self._update = INTEGRATORS[integrator]

    def acceleration(self, force: np.ndarray) -> np.ndarray:
        """``M^{-1} tau`` [m/s^2]."""
        if isinstance(self._inverse, float):
            return self._inverse * force
        return force @ self._inverse.T

    def step(self, x: Any, xdot: Any, force: Any, *, check: bool = True) -> PlantState:
        """One time step under the total force ``tau_c + tau_e`` [N], shapes ``(..., N)``."""
        dim = np.shape(x)[-1] if np.ndim(x) else 0
        if isinstance(self.mass, np.ndarray) and dim != self.mass.shape[0]:
            raise ShapeError(f"x: expected shape (..., {self.mass.shape[0]}), got {np.shape(x)}")
        xs = as_points(x, "x", dim, check=check)
        vs = as_points(xdot, "xdot", dim, check=check)
        fs = as_points(force, "force", dim, check=check)
        broadcast_batch((xs, vs, fs), ("x", "xdot", "force"))
        return PlantState(*self._update(xs, vs, self.acceleration(fs), self.dt))

    def __repr__(self) -> str:
        return f"PointMass(mass={self.mass}, dt={self.dt}, integrator={self.integrator!r})"
