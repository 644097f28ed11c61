"""Run a sweep on Dask (``dask.distributed``): a local cluster of worker processes, or an
existing scheduler.

The client submits the tasks without a file yet, writes each one's rows as it finishes
(:class:`~.store.TaskStore`) and counts done, failed and retried tasks. A worker that dies
mid-task has the task rescheduled by Dask (``distributed.scheduler.allowed-failures``
times); an exception in a task is retried ``retries`` times. Each task logs its start as a
Dask event, so a task started more than once counts as retried. When every task has a
file, the rows are combined into ``results.parquet`` / ``results.csv`` and the report is
written.
"""

from __future__ import annotations

import sys
import threading
import time
import uuid
from collections import Counter
from contextlib import ExitStack
from pathlib import Path
from typing import Any, NamedTuple

from ...exceptions import InvalidParameterError
from ..reporting.runs import RunTable
from ..workers import cores, progress_bar
from . import require_dask
from .spec import Sweep
from .store import TaskStore
from .tasks import Task, run_task, sweep_tasks

#: Retries of a task that raised (a worker's death is governed by Dask's allowed-failures).
RETRIES = 1


class SweepRun(NamedTuple):
    """What :func:`run_sweep` did.

    Attributes:
        sweep: The sweep.
        out: Output folder.
        tasks: Tasks of the sweep.
        skipped: Tasks that had a file already (a resumed run).
        computed: Tasks computed by this run.
        failed: ``(task key, error)`` of the tasks that failed after their retries.
        retried: Task starts beyond the first (worker deaths and retries).
        elapsed: Wall time of this run [s].
        compute_wall: Of it, from the first submission to the last task written [s].
        workers: Workers of the cluster (0 if none was needed).
        dashboard: Link to the Dask dashboard, or ``None``.
        results: The combined table (``None`` if tasks are missing).
        files: Written outputs by kind.
    """

    sweep: Sweep
    out: Path
    tasks: int
    skipped: int
    computed: int
    failed: list[tuple[str, str]]
    retried: int
    elapsed: float
    compute_wall: float
    workers: int
    dashboard: str | None
    results: RunTable | None
    files: dict[str, Path]


def local_cluster(workers: int, *, dashboard: bool = True) -> Any:
    """A :class:`distributed.LocalCluster` of ``workers`` processes, one thread each.

    Each worker's compiled kernels use ``cores() // workers`` threads (at least one), so
    the workers do not oversubscribe the cores; the results do not depend on it. The
    dashboard listens on port 8787, or on a free port if that one is taken.
    """
    import logging
    import warnings

    from distributed import LocalCluster

    threads = max(1, cores() // workers)
    with warnings.catch_warnings():  # port 8787 taken: another port, printed as the link
        warnings.filterwarnings("ignore", message="Port 8787 is already in use")
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":8787" if dashboard else None,
            silence_logs=logging.ERROR,
            env={"OMP_NUM_THREADS": str(threads)},  # the compiled core's OpenMP batches,
        )


def connect(scheduler: str, timeout: float = 10.0) -> Any:
    """A client of the running scheduler at ``scheduler`` (``tcp://HOST:PORT``)."""
    from distributed import Client

    if "://" not in scheduler:
        raise InvalidParameterError(f"--scheduler: expected tcp://HOST:PORT, got {scheduler!r}")
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError) as error:
        raise InvalidParameterError(
            f"--scheduler: cannot connect to {scheduler} ({error})"
        ) from error


def dashboard_link(client: Any) -> str | None:
    """The dashboard's URL if the scheduler runs one (it needs ``bokeh``)."""
    try:
        services = client.scheduler_info().get("services", {})
    except Exception:  # pragma: no cover - a scheduler that does not answer
        return None
    return client.dashboard_link if "dashboard" in services else None


class _Bar:
    """A tqdm bar of tasks with done / failed / retried, or nothing."""

    def __init__(self, total: int, initial: int, description: str, enabled: bool) -> None:
        self.bar = None
        if enabled:
            self.bar = progress_bar(total, description, "task", initial)

    def update(self, done: int, failed: int, retried: int, step: int = 1) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"done {done}, failed {failed}, retried {retried}", False)
            self.bar.update(step)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _say(message: str, enabled: bool) -> None:
    if enabled:
        print(message, file=sys.stderr)


def run_sweep(
    sweep: Sweep,
    out: Path | str,
    *,
    client: Any = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    report: bool = True,
    retries: int = RETRIES,
    command: str = "",
) -> SweepRun:
    """Run the tasks of ``sweep`` that have no file in ``out``, then combine and report.

    Args:
        sweep: A sweep from :func:`~.spec.load_sweep`.
        out: Output folder (created; resumed if it holds this sweep).
        client: A ``distributed.Client`` to use (not closed). Otherwise one is made, if
            any task is missing: connected to ``scheduler``, or to a new
            :func:`local_cluster` of ``workers`` processes (default: one per core).
        progress: Progress bar and messages on stderr.
        report: Write ``report.md`` and the figures (needs matplotlib).
        retries: Retries of a task that raised.
        command: The command line, quoted in the report.
    """
    started = time.perf_counter()
    out = Path(out)
    store = TaskStore(out, sweep).open()
    tasks = sweep_tasks(sweep)
    finished = {t.key for t in store.finished(tasks)}
    todo = [t for t in tasks if t.key not in finished]
    failed: list[tuple[str, str]] = []
    retried, used_workers, dashboard, compute_wall = 0, 0, None, 0.0
    if todo:
        require_dask()
        with ExitStack() as owned:  # what this call starts, it closes
            if client is None and scheduler is not None:
                client = owned.enter_context(connect(scheduler))
            elif client is None:
                from distributed import Client

                cluster = owned.enter_context(local_cluster(workers or cores()))
                client = owned.enter_context(Client(cluster))
            used_workers = len(client.scheduler_info()["workers"])
            dashboard = dashboard_link(client)
            _say(
                f"sweep {sweep.name}: {len(tasks)} tasks, {len(finished)} already in {out}, "
                f"{len(todo)} to run on {used_workers} workers"
                + (f"; dashboard {dashboard}" if dashboard else ""),
                progress,
            )
            submitted = time.perf_counter()
            failed, retried = _compute(client, store, todo, len(tasks), retries, progress)
            compute_wall = time.perf_counter() - submitted
    else:
        _say(f"sweep {sweep.name}: all {len(tasks)} tasks already in {out}", progress)
    files: dict[str, Path] = {}
    results = None
    if not failed:
        results, records = store.combine(tasks)
        files["parquet"], files["csv"] = store.write_results(results)
        if report:
            from .report import write_report

            files.update(
                write_report(
                    sweep,
                    results,
                    records,
                    out,
                    command=command,
                    elapsed=time.perf_counter() - started,
                    workers=used_workers,
                )
            )
    return SweepRun(
        sweep, out, len(tasks), len(finished), len(todo) - len(failed), failed, retried,
        time.perf_counter() - started, compute_wall, used_workers, dashboard, results, files,
    )  # fmt: skip


def _compute(
    client: Any, store: TaskStore, todo: list[Task], total: int, retries: int, progress: bool
) -> tuple[list[tuple[str, str]], int]:
    """Submit ``todo``, write each result as it arrives; return failures and retries."""
    from distributed import as_completed

    run = uuid.uuid4().hex[:12]
    topic = f"passive-avoid-sweep-{run}"
    starts: Counter[str] = Counter()  # updated by the client's event-loop thread
    lock = threading.Lock()

    def started(event: tuple) -> None:
        with lock:
            starts.update([event[1]["key"]])

    def retried() -> int:
        with lock:
            return sum(n - 1 for n in starts.values())

    client.subscribe_topic(topic, started)
    bar = _Bar(total, total - len(todo), store.sweep.name, progress)
    failed: list[tuple[str, str]] = []
    done = 0
    futures = {
        client.submit(
            run_task, task, topic, key=f"sweep-{run}-{task.key}", retries=retries, pure=False
        ): task
        for task in todo
    }
    try:
        for future in as_completed(futures):
            task = futures[future]
            try:
                result = future.result()
            except Exception as error:  # the task failed after its retries
                lines = str(error).strip().splitlines()
                failed.append((task.key, f"{type(error).__name__}: {lines[0] if lines else ''}"))
            else:
                store.write(task, result)
                done += 1
            future.release()
            bar.update(done, len(failed), retried())
    finally:
        bar.close()
        for future in futures:
            future.release()
        try:
            client.unsubscribe_topic(topic)
        except Exception:  # pragma: no cover - the connection is gone
            pass
    return failed, retried()
