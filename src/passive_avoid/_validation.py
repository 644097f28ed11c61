"""Input validation at the public boundary (never inside the numerical kernels).

All array helpers return *behaved* float64 arrays (C-contiguous, aligned, writeable, native
byte order) so that the compiled kernels read exactly one array type, and raise
the exceptions of :mod:`passive_avoid.exceptions` with the argument's name in the message.

Accepted input (the policy every public entry point follows):

* arrays and nested sequences of real numbers: any float or (unsigned) integer dtype, any
  memory layout (Fortran order, strides, read-only, byte-swapped); they are converted to
  float64 and give the same numbers as a contiguous float64 array;
* rejected with :class:`~passive_avoid.exceptions.DTypeError`: complex, **bool** (a mask
  passed as a state is a bug; ``True`` is not a coordinate), strings, bytes, objects
  (including ``None``), datetimes and structured dtypes;
* ragged sequences raise :class:`~passive_avoid.exceptions.ShapeError`;
* values: NaN, +-inf and magnitudes beyond :data:`MAX_MAGNITUDE` (1e150) raise
  :class:`~passive_avoid.exceptions.NonFiniteError` (arrays) or
  :class:`~passive_avoid.exceptions.InvalidParameterError` (scalar parameters);
* scalar parameters must be real numbers (``bool`` and strings are rejected);
* batches: ``(..., N)`` with any number of leading axes, including empty batches
  ``(0, N)`` (empty results); ``()`` and ``(0,)`` are not a batch of N-vectors.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from typing import Any

import numpy as np

from ._core import MAX_MAGNITUDE, first_bad
from .exceptions import DTypeError, InvalidParameterError, NonFiniteError, ShapeError

#: Largest supported space dimension N of obstacles (their packed rotation has N^2 entries).
MAX_DIMENSION = 1000

_FLOAT64 = np.dtype(np.float64)

#: dtype kinds converted to float64: floating point, signed and unsigned integers.
_REAL_KINDS = "fiu"


def describe(value: Any) -> str:
    """A short description of ``value`` for error messages."""
    if isinstance(value, np.ndarray):
        return f"an array of dtype {value.dtype} and shape {tuple(value.shape)}"
    if value is None or isinstance(value, bool | numbers.Number):
        return repr(value)
    if isinstance(value, str | bytes):
        text = repr(value)
        return f"the string {text if len(text) <= 40 else text[:37] + '...'}"
    return f"a {type(value).__name__}"


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``value`` as a float64 array (no copy if it already is one).

    Raises :class:`DTypeError` for non-real dtypes and :class:`ShapeError` for ragged input.
    """
    if type(value) is np.ndarray:
        if value.dtype is _FLOAT64:
            return value
        array = value
    elif isinstance(value, np.ndarray):  # subclasses (np.matrix, masked arrays): plain data
        array = np.asarray(value)
    else:
        try:
            array = np.asarray(value)
        except (TypeError, ValueError, OverflowError) as error:
            raise ShapeError(
                f"{name}: expected a numeric array (a regular nested sequence of numbers), "
                f"got {describe(value)} ({error})"
            ) from error
    if array.dtype.kind == "O" and array.size and _all_integers(array):
        raise NonFiniteError(
            f"{name}: integers beyond the float64 range exceed the supported magnitude "
            f"{MAX_MAGNITUDE:.0e}"
        )
    if array.dtype.kind not in _REAL_KINDS:
        what = "None" if value is None else f"{describe(value)}"
        raise DTypeError(
            f"{name}: expected real numbers (a float or integer array), got {what}"
            + ("" if isinstance(value, np.ndarray) else f" (dtype {array.dtype})")
        )
    return array.astype(np.float64)


def _all_integers(array: np.ndarray) -> bool:
    """Whether an object array holds Python integers only (too large for int64)."""
    return all(isinstance(v, numbers.Integral) and not isinstance(v, bool) for v in array.flat)


def behaved(array: np.ndarray) -> np.ndarray:
    """``array`` itself if C-contiguous, aligned and writeable, else a copy that is."""
    return array if array.flags.carray else np.array(array, dtype=np.float64, order="C")


def check_finite(array: np.ndarray, name: str) -> None:
    """Raise :class:`NonFiniteError` if ``array`` holds NaN, inf or absurdly large values."""
    if array.size == 0:
        return
    if type(array) is np.ndarray and array.dtype is _FLOAT64 and array.flags.carray:
        values = array
    else:
        values = np.array(array, dtype=np.float64, order="C")
    if first_bad(values.reshape(1, -1)) < 0:
        return
    flat_values = values.reshape(-1)
    bad = int(np.count_nonzero(~np.isfinite(flat_values)))
    if bad:
        raise NonFiniteError(f"{name}: {bad} of {array.size} values are NaN or infinite")
    peak = float(np.max(np.abs(flat_values)))
    raise NonFiniteError(
        f"{name}: values up to {peak!r} exceed the supported magnitude {MAX_MAGNITUDE:.0e}"
    )


def infer_dimension(value: Any, name: str) -> int:
    """The length N of the last axis of ``value`` (an ``(..., N)`` batch), N >= 1."""
    if (
        type(value) is np.ndarray
        and value.ndim
        and value.shape[-1]
        and value.dtype.kind in _REAL_KINDS
    ):
        return value.shape[-1]
    shape = as_float_array(value, name).shape
    if not shape or not shape[-1]:
        raise ShapeError(f"{name}: expected shape (..., N) with N >= 1, got {shape}")
    return shape[-1]


def as_points(
    value: Any, name: str, dimension: int, *, check: bool = True, like: str | None = None
) -> np.ndarray:
    """Validate a batch of N-D vectors of shape ``(..., dimension)``.

    ``like`` names the argument the dimension was read from (for the message).
    """
    array = value if type(value) is np.ndarray and value.dtype is _FLOAT64 else None
    if array is None:
        array = as_float_array(value, name)
    if array.ndim == 0 or array.shape[-1] != dimension:
        source = f" to match {like}" if like is not None and like != name else ""
        raise ShapeError(
            f"{name}: expected shape (..., {dimension}){source}, got {tuple(array.shape)}"
        )
    if check:
        check_finite(array, name)
    return array


def as_rows(value: Any, name: str, dimension: int) -> np.ndarray:
    """A batch of ``dimension``-vectors as a behaved float64 ``(M, N)`` array.

    The fast path (the torque-loop case: a contiguous float64 array of shape ``(N,)`` or
    ``(M, N)``) costs one view; anything else goes through :func:`as_points`. No NaN scan
    (the kernels do it).
    """
    if type(value) is np.ndarray and value.dtype is _FLOAT64 and value.flags.carray:
        if value.ndim == 1 and value.shape[0] == dimension:
            return value[None]
        if value.ndim == 2 and value.shape[1] == dimension:
            return value
    return flat(as_points(value, name, dimension, check=False))


def state_rows(
    x: Any,
    xdot: Any,
    third: Any,
    dimension: int,
    names: Sequence[str],
    like: str | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three ``(..., N)`` batches of equal shape as behaved float64 ``(M, N)`` arrays.

    The hot path (three contiguous float64 arrays of one shape ``(N,)`` or ``(M, N)``)
    costs three views; anything else is fully validated (dtype, shape, equal batch
    shapes, no broadcasting). No NaN scan (the kernels do it).
    """
    if type(x) is np.ndarray and type(xdot) is np.ndarray and type(third) is np.ndarray:
        shape = x.shape
        if (
            xdot.shape == shape
            and third.shape == shape
            and x.dtype is _FLOAT64
            and xdot.dtype is _FLOAT64
            and third.dtype is _FLOAT64
            and x.flags.carray
            and xdot.flags.carray
            and third.flags.carray
        ):
            if len(shape) == 1:
                if shape[0] == dimension:
                    return x[None], xdot[None], third[None]
            elif len(shape) == 2 and shape[1] == dimension:
                return x, xdot, third
    arrays = [
        as_float_array(value, label) for value, label in zip((x, xdot, third), names, strict=True)
    ]
    arrays = [
        as_points(a, label, dimension, check=False, like=like)
        for a, label in zip(arrays, names, strict=True)
    ]
    broadcast_batch(arrays, names)
    return flat(arrays[0]), flat(arrays[1]), flat(arrays[2])


def restore(out: np.ndarray, like: Any) -> np.ndarray:
    """``out (M, N)`` in the batch shape of the input ``like`` (a view)."""
    shape = like.shape if type(like) is np.ndarray else np.shape(like)
    if len(shape) == 1:
        return out[0]
    if len(shape) == 2:
        return out
    return out.reshape(shape)


def as_vector(value: Any, name: str, dimension: int | None = None) -> np.ndarray:
    """A single finite, non-empty 1-D vector (copy), optionally of a given length."""
    array = np.array(as_float_array(value, name), dtype=np.float64)
    if array.ndim != 1 or (dimension is not None and array.shape[0] != dimension):
        want = f"({dimension},)" if dimension is not None else "(N,)"
        raise ShapeError(f"{name}: expected shape {want}, got {tuple(array.shape)}")
    if array.shape[0] == 0:
        raise ShapeError(f"{name}: expected a non-empty vector of shape (N,), got shape (0,)")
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
    """A finite Python float of magnitude <= :data:`MAX_MAGNITUDE`, with range checks.

    Accepts real numbers (Python or NumPy, and 0-d real arrays); rejects ``bool``,
    strings, complex numbers and arrays with elements.
    """
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        real = value
    elif (
        type(value) is np.ndarray and value.ndim == 0 and value.dtype.kind in _REAL_KINDS
    ):  # a 0-d array
        real = value.item()
    else:
        raise InvalidParameterError(f"{name}: expected a real number, got {describe(value)}")
    try:
        number = float(real)
    except (OverflowError, TypeError, ValueError) as error:
        raise InvalidParameterError(f"{name}: expected a finite number, got {value!r}") from error
    if not math.isfinite(number):
        raise InvalidParameterError(f"{name}: must be finite, got {number}")
    if not abs(number) <= MAX_MAGNITUDE:
        raise InvalidParameterError(
            f"{name}: {number:.3g} exceeds the supported magnitude {MAX_MAGNITUDE:.0e}"
        )
    if positive and not number > 0:
        raise InvalidParameterError(f"{name}: must be > 0, got {number}")
    if nonnegative and not number >= 0:
        raise InvalidParameterError(f"{name}: must be >= 0, got {number}")
    if greater_than is not None and not number > greater_than:
        raise InvalidParameterError(f"{name}: must be > {greater_than}, got {number}")
    return number


def as_count(value: Any, name: str, *, minimum: int | None = 0, maximum: int | None = None) -> int:
    """An integer ``minimum <= value <= maximum`` (integral floats such as ``3.0`` accepted;
    ``None`` bounds are open)."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        count = int(value)
    elif isinstance(value, numbers.Real) and not isinstance(value, bool):
        number = float(value)
        if not number.is_integer():
            raise InvalidParameterError(f"{name}: expected an integer, got {value!r}")
        count = int(number)
    else:
        raise InvalidParameterError(f"{name}: expected an integer, got {describe(value)}")
    if (minimum is not None and count < minimum) or (maximum is not None and count > maximum):
        bounds = " and ".join(
            text
            for text in (
                None if minimum is None else f">= {minimum}",
                None if maximum is None else f"<= {maximum}",
            )
            if text
        )
        raise InvalidParameterError(f"{name}: must be {bounds}, got {count}")
    return count


def as_flag(value: Any, name: str) -> bool:
    """A ``bool`` (Python or NumPy); anything else raises :class:`InvalidParameterError`."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    raise InvalidParameterError(f"{name}: expected True or False, got {describe(value)}")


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
    """``array`` reshaped to 2-D ``(M, N)``, behaved (no copy when possible)."""
    if array.ndim != 2:
        array = array.reshape(-1, array.shape[-1])
    return behaved(array)


def read_only(array: np.ndarray) -> np.ndarray:
    """A read-only view of ``array`` (it still sees the array's later updates)."""
    view = array.view()
    view.flags.writeable = False
    return view
