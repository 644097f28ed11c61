"""The unit of work of a sweep: one block of epochs of one parameter point.

A task's seed is :func:`task_seed` of (base seed, point index, block index), and the
blocks are fixed by the sweep file, so a row of the results depends on neither the
scheduling nor the number of workers. Inside a task every controller sees the same
randomness (common random numbers): the point-mass runner simulates every noise level x
epoch of a controller in one batched call with the task's seed, and Panda trial ``i``
draws from ``default_rng([seed, i])`` for every condition.

:func:`run_task` runs in the workers; it needs no file system shared with the client.
"""

from __future__ import annotations

import os
import socket
import time
from typing import Any, NamedTuple

import numpy as np

from .spec import Sweep


class Task(NamedTuple):
    """What a worker needs to run one block of one point.

    Attributes:
        key: ``p<point>-b<block>``, also the name of the task's file.
        point: Index of the point (row-major over the axes, the first slowest).
        block: Index of the block of epochs.
        first_epoch: Epoch number of the block's first run.
        epochs: Runs per controller in this block.
        seed: :func:`task_seed` of (base seed, point, block).
        kind: ``"point_mass"`` or ``"panda"``.
        scene: The point's scene content (validated when the sweep was read).
        source: Name of the scene in messages.
        axes: ``(column, value)`` of the point's axis values.
        metrics: Metric columns to keep.
    """

    key: str
    point: int
    block: int
    first_epoch: int
    epochs: int
    seed: int
    kind: str
    scene: dict[str, Any]
    source: str
    axes: tuple[tuple[str, Any], ...]
    metrics: tuple[str, ...]


class TaskResult(NamedTuple):
    """Rows of one task (columns of equal length), its compute time [s] and worker."""

    columns: dict[str, np.ndarray]
    elapsed: float
    worker: str


def task_seed(base_seed: int, point: int, block: int) -> int:
    """Seed of a task: the first 32-bit word of ``SeedSequence([base, point, block])``."""
    return int(np.random.SeedSequence([base_seed, point, block]).generate_state(1)[0])


def task_key(point: int, block: int) -> str:
    return f"p{point:05d}-b{block:04d}"


def sweep_tasks(sweep: Sweep) -> list[Task]:
    """Every task of ``sweep``, point-major."""
    tasks = []
    for point, values in enumerate(sweep.points):
        axes = tuple((a.name, v) for a, v in zip(sweep.axes, values, strict=True))
        for block in sweep.blocks():
            tasks.append(
                Task(
                    key=task_key(point, block.index),
                    point=point,
                    block=block.index,
                    first_epoch=block.first,
                    epochs=block.count,
                    seed=task_seed(sweep.seed, point, block.index),
                    kind=sweep.kind,
                    scene=sweep.scenes[point],
                    source=f"{sweep.source} point {point}",
                    axes=axes,
                    metrics=sweep.metrics,
                )
            )
    return tasks


def _point_mass_rows(task: Task) -> dict[str, np.ndarray]:
    from ..point_mass.runner import noise_sweep_runs
    from ..scenes import scene_from_dict

    scene = scene_from_dict(task.scene, task.source)
    runs, _ = noise_sweep_runs(scene, task.epochs, task.seed, examples=0)
    columns = {
        "level": runs["level"].astype(np.float64),
        "controller": runs["controller"].astype(str),
        "epoch": runs["epoch"].astype(np.int64) + task.first_epoch,
    }
    return columns | {m: runs[m] for m in task.metrics}


def _panda_rows(task: Task) -> dict[str, np.ndarray]:
    from ..panda.experiment import run_experiment
    from ..scenes import scene_from_dict

    scene = scene_from_dict(task.scene, task.source)
    results = run_experiment(trials=task.epochs, seed=task.seed, progress=None, scene=scene)
    trials = results.trials
    columns = {
        "controller": np.array([t.condition for t in trials], dtype=str),
        "epoch": np.array([t.draw.index for t in trials], dtype=np.int64) + task.first_epoch,
    }
    return columns | {m: np.array([getattr(t.metrics, m) for t in trials]) for m in task.metrics}


def run_task(task: Task, topic: str | None = None) -> TaskResult:
    """Run ``task``; with ``topic``, log its start as a Dask event (to count retries)."""
    if topic is not None:
        try:
            from distributed import get_worker

            worker = get_worker()
            worker.log_event(topic, {"key": task.key, "worker": worker.address})
        except ValueError:  # not inside a worker
            pass
    started = time.perf_counter()
    rows = _panda_rows(task) if task.kind == "panda" else _point_mass_rows(task)
    count = len(rows["controller"])
    columns: dict[str, np.ndarray] = {"point": np.full(count, task.point, dtype=np.int64)}
    for name, value in task.axes:
        columns[name] = np.full(count, value)
    if "level" in rows:
        columns["level"] = rows.pop("level")
    columns["controller"] = rows.pop("controller")
    columns["epoch"] = rows.pop("epoch")
    columns["seed"] = np.full(count, task.seed, dtype=np.int64)
    columns.update(rows)
    elapsed = time.perf_counter() - started
    return TaskResult(columns, elapsed, f"{socket.gethostname()}:{os.getpid()}")
