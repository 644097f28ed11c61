"""Just-in-time compilation helpers (numba).

Every equation is written once, as a per-point :func:`jit` function. A batch is processed
by a loop over ``prange`` decorated with :func:`batch_kernel`, which compiles that one loop
twice: serially, for small batches (no thread start-up cost; the single-agent
control-loop path), and multi-threaded, for large batches (Monte-Carlo simulation).

Both variants go through numba's parallel pipeline (the serial one sees ``prange`` as
``range``): on this branchy per-point code it makes even one thread 2-2.5x faster than the
plain pipeline.

A kernel may also be compiled for one dimension (:func:`specialised_kernel`): it reads the
module-global :data:`STATIC_DIMENSION` (0, "any N") and the clones for N in
:data:`SPECIALISED_DIMENSIONS` see it as that compile-time constant. Every per-point helper
reads N from a scratch array allocated by the kernel (``np.empty((rows, n))``), so with a
constant N LLVM unrolls the length-N loops and folds the strides: the 2-D closed loop runs
about 1.5x faster. Other dimensions use the general kernel.

Compiled code is cached on disk (``cache=True``), so the compile cost (seconds) is paid
once per installation and dimension, not per process.
"""

from __future__ import annotations

import types
import warnings
from collections.abc import Callable
from typing import Any

import numba

#: Dimensions with their own compiled copy of the kernels declared ``specialised``: 2-D,
#: the dimension of the paper's Monte-Carlo scenes (each copy costs ~40 s of one-time
#: compilation; other dimensions use the general kernel).
SPECIALISED_DIMENSIONS = (2,)

#: Compile-time N inside a specialised clone; 0 (read N from the arrays) everywhere else.
STATIC_DIMENSION = 0

#: Batches at least this large use the multi-threaded variant.
PARALLEL_THRESHOLD = 256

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


def _renamed(
    function: Callable[..., Any], suffix: str, dimension: int = 0, serial: bool = False
) -> Callable[..., Any]:
    # numba keys its on-disk cache by qualified name: every variant of the same source
    # needs its own name, or it would load another variant's machine code. numba freezes
    # globals at compile time, so a clone with its own globals sees its own dimension
    # (and, for the serial variant, ``prange`` as a plain ``range``).
    namespace = function.__globals__
    if dimension or serial:
        namespace = dict(namespace)
    if dimension:
        namespace["STATIC_DIMENSION"] = dimension
    if serial:
        namespace["prange"] = range
    clone = types.FunctionType(
        function.__code__,
        namespace,
        function.__name__ + suffix,
        function.__defaults__,
        function.__closure__,
    )
    clone.__qualname__ = function.__qualname__ + suffix
    clone.__module__ = function.__module__
    clone.__doc__ = function.__doc__
    return clone


def _first_serial_call(serial: Any, args: tuple[Any, ...]) -> Any:
    # compiling (or loading) a serial variant: numba warns that a parallel=True function
    # has nothing to run in parallel, which is intended here (see _compiled)
    with warnings.catch_warnings():
        warnings.filterwarnings(
            "ignore",
            message=r"\s*The keyword argument 'parallel=True' was specified but no transformation",
            category=numba.NumbaPerformanceWarning,
        )
        return serial(*args)


def _compiled(function: Callable[..., Any]) -> Any:
    # parallel=True also for the serial variant (whose loop is a plain range): numba's
    # parallel pipeline makes the branchy per-point code 2-2.5x faster even on one thread
    return numba.njit(cache=True, parallel=True, error_model="numpy")(function)


class BatchKernel:
    """A batch loop compiled serially and in parallel; call with the batch size first.

    ``dimensions``: also one copy per listed N, with ``STATIC_DIMENSION = N`` (pass
    ``dimension=N`` to the call to use it). ``serial=False``: no serial variant; every call
    runs the multi-threaded one (for callers whose own per-call overhead dwarfs the ~2 us
    thread start-up, and to halve the compile time of a large kernel). All variants are
    compiled on first use, like every numba function.
    """

    def __init__(
        self, function: Callable[..., Any], dimensions: tuple[int, ...] = (), serial: bool = True
    ) -> None:
        self.__doc__ = function.__doc__
        self.__name__ = function.__name__
        self._parallel = {
            n: _compiled(_renamed(function, f"_parallel_n{n}" if n else "_parallel", n))
            for n in (0, *dimensions)
        }
        self._serial = {
            n: _compiled(_renamed(function, f"_serial_n{n}" if n else "_serial", n, True))
            for n in ((0, *dimensions) if serial else ())
        }

    def variants(self, dimension: int = 0) -> tuple[Any, Any]:
        """The ``(serial, parallel)`` compiled functions for ``dimension`` (the general ones
        if it has no copy of its own); ``serial`` is None without a serial variant."""
        key = dimension if dimension in self._parallel else 0
        return self._serial.get(key), self._parallel[key]

    def __call__(self, count: int, *args: Any, dimension: int = 0) -> Any:
        serial, parallel = self.variants(dimension)
        if serial is not None and count < PARALLEL_THRESHOLD:
            if not serial.overloads:
                return _first_serial_call(serial, args)
            return serial(*args)
        # hand out work dynamically, a few chunks at a time: on shared (virtual) cores a
        # static split makes every step wait for the slowest thread
        with numba.parallel_chunksize(DYNAMIC_CHUNKS):
            return parallel(*args)


def batch_kernel(function: Callable[..., Any]) -> BatchKernel:
    """Decorate a loop over ``prange(points.shape[0])`` as a :class:`BatchKernel`."""
    return BatchKernel(function)


def specialised_kernel(function: Callable[..., Any]) -> BatchKernel:
    """A multi-threaded-only :class:`BatchKernel` with copies for the
    :data:`SPECIALISED_DIMENSIONS`; the function must set ``n = STATIC_DIMENSION`` when
    that is non-zero. Used by the per-step kernel of ``simulate``."""
    return BatchKernel(function, SPECIALISED_DIMENSIONS, serial=False)
