"""Markdown tables for the reports."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any


def table_row(cells: Iterable[Any]) -> str:
    """A Markdown table row; pipes inside cells (``|n|``) are escaped, newlines folded."""
    return (
        "| "
        + " | ".join(str(cell).replace("|", "\\|").replace("\n", " ") for cell in cells)
        + " |"
    )


def markdown_table(
    header: Sequence[Any], rows: Iterable[Sequence[Any]], align: str | None = None
) -> list[str]:
    """A Markdown table as lines: ``header``, a rule, one line per row.

    ``align`` has one character per column: ``l`` (left, the default) or ``r`` (right,
    for numbers).
    """
    align = align or "l" * len(header)
    if len(align) != len(header):
        raise ValueError(f"align: expected {len(header)} characters, got {align!r}")
    rows = [list(row) for row in rows]
    for row in rows:
        if len(row) != len(header):
            raise ValueError(f"rows: expected {len(header)} cells, got {len(row)}: {row}")
    rule = "|" + "|".join("---:" if a == "r" else "---" for a in align) + "|"
    return [table_row(header), rule, *(table_row(row) for row in rows)]
