"""The report writer shared by every study: ``report.md`` and ``summary.json``.

A :class:`Report` is assembled by the command that ran the studies: a title, provenance
lines (versions, command, seed), claim sections (the paper's, and any number of sections
beyond the paper, each counted on its own), sensitivity tables, the studies' own sections
and their parameters. :func:`write_report` renders it and writes the JSON record next to
it, with every claim's verdict and interval.
"""

from __future__ import annotations

import json
import math
import platform
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ... import __version__
from .tables import markdown_table
from .verdicts import PAPER, Claim, ClaimSection, Verdict, count_verdicts


class Section(NamedTuple):
    """A part of the report: a heading (level 2) and Markdown lines."""

    title: str
    lines: list[str]


class Report(NamedTuple):
    """Everything :func:`write_report` writes.

    Attributes:
        title: The report's title (``passive-avoid: <title>``).
        provenance: Bullet lines under the title (command, seed, sizes, sources).
        claims: Claim sections, the paper's first.
        sensitivity: Markdown of the sensitivity tables (empty if none were run).
        readings: Bullet texts: readings of the paper that change numbers here.
        sections: The studies' sections, in order.
        parameters: One section per scene: its parameters as TOML.
        record: Extra entries of ``summary.json`` (runs, statistics, parameters).
    """

    title: str
    provenance: list[str]
    claims: list[ClaimSection]
    sensitivity: list[str]
    readings: list[str]
    sections: list[Section]
    parameters: list[Section]
    record: dict[str, Any]


def now() -> str:
    return datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")


def provenance(command: str, generated: str) -> list[str]:
    """The first provenance lines: versions, platform, time, command."""
    return [
        f"passive-avoid {__version__}, NumPy {np.__version__}, Python "
        f"{platform.python_version()}, {platform.machine()}; generated {generated}",
        f"command: `{command}`" if command else "called from Python",
    ]


VERDICT_MARK = {
    Verdict.HOLDS: "holds",
    Verdict.FAILS: "**fails**",
    Verdict.INCONCLUSIVE: "*inconclusive*",
}


def claim_table(claims: Sequence[Claim]) -> list[str]:
    """The claim table: sentence, criterion, measurement, verdict, dependence and notes."""
    rows = []
    for c in claims:
        notes = [f"**depends on {d}**" for d in c.depends_on]
        if c.note:
            notes.append(c.note)
        rows.append(
            [
                c.experiment,
                f"“{c.quote}” ({c.source})",
                c.criterion,
                c.measured,
                VERDICT_MARK[c.verdict],
                "; ".join(notes),
            ]
        )
    header = ["experiment", "the claim", "criterion", "we measure", "verdict", "notes"]
    return markdown_table(header, rows)


def counts_line(claims: Sequence[Claim]) -> str:
    counts = count_verdicts(claims)
    depends = sum(bool(c.depends_on) for c in claims)
    text = (
        f"**{counts.holds} hold, {counts.fails} fail, {counts.inconclusive} inconclusive** "
        f"(of {counts.total})"
    )
    return text + (
        f"; {depends} depend on a choice of reading (see the sensitivity tables)."
        if depends
        else "."
    )


def _section_lines(section: ClaimSection) -> list[str]:
    heading = section.title if section.origin == PAPER else f"Beyond the paper: {section.title}"
    lines = [f"## {heading}", ""]
    if section.intro:
        lines += [section.intro, ""]
    if not section.claims:
        return [*lines, "(no claims were evaluated)", ""]
    lines += [*claim_table(section.claims), "", counts_line(section.claims), ""]
    fails = [c for c in section.claims if c.verdict is Verdict.FAILS]
    open_ = [c for c in section.claims if c.verdict is Verdict.INCONCLUSIVE]
    shaky = [c for c in section.claims if c.verdict is Verdict.HOLDS and c.depends_on]
    where = "the paper does" if section.origin == PAPER else "these claims do"
    lines += [f"### Where {where} not hold", ""]
    lines += [_bullet(c) for c in fails] or ["- Every claim that was decided holds."]
    lines += ["", "### Holds only under some readings", ""]
    lines += [_bullet(c) + f" It fails under: {'; '.join(c.depends_on)}." for c in shaky] or [
        "- No claim that holds fails under another reading."
    ]
    lines += ["", "### Not decided by this run", ""]
    lines += [_bullet(c) for c in open_] or [
        "- Every claim is decided (holds or fails) at this size of the run."
    ]
    return [*lines, ""]


def _bullet(c: Claim) -> str:
    source = "" if c.source.startswith("paper") else f" ({c.source})"
    return f"- **{c.experiment}**{source}: “{c.quote}” We measure {c.measured}."


def render(report: Report) -> str:
    """The Markdown text of ``report``."""
    lines = [f"# passive-avoid: {report.title}", ""]
    lines += [f"- {line}" for line in report.provenance] + [""]
    for section in report.claims:
        lines += _section_lines(section)
    if report.sensitivity:
        lines += ["## Sensitivity: the choices that decide verdicts", "", *report.sensitivity]
    if report.readings:
        lines += ["## Where our readings of the paper change numbers", ""]
        lines += [f"- {text}" for text in report.readings] + [""]
    for section in report.sections:
        lines += [f"## {section.title}", "", *section.lines, ""]
    if report.parameters:
        lines += ["## Parameters", ""]
        for section in report.parameters:
            lines += [f"### {section.title}", "", *section.lines, ""]
    return "\n".join(lines).rstrip() + "\n"


def jsonable(record: Any) -> Any:
    """``record`` with NumPy values, NamedTuples and non-finite floats made JSON-safe."""
    if isinstance(record, dict):
        return {str(k): jsonable(v) for k, v in record.items()}
    if isinstance(record, np.ndarray):
        return jsonable(record.tolist())
    if isinstance(record, list | tuple):
        if hasattr(record, "_asdict"):
            return jsonable(record._asdict())
        return [jsonable(v) for v in record]
    if isinstance(record, Path):
        return str(record)
    if isinstance(record, Verdict):
        return str(record)
    if isinstance(record, np.generic):
        record = record.item()
    if isinstance(record, float) and not math.isfinite(record):
        return None if math.isnan(record) else ("inf" if record > 0 else "-inf")
    return record


def write_report(report: Report, out: Path) -> Path:
    """Write ``out/report.md`` and ``out/summary.json``; return the report's path."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "report.md"
    path.write_text(render(report), encoding="utf-8")
    summary = {
        "version": __version__,
        "title": report.title,
        "provenance": report.provenance,
        "claim_sections": {s.key: s.record() for s in report.claims},
        **report.record,
    }
    (out / "summary.json").write_text(
        json.dumps(jsonable(summary), indent=2) + "\n", encoding="utf-8"
    )
    return path
