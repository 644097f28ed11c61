"""Discrete-time stability of the damping controller (the paper's appendix lemma).

With the explicit-Euler update of eq:discrete_time_dynamics the velocity error evolves by
``I - dt M^{-1} D``. All its eigenvalues lie in ``[-1, 1)`` iff every damping value
satisfies ``s <= 2 min eig(M) / dt``. The bound is inclusive (the paper's qualitative scene
uses exactly ``s_o = 2 m / dt``), but note what the boundary means:

* ``s = 2 m / dt``: eigenvalue ``-1``; a velocity error along that direction flips sign
  every step **without decaying** (marginally stable, bounded but not convergent);
* ``s = m / dt``: eigenvalue 0, the deadbeat value: the error is removed in one step;
* ``s > 2 m / dt``: ``|1 - dt s / m| > 1``, the error grows geometrically.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np

from .._validation import as_float_array, as_scalar, check_finite
from ..exceptions import InvalidParameterError, ShapeError, UnstableGainsError

#: Relative slack when comparing damping values with the (inclusive) bound.
_BOUND_RTOL = 1e-12


def smallest_mass(mass: Any) -> float:
    """``min eig(M)`` of a scalar mass or an SPD mass matrix [kg]."""
    m = as_float_array(mass, "mass")
    check_finite(m, "mass")
    if m.ndim == 0:
        value = float(m)
    else:
        if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
            raise InvalidParameterError(f"mass: expected a scalar or square matrix, got {m.shape}")
        if not np.allclose(m, m.T):
            raise InvalidParameterError("mass: matrix must be symmetric")
        value = float(np.linalg.eigvalsh(m)[0])
    if not value > 0:
        raise InvalidParameterError(f"mass: must be positive (definite), got min eig {value}")
    return value


def discrete_stability_bound(mass: Any, dt: float) -> float:
    """Largest admissible damping value ``2 min eig(M) / dt`` [N s/m]."""
    dt = as_scalar(dt, "dt", positive=True)
    return 2.0 * smallest_mass(mass) / dt


class RecommendedGains(NamedTuple):
    """The paper's recommended damping values for a given mass and time step [N s/m]."""

    s_obstacle: float
    s_follow: float
    s_compliant: float


def recommended_gains(mass: Any, dt: float) -> RecommendedGains:
    """``s_o = 2 m / dt``, ``s_f = m / dt``, ``s_c = 0.1 m / dt`` (appendix).

    The paper prints ``1/dt`` and ``0.1/dt``, i.e. for unit mass; ``m = min eig(M)``.
    ``s_o`` sits exactly on the bound (non-decaying sign flip along the normal, see the
    module docstring); ``s_f`` is the deadbeat value.
    """
    m = smallest_mass(mass)
    dt = as_scalar(dt, "dt", positive=True)
    return RecommendedGains(2.0 * m / dt, m / dt, 0.1 * m / dt)


class DiscreteStability(NamedTuple):
    """Verdict of :func:`check_discrete_stability`.

    Attributes:
        bound: ``2 min eig(M) / dt`` [N s/m].
        largest_damping: The largest damping value checked [N s/m].
        spectral_radius: ``max |1 - dt s / m|`` over the values (``<= 1`` stable).
        stable: ``largest_damping <= bound``.
    """

    bound: float
    largest_damping: float
    spectral_radius: float
    stable: bool


def _damping_values(gains: Any) -> list[float]:
    values = getattr(gains, "damping_values", gains)
    if isinstance(values, numbers.Real | np.ndarray) and np.ndim(values) == 0:
        values = [values]
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        raise InvalidParameterError(
            "gains: expected a controller, RecommendedGains or an iterable of damping values"
        )
    result = [as_scalar(v, "gains", positive=True) for v in values]
    if not result:
        raise InvalidParameterError("gains: no damping values given")
    return result


def discrete_stability(gains: Any, mass: Any, dt: float) -> DiscreteStability:
    """Evaluate the appendix lemma for ``gains`` (controller or damping values)."""
    values = _damping_values(gains)
    m = smallest_mass(mass)
    dt = as_scalar(dt, "dt", positive=True)
    bound = 2.0 * m / dt
    largest = max(values)
    radius = max(abs(1.0 - dt * s / m) for s in values)
    return DiscreteStability(bound, largest, radius, largest <= bound * (1.0 + _BOUND_RTOL))


def check_discrete_stability(gains: Any, mass: Any, dt: float) -> DiscreteStability:
    """Like :func:`discrete_stability`, but raise :class:`UnstableGainsError` when unstable."""
    verdict = discrete_stability(gains, mass, dt)
    if not verdict.stable:
        raise UnstableGainsError(
            f"gains: largest damping value {verdict.largest_damping:.6g} exceeds the "
            f"discrete-time bound 2 min eig(M) / dt = {verdict.bound:.6g} "
            f"(mass {smallest_mass(mass):.6g}, dt {dt:.6g}); the velocity error would grow "
            f"by a factor {verdict.spectral_radius:.4g} per step"
        )
    return verdict


def velocity_error_eigenvalues(damping: Any, mass: Any, dt: float) -> np.ndarray:
    """Eigenvalues of ``I - dt M^{-1} D`` (eq:discrete_time_proof), shape ``(..., N)``."""
    d = np.ascontiguousarray(as_float_array(damping, "damping"))
    if d.ndim < 2 or d.shape[-1] != d.shape[-2] or d.shape[-1] == 0:
        raise ShapeError(f"damping: expected shape (..., N, N), got {tuple(d.shape)}")
    check_finite(d, "damping")
    dt = as_scalar(dt, "dt", positive=True)
    m = as_float_array(mass, "mass")
    smallest_mass(m)  # finite, scalar or square, symmetric positive definite
    n = d.shape[-1]
    if m.ndim and m.shape != (n, n):
        raise ShapeError(f"mass: expected a scalar or ({n}, {n}) matrix, got {tuple(m.shape)}")
    inv = np.eye(n) / float(m) if m.ndim == 0 else np.linalg.inv(m)
    return np.linalg.eigvals(np.eye(n) - dt * inv @ d)
