"""A column table of runs (one row per simulated run), written as CSV."""

from __future__ import annotations

import csv
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np


class RunTable:
    """Columns of equal length; one row per run."""

    def __init__(self, columns: dict[str, Sequence[Any] | np.ndarray]):
        self.columns = {name: np.asarray(values) for name, values in columns.items()}
        lengths = {len(v) for v in self.columns.values()}
        if len(lengths) > 1:
            raise ValueError(f"columns: unequal lengths {lengths}")

    def __len__(self) -> int:
        return len(next(iter(self.columns.values()))) if self.columns else 0

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    @property
    def names(self) -> list[str]:
        return list(self.columns)

    def where(self, **conditions: Any) -> np.ndarray:
        """Boolean mask of the rows whose columns equal the given values."""
        mask = np.ones(len(self), dtype=bool)
        for name, value in conditions.items():
            mask &= self.columns[name] == value
        return mask

    @staticmethod
    def concat(tables: Iterable[RunTable]) -> RunTable:
        tables = [t for t in tables if len(t)]
        if not tables:
            return RunTable({})
        names = tables[0].names
        return RunTable({n: np.concatenate([t.columns[n] for t in tables]) for n in names})

    def rows(self) -> list[dict[str, Any]]:
        return [
            {name: _plain(values[i]) for name, values in self.columns.items()}
            for i in range(len(self))
        ]

    def to_csv(self, path: str | Path) -> None:
        with open(path, "w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(self.names)
            for i in range(len(self)):
                writer.writerow([_format(self.columns[n][i]) for n in self.names])


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def _format(value: Any) -> str:
    value = _plain(value)
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)
