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

from ._jit import MAX_MAGNITUDE, first_bad
from .exceptions import InvalidParameterError, NonFiniteError, ShapeError

_FLOAT64 = np.dtype(np.float64)


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array; raise :class:`ShapeError` for non-numeric input."""
    if type(value) is np.ndarray and value.dtype is _FLOAT64:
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
    values = np.ascontiguousarray(array, dtype=np.float64)
    if first_bad(values.reshape(1, -1)) < 0:
        return
    flat_values = values.reshape(-1)
    bad = int(np.count_nonzero(~np.isfinite(flat_values)))
    if bad:
        raise NonFiniteError(f"{name}: {bad} of {array.size} values are NaN or infinite")
    peak = float(np.max(np.abs(flat_values)))
    raise NonFiniteError(
        f"{name}: values up to {peak:.3g} exceed the supported magnitude {MAX_MAGNITUDE:.0e}"
    )


def as_points(value: Any, name: str, dimension: int, *, check: bool = True) -> np.ndarray:
    """Validate a batch of N-D vectors of shape ``(..., dimension)``."""
    array = value if type(value) is np.ndarray and value.dtype is _FLOAT64 else None
    if array is None:
        array = as_float_array(value, name)
    if array.ndim == 0 or array.shape[-1] != dimension:
        raise ShapeError(f"{name}: expected shape (..., {dimension}), got {tuple(array.shape)}")
    if check:
        check_finite(array, name)
    return array


def as_rows(value: Any, name: str, dimension: int) -> np.ndarray:
    """A batch of ``dimension``-vectors as a C-contiguous float64 ``(M, N)`` array.

    The fast path (the torque-loop case: a contiguous float64 array of shape ``(N,)`` or
    ``(M, N)``) costs one view; anything else goes through :func:`as_points`. No NaN scan
    (the kernels do it).
    """
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.flags.c_contiguous:
        if value.ndim == 1 and value.shape[0] == dimension:
            return value[None]
        if value.ndim == 2 and value.shape[1] == dimension:
            return value
    return flat(as_points(value, name, dimension, check=False))


def restore(out: np.ndarray, like: Any) -> np.ndarray:
    """``out (M, N)`` in the batch shape of the input ``like`` (a view)."""
    shape = like.shape if type(like) is np.ndarray else np.shape(like)
    if len(shape) == 1:
        return out[0]
    if len(shape) == 2:
        return out
    return out.reshape(shape)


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
    shape = arrays[0].shape
    for array, name in zip(arrays[1:], names[1:], strict=True):
        if array.shape != shape:
            batch = shape[:-1]
            raise ShapeError(
                f"{name}: batch shape {tuple(array.shape[:-1])} does not match "
                f"{names[0]}'s {tuple(batch)}"
            )
    return shape[:-1]


def flat(array: np.ndarray) -> np.ndarray:
    """``array`` reshaped to 2-D ``(M, N)``, C-contiguous (no copy when possible)."""
    if array.ndim != 2:
        array = array.reshape(-1, array.shape[-1])
    return array if array.flags.c_contiguous else np.ascontiguousarray(array)


def same_shapes(arrays: Sequence[np.ndarray], names: Sequence[str]) -> None:
    """Raise :class:`ShapeError` unless all ``arrays`` have the shape of the first."""
    shape = arrays[0].shape
    if all(a.shape == shape for a in arrays[1:]):
        return
    broadcast_batch(arrays, names)
