"""Energy, passivity condition and the non-passive region (eq:energy_system,
eq:passivity_condition, lemma:passivity)."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._validation import as_float_array, check_finite
from ..exceptions import ShapeError


def _mass_matrix(mass: Any, dimension: int) -> np.ndarray:
    m = as_float_array(mass, "mass")
    check_finite(m, "mass")
    if m.ndim == 0:
        return float(m) * np.eye(dimension)
    if m.shape[-2:] != (dimension, dimension):
        raise ShapeError(f"mass: expected a scalar or (..., {dimension}, {dimension}) matrix")
    return m


def kinetic_energy(xdot: Any, mass: Any = 1.0) -> np.ndarray:
    """``W = 1/2 xdot^T M xdot`` [J] (eq:energy_system), shape ``(...)``."""
    v = as_float_array(xdot, "xdot")
    m = _mass_matrix(mass, v.shape[-1])
    return 0.5 * np.einsum("...i,...ij,...j->...", v, m, v)


def passivity_margin(xdot: Any, damping: Any, f: Any) -> np.ndarray:
    """``xdot^T D (xdot - f)`` [W]; passive where it is ``>= 0`` (eq:passivity_condition).

    The rate of the kinetic energy is ``dW/dt = -passivity_margin + xdot^T tau_e``, so a
    non-negative margin means the controller does not inject energy.
    """
    v = as_float_array(xdot, "xdot")
    d = as_float_array(damping, "damping")
    target = as_float_array(f, "f")
    return np.einsum("...i,...ij,...j->...", v, d, v - target)


def energy_rate(xdot: Any, damping: Any, f: Any, external_force: Any = None) -> np.ndarray:
    """``dW/dt = -xdot^T D (xdot - f) + xdot^T tau_e`` [W] (proof of lemma:passivity)."""
    rate = -passivity_margin(xdot, damping, f)
    if external_force is not None:
        rate = rate + np.einsum(
            "...i,...i->...",
            as_float_array(xdot, "xdot"),
            as_float_array(external_force, "external_force"),
        )
    return rate


class NonPassiveRegion(NamedTuple):
    """The ellipsoid ``{v : v^T D (v - f) < 0}`` in velocity space.

    ``(v - c)^T D (v - c) < f^T D f / 4`` with ``c = f / 2``: semi-axes ``semi_axes[i]``
    along the columns ``axes[:, i]`` (eigenvectors of ``D``). For ``D = I`` it is the
    circle of radius ``|f| / 2`` around ``f / 2`` (Thales, proof of lemma:passivity).
    """

    center: np.ndarray
    axes: np.ndarray
    semi_axes: np.ndarray

    def contains(self, velocity: Any) -> np.ndarray:
        """Whether each velocity lies strictly inside the region."""
        v = as_float_array(velocity, "velocity") - self.center
        local = np.einsum("...ij,...i->...j", self.axes, v)
        with np.errstate(divide="ignore", invalid="ignore"):
            scaled = np.where(self.semi_axes > 0, local / self.semi_axes, np.inf)
        return np.sum(scaled**2, axis=-1) < 1.0

    def boundary(self, samples: int = 200) -> np.ndarray:
        """Points on the boundary of a 2-D region, shape ``(samples, 2)`` (for plots)."""
        if self.center.shape != (2,):
            raise ShapeError("boundary: only single 2-D regions can be drawn")
        angle = np.linspace(0.0, 2.0 * np.pi, samples)
        circle = np.stack([np.cos(angle), np.sin(angle)], axis=-1) * self.semi_axes
        return self.center + circle @ self.axes.T


def non_passive_region(damping: Any, f: Any) -> NonPassiveRegion:
    """The region of velocities where the controller may inject energy (lemma:passivity).

    Args:
        damping: Symmetric positive-definite ``D``, shape ``(..., N, N)``.
        f: Desired velocity, shape ``(..., N)``.
    """
    d = as_float_array(damping, "damping")
    target = as_float_array(f, "f")
    eigenvalues, axes = np.linalg.eigh(d)
    if np.any(eigenvalues <= 0):
        raise ShapeError("damping: must be positive definite")
    level = np.einsum("...i,...ij,...j->...", target, d, target)[..., None] / 4.0
    return NonPassiveRegion(target / 2.0, axes, np.sqrt(level / eigenvalues))
