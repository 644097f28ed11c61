"""Just-in-time compilation helpers (numba).

Every equation is written once, as a per-point :func:`jit` function. A batch is processed
by a loop over ``prange`` decorated with :func:`batch_kernel`, which compiles that one loop
twice: serially, for small batches (no thread start-up cost; the single-agent
control-loop path), and multi-threaded, for large batches (Monte-Carlo simulation).

Compiled code is cached on disk (``cache=True``), so the compile cost (seconds) is paid
once per installation, not per process.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

import numba

#: Batches at least this large use the multi-threaded variant.
PARALLEL_THRESHOLD = 512

#: Chunks a thread takes at a time in the parallel variant (dynamic scheduling).
DYNAMIC_CHUNKS = 2

#: Points per work chunk: scratch memory is allocated once per chunk, not per point.
CHUNK = 128

#: Largest accepted magnitude of any input coordinate [m, m/s, N]: beyond it squares
#: overflow float64 inside norms; no robot workspace comes near it.
MAX_MAGNITUDE = 1e150

prange = numba.prange


def jit(function: Callable[..., Any]) -> Callable[..., Any]:
    """Compile a per-point helper; it is inlined into the batch kernels that call it."""
    return numba.njit(cache=True, inline="always", error_model="numpy")(function)


@jit
def chunks(count):
    """Number of :data:`CHUNK`-sized chunks covering ``count`` points."""
    return (count + CHUNK - 1) // CHUNK


@jit
def first_bad(array):
    """For a 2-D ``array``: flat index of the first entry that is NaN, infinite or larger than
    :data:`MAX_MAGNITUDE` in magnitude, or -1 (a cheap scan done inside the kernels)."""
    m, n = array.shape
    for p in range(m):
        for i in range(n):
            if not abs(array[p, i]) <= MAX_MAGNITUDE:
                return p * n + i
    return -1


def _renamed(function: Callable[..., Any], suffix: str) -> Callable[..., Any]:
    # numba keys its on-disk cache by qualified name: the parallel variant of the same
    # source needs its own name, or it would load the serial machine code.
    clone = types.FunctionType(
        function.__code__,
        function.__globals__,
        function.__name__ + suffix,
        function.__defaults__,
        function.__closure__,
    )
    clone.__qualname__ = function.__qualname__ + suffix
    clone.__module__ = function.__module__
    clone.__doc__ = function.__doc__
    return clone


class BatchKernel:
    """A batch loop compiled serially and in parallel; call with the batch size first."""

    def __init__(self, function: Callable[..., Any]) -> None:
        self.__doc__ = function.__doc__
        self.__name__ = function.__name__
        self.serial = numba.njit(cache=True, error_model="numpy")(function)
        self.parallel = numba.njit(cache=True, parallel=True, error_model="numpy")(
            _renamed(function, "_parallel")
        )

    def __call__(self, count: int, *args: Any) -> Any:
        if count < PARALLEL_THRESHOLD:
            return self.serial(*args)
        # hand out work dynamically, a few chunks at a time: on shared (virtual) cores a
        # static split makes every step wait for the slowest thread
        with numba.parallel_chunksize(DYNAMIC_CHUNKS):
            return self.parallel(*args)


def batch_kernel(function: Callable[..., Any]) -> BatchKernel:
    """Decorate a loop over ``prange(points.shape[0])`` as a :class:`BatchKernel`."""
    return BatchKernel(function)
