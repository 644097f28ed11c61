"""The sweep's output folder: one Parquet file per finished task, and the combined table.

``DIR/sweep.json`` records the sweep's definition and fingerprint; ``DIR/tasks/<key>.parquet``
holds the rows of one task (its seed, compute time and worker in the file's metadata).
Every file is written to a temporary name and renamed, so a run killed at any moment
leaves only complete files, and a re-run computes only the tasks without one. A folder
that holds another sweep (another fingerprint: other values, scene, seeds or package
version) is refused rather than mixed.

``DIR/results.parquet`` and ``DIR/results.csv`` are the rows of every task sorted by
(point, level, controller, epoch): they depend only on the task files, so a resumed run
writes the same bytes as a clean one.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from ... import __version__
from ..reporting.runs import RunTable
from .spec import Sweep, SweepError
from .tasks import Task, TaskResult

#: Key of the task record in a task file's Parquet metadata.
_META = b"passive_avoid.sweep"


def atomic_write(path: Path, write) -> None:
    """``write(temporary_path)``, then rename it to ``path`` (same folder)."""
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(handle)
    try:
        write(Path(temporary))
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


def write_table(path: Path, columns: dict[str, np.ndarray], metadata: dict | None = None) -> None:
    """Columns as one Parquet file (atomically); ``metadata`` as JSON in its schema."""
    table = pa.table({name: pa.array(values) for name, values in columns.items()})
    if metadata is not None:
        table = table.replace_schema_metadata({_META: json.dumps(metadata).encode()})
    atomic_write(path, lambda temporary: pq.write_table(table, temporary))


def read_table(path: Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Columns (NumPy; strings as ``str`` arrays) and metadata of a Parquet file."""
    table = pq.read_table(path)
    columns = {}
    for name in table.column_names:
        values = table.column(name).to_numpy(zero_copy_only=False)
        columns[name] = values.astype(str) if values.dtype == object else values
    meta = (table.schema.metadata or {}).get(_META)
    return columns, json.loads(meta) if meta else {}


class TaskStore:
    """The output folder of one sweep (see the module docstring)."""

    def __init__(self, out: Path, sweep: Sweep) -> None:
        self.out = Path(out)
        self.sweep = sweep
        self.tasks_dir = self.out / "tasks"
        self.fingerprint = sweep.fingerprint

    def open(self) -> TaskStore:
        """Create the folder or check that it holds this sweep; drop stale temporaries."""
        manifest = self.out / "sweep.json"
        if manifest.exists():
            try:
                recorded = json.loads(manifest.read_text(encoding="utf-8"))
            except (OSError, json.JSONDecodeError) as error:
                raise SweepError(f"--out: {manifest} is not a sweep record ({error})") from error
            if recorded.get("fingerprint") != self.fingerprint:
                raise SweepError(
                    f"--out: {self.out} holds the results of another sweep "
                    f"({recorded.get('name')!r}, other values, scene, seeds or version "
                    f"{recorded.get('version')}); choose another --out or delete it"
                )
        elif self.out.exists() and any(self.out.iterdir()):
            raise SweepError(
                f"--out: {self.out} exists and is not a sweep folder (no sweep.json); "
                "choose an empty or new folder"
            )
        self.tasks_dir.mkdir(parents=True, exist_ok=True)
        for stale in self.tasks_dir.glob(".*.tmp"):
            stale.unlink(missing_ok=True)
        if not manifest.exists():
            record = {
                "name": self.sweep.name,
                "source": self.sweep.source,
                "fingerprint": self.fingerprint,
                "version": __version__,
                "tasks": self.sweep.tasks_count,
                "definition": self.sweep.definition(),
            }
            text = json.dumps(record, indent=1, default=repr)
            atomic_write(manifest, lambda path: path.write_text(text, encoding="utf-8"))
        return self

    def path(self, task: Task) -> Path:
        return self.tasks_dir / f"{task.key}.parquet"

    def finished(self, tasks: Iterable[Task]) -> list[Task]:
        """The tasks that have a file."""
        return [t for t in tasks if self.path(t).exists()]

    def write(self, task: Task, result: TaskResult) -> Path:
        """Write one finished task."""
        path = self.path(task)
        metadata = {
            "fingerprint": self.fingerprint,
            "key": task.key,
            "point": task.point,
            "block": task.block,
            "first_epoch": task.first_epoch,
            "epochs": task.epochs,
            "seed": task.seed,
            "elapsed": result.elapsed,
            "worker": result.worker,
            "version": __version__,
        }
        write_table(path, result.columns, metadata)
        return path

    def read(self, task: Task) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Rows and record of one task's file (checked against the task)."""
        path = self.path(task)
        columns, meta = read_table(path)
        if meta.get("fingerprint") != self.fingerprint or meta.get("key") != task.key:
            raise SweepError(f"{path}: not a file of this sweep's task {task.key}; delete it")
        return columns, meta

    def combine(self, tasks: list[Task]) -> tuple[RunTable, list[dict[str, Any]]]:
        """Rows of every task, sorted by (point, level, controller, epoch), and the tasks'
        records (compute time, worker)."""
        parts, records = [], []
        for task in tasks:
            columns, meta = self.read(task)
            parts.append(RunTable(columns))
            records.append(meta)
        table = RunTable.concat(parts)
        order = {name: i for i, name in enumerate(self.sweep.controllers)}
        controller = np.array([order[c] for c in table["controller"]])
        keys = [table["epoch"], controller]
        if "level" in table.names:
            keys.append(table["level"])
        keys.append(table["point"])
        rows = np.lexsort(keys)
        return RunTable({n: table[n][rows] for n in table.names}), records

    def write_results(self, table: RunTable) -> tuple[Path, Path]:
        """``results.parquet`` and ``results.csv`` (atomically)."""
        parquet, csv = self.out / "results.parquet", self.out / "results.csv"
        write_table(parquet, table.columns)
        atomic_write(csv, table.to_csv)
        return parquet, csv
