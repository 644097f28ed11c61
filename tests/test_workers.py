"""Worker counts and pools of the long runs (experiments/workers.py)."""

from __future__ import annotations

import os

import pytest

from passive_avoid.exceptions import InvalidParameterError
from passive_avoid.experiments.workers import cores, progress_bar, worker_count, worker_pool


def test_cores_are_those_this_process_may_use():
    assert 1 <= cores() <= (os.cpu_count() or 1)
    if hasattr(os, "sched_getaffinity"):
        assert cores() == len(os.sched_getaffinity(0))


def test_worker_count_reads_none_as_one_per_core_and_names_bad_values():
    assert worker_count(None) == cores() and worker_count(3) == 3
    for bad in (0, -2, 1.5, True, "2"):
        with pytest.raises(InvalidParameterError, match="workers"):
            worker_count(bad)


def test_worker_pool_runs_tasks_in_spawned_processes():
    with worker_pool(1) as pool:
        assert pool.submit(os.getpid).result() != os.getpid()


def test_progress_bar_counts_on_stderr(capsys):
    with progress_bar(4, "steps", "step", initial=1) as bar:
        bar.update(3)
        assert bar.n == 4 and bar.total == 4
    assert "steps" in capsys.readouterr().err
