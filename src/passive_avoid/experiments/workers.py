"""Worker processes and progress bars of the long runs (the Panda experiments, sweeps, the
point-mass studies).

* :func:`cores`: the CPU cores this process may use;
* :func:`worker_count`: a ``--workers`` value checked, ``None`` read as one per core;
* :func:`worker_pool`: a pool of spawned worker processes (MuJoCo and OpenMP do not
  survive a fork);
* :func:`progress_bar`: the tqdm bar on stderr every long command shows.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from ..exceptions import InvalidParameterError


def cores() -> int:
    """CPU cores this process may use (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def worker_count(workers: int | None) -> int:
    """``workers`` checked (a positive integer), ``None`` read as one per core."""
    count = cores() if workers is None else workers
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise InvalidParameterError(f"workers: expected a positive integer, got {workers!r}")
    return count


def worker_pool(workers: int | None) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes (``None``: one per core); the caller closes
    it."""
    return ProcessPoolExecutor(
        max_workers=worker_count(workers), mp_context=multiprocessing.get_context("spawn")
    )


def progress_bar(total: int, description: str, unit: str, initial: int = 0) -> Any:
    """A tqdm bar on stderr (needs tqdm, a dependency of the experiments)."""
    from tqdm import tqdm

    return tqdm(
        total=total,
        initial=initial,
        desc=f"{description:<16}",
        unit=unit,
        mininterval=0.5,
        file=sys.stderr,
        leave=True,
        dynamic_ncols=True,
    )
