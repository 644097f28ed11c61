"""Input validation at the public boundary (never inside the numerical kernels).

All helpers return C-contiguous float64 arrays so that the JIT kernels see exactly one
array type (one compilation), and raise the exceptions of :mod:`passive_avoid.exceptions`
with the argument's name in the message.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .exceptions import InvalidParameterError, NonFiniteError, ShapeError

#: Largest accepted coordinate magnitude [m or m/s or N]. Beyond it squares overflow the
#: float64 range inside norms; no robot workspace comes near it.
MAX_MAGNITUDE = 1e150


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array; raise :class:`ShapeError` for non-numeric input."""
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        return value
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise ShapeError(
            f"{name}: expected a numeric array, got {type(value).__name__}"
        ) from error
    if array.dtype != np.float64:  # pragma: no cover - asarray guarantees it
        raise ShapeError(f"{name}: expected float64 values")
    return array


def check_finite(array: np.ndarray, name: str) -> None:
    """Raise :class:`NonFiniteError` if ``array`` holds NaN, inf or absurdly large values."""
    if array.size == 0:
        return
    flat_values = array.reshape(-1)
    # One BLAS call: the sum of squares is finite and <= MAX^2 only if every entry is.
    with np.errstate(over="ignore", invalid="ignore"):
        if float(np.dot(flat_values, flat_values)) <= MAX_MAGNITUDE**2:
            return
    bad = int(np.count_nonzero(~np.isfinite(flat_values)))
    if bad:
        raise NonFiniteError(f"{name}: {bad} of {array.size} values are NaN or infinite")
    peak = float(np.max(np.abs(flat_values)))
    if peak > MAX_MAGNITUDE:
        raise NonFiniteError(
            f"{name}: values up to {peak:.3g} exceed the supported magnitude {MAX_MAGNITUDE:.0e}"
        )


def as_points(value: Any, name: str, dimension: int, *, check: bool = True) -> np.ndarray:
    """Validate a batch of N-D vectors of shape ``(..., dimension)``."""
    array = as_float_array(value, name)
    if array.ndim == 0 or array.shape[-1] != dimension:
        raise ShapeError(f"{name}: expected shape (..., {dimension}), got {tuple(array.shape)}")
    if check:
        check_finite(array, name)
    return array


def as_vector(value: Any, name: str, dimension: int | None = None) -> np.ndarray:
    """A single finite 1-D vector (copy), optionally of a given length."""
    array = np.array(as_float_array(value, name), dtype=np.float64)
    if array.ndim != 1 or (dimension is not None and array.shape[0] != dimension):
        want = f"({dimension},)" if dimension is not None else "(N,)"
        raise ShapeError(f"{name}: expected shape {want}, got {tuple(array.shape)}")
    check_finite(array, name)
    return array


def as_matrix(value: Any, name: str, dimension: int) -> np.ndarray:
    """A finite square ``(dimension, dimension)`` matrix (copy)."""
    array = np.array(as_float_array(value, name), dtype=np.float64)
    if array.shape != (dimension, dimension):
        raise ShapeError(
            f"{name}: expected shape ({dimension}, {dimension}), got {tuple(array.shape)}"
        )
    check_finite(array, name)
    return array


def as_scalar(
    value: Any,
    name: str,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    greater_than: float | None = None,
) -> float:
    """A finite Python float, with optional range checks."""
    try:
        number = float(value)
    except (TypeError, ValueError) as error:
        raise InvalidParameterError(f"{name}: expected a number, got {value!r}") from error
    if not math.isfinite(number):
        raise InvalidParameterError(f"{name}: must be finite, got {number}")
    if positive and not number > 0:
        raise InvalidParameterError(f"{name}: must be > 0, got {number}")
    if nonnegative and not number >= 0:
        raise InvalidParameterError(f"{name}: must be >= 0, got {number}")
    if greater_than is not None and not number > greater_than:
        raise InvalidParameterError(f"{name}: must be > {greater_than}, got {number}")
    return number


def broadcast_batch(arrays: Sequence[np.ndarray], names: Sequence[str]) -> tuple[int, ...]:
    """The common batch shape of several ``(..., N)`` arrays (no broadcasting)."""
    batch = arrays[0].shape[:-1]
    for array, name in zip(arrays[1:], names[1:], strict=True):
        if array.shape[:-1] != batch:
            raise ShapeError(
                f"{name}: batch shape {tuple(array.shape[:-1])} does not match "
                f"{names[0]}'s {tuple(batch)}"
            )
    return batch


def flat(array: np.ndarray) -> np.ndarray:
    """``array`` reshaped to 2-D ``(M, N)``, C-contiguous (no copy when possible)."""
    return np.ascontiguousarray(array.reshape(-1, array.shape[-1]))
