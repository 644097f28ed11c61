"""Energy, passivity condition and the non-passive region (eq:energy_system,
eq:passivity_condition, lemma:passivity)."""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .._validation import (
    as_count,
    as_float_array,
    as_points,
    behaved,
    check_finite,
    infer_dimension,
)
from ..exceptions import InvalidParameterError, ShapeError

#: Relative tolerance of the symmetry check of a damping matrix.
_SYMMETRY_RTOL = 1e-9


def _vectors(
    value: Any, name: str, dimension: int | None = None, like: str | None = None
) -> np.ndarray:
    """A finite ``(..., N)`` batch of vectors (N read from ``value`` if not given)."""
    if dimension is None:
        dimension = infer_dimension(value, name)
    return behaved(as_points(value, name, dimension, like=like))


def _matrices(value: Any, name: str, dimension: int | None, like: str | None = None) -> np.ndarray:
    """A finite ``(..., N, N)`` batch of square matrices (any N >= 1 if not given)."""
    array = as_float_array(value, name)
    if dimension is None and array.ndim >= 2 and array.shape[-1] == array.shape[-2] >= 1:
        dimension = array.shape[-1]
    if dimension is None or array.ndim < 2 or array.shape[-2:] != (dimension, dimension):
        want = "N, N" if dimension is None else f"{dimension}, {dimension}"
        source = f" to match {like}" if like else ""
        raise ShapeError(f"{name}: expected shape (..., {want}){source}, got {tuple(array.shape)}")
    check_finite(array, name)
    return behaved(array)


def _batch(**shapes: tuple[int, ...]) -> tuple[int, ...]:
    """The broadcast batch shape of the named arguments, or :class:`ShapeError`."""
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError as error:
        described = ", ".join(f"{name} {shape}" for name, shape in shapes.items())
        raise ShapeError(
            f"{', '.join(shapes)}: batch shapes do not broadcast ({described})"
        ) from error


def _mass_matrix(mass: Any, dimension: int) -> np.ndarray:
    m = as_float_array(mass, "mass")
    check_finite(m, "mass")
    if m.ndim == 0:
        if not float(m) > 0:
            raise InvalidParameterError(f"mass: must be > 0, got {float(m)}")
        return float(m) * np.eye(dimension)
    if m.ndim < 2 or m.shape[-2:] != (dimension, dimension):
        raise ShapeError(
            f"mass: expected a scalar or (..., {dimension}, {dimension}) matrix to match xdot, "
            f"got shape {tuple(m.shape)}"
        )
    return behaved(m)


def kinetic_energy(xdot: Any, mass: Any = 1.0) -> np.ndarray:
    """``W = 1/2 xdot^T M xdot`` [J] (eq:energy_system), shape ``(...)``."""
    v = _vectors(xdot, "xdot")
    m = _mass_matrix(mass, v.shape[-1])
    _batch(xdot=v.shape[:-1], mass=m.shape[:-2])
    return 0.5 * np.einsum("...i,...ij,...j->...", v, m, v)


def passivity_margin(xdot: Any, damping: Any, f: Any) -> np.ndarray:
    """``xdot^T D (xdot - f)`` [W]; passive where it is ``>= 0`` (eq:passivity_condition).

    The rate of the kinetic energy is ``dW/dt = -passivity_margin + xdot^T tau_e``, so a
    non-negative margin means the controller does not inject energy.
    """
    v = _vectors(xdot, "xdot")
    n = v.shape[-1]
    d = _matrices(damping, "damping", n, like="xdot")
    target = _vectors(f, "f", n, like="xdot")
    _batch(xdot=v.shape[:-1], damping=d.shape[:-2], f=target.shape[:-1])
    return np.einsum("...i,...ij,...j->...", v, d, v - target)


def energy_rate(xdot: Any, damping: Any, f: Any, external_force: Any = None) -> np.ndarray:
    """``dW/dt = -xdot^T D (xdot - f) + xdot^T tau_e`` [W] (proof of lemma:passivity)."""
    rate = -passivity_margin(xdot, damping, f)
    if external_force is not None:
        v = _vectors(xdot, "xdot")
        tau = _vectors(external_force, "external_force", v.shape[-1], like="xdot")
        _batch(xdot=v.shape[:-1], external_force=tau.shape[:-1], rate=rate.shape)
        rate = rate + np.einsum("...i,...i->...", v, tau)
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
        v = _vectors(velocity, "velocity", self.center.shape[-1], like="the region")
        _batch(velocity=v.shape[:-1], region=self.center.shape[:-1])
        v = v - self.center
        local = np.einsum("...ij,...i->...j", self.axes, v)
        with np.errstate(divide="ignore", invalid="ignore"):
            scaled = np.where(self.semi_axes > 0, local / self.semi_axes, np.inf)
        return np.sum(scaled**2, axis=-1) < 1.0

    def boundary(self, samples: int = 200) -> np.ndarray:
        """Points on the boundary of a 2-D region, shape ``(samples, 2)`` (for plots)."""
        if self.center.shape != (2,):
            raise ShapeError(
                f"boundary: only single 2-D regions can be drawn, this one has center shape "
                f"{self.center.shape}"
            )
        samples = as_count(samples, "samples", minimum=2, maximum=10**7)
        angle = np.linspace(0.0, 2.0 * np.pi, samples)
        circle = np.stack([np.cos(angle), np.sin(angle)], axis=-1) * self.semi_axes
        return self.center + circle @ self.axes.T


def non_passive_region(damping: Any, f: Any) -> NonPassiveRegion:
    """The region of velocities where the controller may inject energy (lemma:passivity).

    Args:
        damping: Symmetric positive-definite ``D``, shape ``(..., N, N)``.
        f: Desired velocity, shape ``(..., N)``.
    """
    d = _matrices(damping, "damping", None)
    target = _vectors(f, "f", d.shape[-1], like="damping")
    _batch(damping=d.shape[:-2], f=target.shape[:-1])
    asymmetry = np.abs(d - np.swapaxes(d, -1, -2))
    if np.any(asymmetry > _SYMMETRY_RTOL * np.max(np.abs(d), initial=0.0)):
        raise InvalidParameterError("damping: must be symmetric (D = D^T)")
    eigenvalues, axes = np.linalg.eigh(d)
    if np.any(eigenvalues <= 0):
        raise InvalidParameterError(
            f"damping: must be positive definite, smallest eigenvalue {eigenvalues.min():.3g}"
        )
    level = np.einsum("...i,...ij,...j->...", target, d, target)[..., None] / 4.0
    return NonPassiveRegion(target / 2.0, axes, np.sqrt(level / eigenvalues))
