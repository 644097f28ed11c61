"""Scaling and per-task overhead of ``passive-avoid sweep`` on a local Dask cluster.

Run:  python benchmarks/bench_sweep.py [--quick] [--repeats N] [--points N]
      [--only scaling|overhead]

1. Throughput of 1 vs 2 worker processes on ``panda-push`` (CPU-bound: MuJoCo and the
   torque law, ~0.5 s per trial), on the sweep's first points (same tasks: 5 trials of
   both conditions each). Workers are warmed up (imports, compiled kernels, the MuJoCo
   model) before the clock starts; the time is from the first submission to the last task
   file written (the combined table and the report, once per sweep, are not included).
   Target: 2 workers >= 1.7x the throughput of 1.
2. Per-task overhead on a point-mass task of 1000 agent-runs (velocity-noise scene, one
   noise level, 500 epochs x 2 controllers), 1 worker: (wall time - compute time inside
   the tasks) / tasks, i.e. scheduling, serialisation, the client's writing and waiting
   that does not overlap the computation. Target: < 5 % of the task's compute time. Also
   the parts: writing one task file, a no-op task's round trip, the task's pickled size.

Prints medians of ``--repeats`` runs and the load average (the machine is shared).
"""

from __future__ import annotations

import argparse
import os
import pickle
import platform
import shutil
import sys
import tempfile
import time
import tomllib
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from passive_avoid import __version__
from passive_avoid.experiments.sweep import builtin_sweep_path, sweep_from_dict, sweep_tasks
from passive_avoid.experiments.sweep.engine import local_cluster, run_sweep
from passive_avoid.experiments.sweep.store import TaskStore
from passive_avoid.experiments.workers import cores


def _sweep(name: str, changes: dict):
    path = builtin_sweep_path(name)
    data = tomllib.loads(path.read_text())
    for key, value in changes.items():
        if key.startswith("axes."):
            index, field = key.split(".")[1:]
            data["axes"][int(index)] = {**data["axes"][int(index)], field: value}
        else:
            data[key] = value
    return sweep_from_dict(data, str(path), base_dir=path.parent)


def _warm(kind: str) -> float:
    """Import, load the compiled kernels and (Panda) build the model, in a worker."""
    started = time.perf_counter()
    from passive_avoid.experiments.scenes import load_scene, with_values

    if kind == "panda":
        from passive_avoid.experiments.panda.experiment import run_experiment

        scene = with_values(load_scene("panda"), {"experiment.duration": 2.0})
        run_experiment(trials=1, seed=0, progress=None, scene=scene)
    else:
        from passive_avoid.experiments.point_mass.runner import noise_sweep_runs

        noise_sweep_runs(with_values(load_scene("velocity_noise"), {}), 2, 0, examples=0)
    return time.perf_counter() - started


class _Run(NamedTuple):
    wall: float  # first submission -> last task file written [s]
    compute: float  # sum of the tasks' compute times [s]
    tasks: int
    load: float  # 1-minute load average at the end of the run


def _run_once(sweep, client) -> _Run:
    """One run of ``sweep`` into a fresh folder (the combined table and report excluded)."""
    out = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        run = run_sweep(sweep, out / "run", client=client, progress=False, report=False)
        assert run.computed == sweep.tasks_count and not run.failed
        store = TaskStore(out / "run", sweep)
        compute = sum(store.read(t)[1]["elapsed"] for t in sweep_tasks(sweep))
        return _Run(run.compute_wall, compute, sweep.tasks_count, os.getloadavg()[0])
    finally:
        shutil.rmtree(out, ignore_errors=True)


@contextmanager
def _clusters(counts: tuple[int, ...], kind: str) -> Iterator[dict[int, Any]]:
    """Warm local clusters of each worker count, all up at once (idle ones cost no CPU)."""
    from distributed import Client

    with ExitStack() as stack:
        clients = {}
        for workers in counts:
            cluster = stack.enter_context(local_cluster(workers, dashboard=False))
            clients[workers] = stack.enter_context(Client(cluster))
            clients[workers].run(_warm, kind)
        yield clients


def _noop(x: int) -> int:
    return x


def _overheads(repeats: int) -> list[str]:
    from distributed import Client

    sweep = _sweep(
        "quick",
        {"epochs": 500 * 12, "block": 500, "axes.0.values": [50.0], "axes.1.values": [3.0]},
    )
    tasks = sweep_tasks(sweep)
    with _clusters((1,), "point_mass") as clients:
        runs = [_run_once(sweep, clients[1]) for _ in range(repeats)]
    per_task = [(r.wall - r.compute) / r.tasks for r in runs]
    task_time = float(np.median([r.compute / r.tasks for r in runs]))
    overhead = float(np.median(per_task))
    # its parts
    from passive_avoid.experiments.sweep.tasks import run_task

    result = run_task(tasks[0])
    out = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        store = TaskStore(out / "run", sweep).open()
        writes = []
        for _ in range(20):
            started = time.perf_counter()
            store.write(tasks[0], result)
            writes.append(time.perf_counter() - started)
    finally:
        shutil.rmtree(out, ignore_errors=True)
    with local_cluster(1, dashboard=False) as cluster, Client(cluster) as client:
        client.submit(_noop, 0, pure=False).result()
        trips = []
        for i in range(50):
            started = time.perf_counter()
            client.submit(_noop, i, pure=False).result()
            trips.append(time.perf_counter() - started)
    rows = len(result.columns["point"])
    loads = ", ".join(f"{r.load:.1f}" for r in runs)
    return [
        f"point-mass task: {rows} agent-runs (500 epochs x 2 controllers, 400 steps), "
        f"{len(tasks)} tasks on 1 worker, {repeats} runs (load average {loads})",
        "",
        "| quantity | median | target |",
        "|---|---:|---|",
        f"| compute per task (inside the worker) | {1e3 * task_time:.1f} ms | - |",
        f"| overhead per task: (wall - compute) / tasks | {1e3 * overhead:.1f} ms "
        f"({100 * overhead / task_time:.1f} % of a task) | < 5 % |",
        f"| ... per run [ms] | {', '.join(f'{1e3 * o:.1f}' for o in per_task)} | - |",
        f"| ... writing one task file (Parquet, atomic rename) | "
        f"{1e3 * np.median(writes):.1f} ms | - |",
        f"| ... round trip of a no-op task (submit -> result) | "
        f"{1e3 * np.median(trips):.1f} ms | - |",
        f"| ... pickled task / result | {len(pickle.dumps(tasks[0])) / 1e3:.1f} kB / "
        f"{len(pickle.dumps(result)) / 1e3:.1f} kB | - |",
    ]


def _scaling(points: int, repeats: int) -> list[str]:
    push = [20.0, 40.0, 0.0, 10.0, 30.0, 50.0][: max(1, points // 2)]
    sweep = _sweep("panda-push", {"axes.0.values": push, "axes.1.values": [2.0, 4.0]})
    trials = sweep.tasks_count * sweep.block * len(sweep.controllers)
    runs: dict[int, list[_Run]] = {1: [], 2: []}
    with _clusters((1, 2), "panda") as clients:
        for _ in range(repeats):  # alternate, so that both see the same load
            for workers in (1, 2):
                runs[workers].append(_run_once(sweep, clients[workers]))
    lines = [
        f"panda-push, first {len(sweep.points)} points ({sweep.tasks_count} tasks of "
        f"{sweep.block} trials x {len(sweep.controllers)} conditions = {trials} trials), "
        f"{repeats} runs per worker count, alternating, warm workers",
        "",
        "| workers | wall [s] (median) | runs [s] | trials/s | speed-up | compute per trial [s] "
        "| load average after each run |",
        "|---:|---:|---|---:|---:|---:|---|",
    ]
    base = trials / float(np.median([r.wall for r in runs[1]]))
    for workers, done in runs.items():
        wall = float(np.median([r.wall for r in done]))
        per_trial = float(np.median([r.compute for r in done])) / trials
        lines.append(
            f"| {workers} | {wall:.1f} | {', '.join(f'{r.wall:.1f}' for r in done)} | "
            f"{trials / wall:.2f} | {trials / wall / base:.2f}x | {per_trial:.3f} | "
            f"{', '.join(f'{r.load:.1f}' for r in done)} |"
        )
    lines += [
        "",
        "Each alternating pair (compute per trial shows how much of a core each worker got: "
        "equal for 1 and 2 workers means two free cores):",
        "",
        "| pair | speed-up | compute per trial, 1 / 2 workers [s] | load average after |",
        "|---:|---:|---|---|",
    ]
    for k, (one, two) in enumerate(zip(runs[1], runs[2], strict=True)):
        lines.append(
            f"| {k + 1} | {one.wall / two.wall:.2f}x | {one.compute / trials:.3f} / "
            f"{two.compute / trials:.3f} | {one.load:.1f}, {two.load:.1f} |"
        )
    lines += ["", "target: 2 workers >= 1.7x the throughput of 1"]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer points and repeats")
    parser.add_argument("--repeats", type=int, default=None, help="runs per measurement")
    parser.add_argument("--points", type=int, default=None, help="panda-push points (8)")
    parser.add_argument(
        "--only", choices=("scaling", "overhead"), default=None, help="one of the two parts"
    )
    args = parser.parse_args()
    repeats = args.repeats or (1 if args.quick else 3)
    points = args.points or (4 if args.quick else 8)
    import dask
    import distributed

    print(
        f"passive-avoid {__version__}, Python {platform.python_version()}, dask "
        f"{dask.__version__}, distributed {distributed.__version__}, {platform.machine()}, "
        f"{cores()} cores, load average at start {os.getloadavg()[0]:.1f}"
    )
    print()
    if args.only != "overhead":
        for line in _scaling(points, repeats):
            print(line)
        print()
    if args.only != "scaling":
        for line in _overheads(repeats):
            print(line)
    sys.stdout.flush()


if __name__ == "__main__":
    main()
