"""The moving-obstacle study's part of a report: its claims (a section of origin
``BEYOND``), its tables and figures, its data file and its record in ``summary.json``.

:func:`study_report` runs nothing: it turns a :class:`~.study.MovingResult` into a
:class:`MovingSection`; :func:`add_to_report` adds that to a report assembled by
:func:`~..point_mass.report.build_report` (``reproduce`` passes the claims and the section
to it and adds the scene's parameters and record here).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ...analysis import desired_speed_bound
from ..point_mass.report import parameters_section
from ..reporting.report import Report, Section
from ..reporting.tables import markdown_table
from ..reporting.verdicts import ClaimSection
from .claims import moving_claims
from .figures import study_figures
from .study import RUN_COLUMNS, MovingResult
from .summary import SpeedSummary, batch_summary, main_summaries, own_values, series

TITLE = "Moving obstacles (beyond the paper)"


class MovingSection(NamedTuple):
    """The study's contributions to a report.

    Attributes:
        claims: Its claim section (origin ``BEYOND``).
        section: Its tables and figures.
        parameters: Its scene's parameters.
        record: Its entry of ``summary.json`` (``moving_obstacles``).
        data: The CSV it wrote.
        figures: The figures it wrote (PNG and SVG).
    """

    claims: ClaimSection
    section: Section
    parameters: Section
    record: dict[str, Any]
    data: Path
    figures: list[Path]


def _rate(r: SpeedSummary) -> str:
    return (
        f"{r.collisions}/{r.n} ({100 * r.rate:.1f} %, {100 * r.rate_ci.low:.1f}-"
        f"{100 * r.rate_ci.high:.1f})"
    )


def _distance(r: SpeedSummary) -> str:
    return f"{r.mean_distance:+.3f} [{r.distance_ci.low:+.3f}, {r.distance_ci.high:+.3f}]"


def _name(controller: str) -> str:
    return controller.replace("_", "-")


def collision_table(result: MovingResult, level: float) -> list[str]:
    """Collision rate and mean minimum distance per speed at one noise level."""
    header = ["obstacle speed [m/s]"]
    for c in result.controllers:
        header += [f"{_name(c)}: collisions (Wilson 95 %)", f"{_name(c)}: mean min distance [m]"]
    rows = []
    for speed in result.spec.speeds:
        row = [f"{speed:g}"]
        for c in result.controllers:
            r = batch_summary(result, controller=c, level=level, speed=speed)
            row += [_rate(r), _distance(r)]
        rows.append(row)
    return markdown_table(header, rows, "r" + "lr" * len(result.controllers))


def _cap(result: MovingResult) -> float | None:
    cap = result.scene.dynamics.table.data.get("max_speed")
    return None if cap is None else float(cap)


def guarantee_table(result: MovingResult) -> list[str]:
    """Per speed, without noise: the largest ``|f|`` against the bounds, the agent's
    largest speed, the injected energy, the share of injecting steps, the energy balance."""
    cap = _cap(result)
    header = ["obstacle speed [m/s]"]
    header += [f"{_name(c)}: largest |f| [m/s]" for c in result.controllers]
    if cap is not None:
        header += ["bound 2 (cap + V) + V [m/s]"]
    header += [f"{_name(c)}: largest speed [m/s]" for c in result.controllers]
    header += [f"{_name(c)}: injected energy per run [J]" for c in result.controllers]
    header += [f"{_name(c)}: injecting steps" for c in result.controllers]
    header += ["energy balance: largest relative error"]
    rows = []
    for speed in result.spec.speeds:
        summaries = [
            batch_summary(result, controller=c, level=0.0, speed=speed) for c in result.controllers
        ]
        rows_at = result.batch(part="main", level=0.0, speed=speed)
        balance = rows_at["energy_balance_error"].astype(float)
        worst = float(np.nanmax(balance)) if np.any(np.isfinite(balance)) else math.nan
        row = [f"{speed:g}", *(f"{r.max_desired_speed:.2f}" for r in summaries)]
        if cap is not None:
            row.append(f"{desired_speed_bound(cap, speed):.2f}")
        row += [f"{r.max_speed:.2f}" for r in summaries]
        row += [
            f"{r.injected_energy:.2f} [{r.energy_ci.low:.2f}, {r.energy_ci.high:.2f}]"
            for r in summaries
        ]
        row += [f"{100 * r.injecting_share:.0f} %" for r in summaries]
        row.append(f"{worst:.1e}")
        rows.append(row)
    return markdown_table(header, rows, "r" * len(header))


def analysis_table(result: MovingResult) -> list[str]:
    """Collision rates per speed for every ``Gamma_crit`` and ``R0`` of the sweep."""
    columns: list[tuple[str, list[SpeedSummary]]] = []
    for c in result.obstacle_aware:
        _, r0 = own_values(result, c)
        for value in sorted(result.spec.gamma_criticals):
            label = f"{_name(c)} Gamma_crit {value:g} (activation {r0 * (value - 1):g} m)"
            columns.append((label, series(result, c, gamma_critical=value)))
    for c in result.controllers:
        for value in sorted(result.spec.distance_scalings):
            columns.append(
                (f"{_name(c)} R0 {value:g} m", series(result, c, distance_scaling=value))
            )
    header = ["obstacle speed [m/s]", *(label for label, _ in columns)]
    rows = []
    for i, speed in enumerate(result.spec.speeds):
        rows.append([f"{speed:g}", *(_rate(values[i]) for _, values in columns)])
    return markdown_table(header, rows, "r" + "l" * len(columns))


def write_study_data(result: MovingResult, out: Path) -> Path:
    """``out/data/moving_obstacles.csv``: one row per run (:data:`~.study.RUN_COLUMNS`)."""
    (out / "data").mkdir(parents=True, exist_ok=True)
    missing = [c for c in RUN_COLUMNS if c not in result.runs.names]
    if missing:  # pragma: no cover - the study always writes them
        raise RuntimeError(f"runs of the moving-obstacle study lack columns {missing}")
    path = out / "data" / f"{result.scene.name}.csv"
    result.runs.to_csv(path)
    return path


def _design(result: MovingResult) -> list[str]:
    scene, spec = result.scene, result.spec
    start = scene.start.positions[0]
    spread = " x ".join(f"{2 * s:g}" for s in spec.start_spread)
    speeds = ", ".join(f"{s:g}" for s in spec.speeds)
    levels = " and ".join(f"{v:g}" for v in result.levels)
    return [
        scene.description,
        "",
        f"Obstacle speeds {speeds} m/s; velocity noise {levels} m/s (std per step, added to "
        f"the true velocity after the force, as in the paper's velocity-noise scene); "
        f"{result.epochs} runs per point from starts uniform in a {spread} m box about "
        f"{tuple(start)}; seed {result.seed}. Every controller, speed and parameter sees "
        "the same starts and the same noise sequences, so the differences are paired run "
        "by run. Collisions: the minimum signed distance to the margin-inflated discs "
        "negative. The analysis runs the noisy level with Gamma_crit "
        f"{', '.join(f'{g:g}' for g in spec.gamma_criticals)} and R0 "
        f"{', '.join(f'{r:g}' for r in spec.distance_scalings)} m (the scene's own values "
        f"are those of the main runs). Wall time "
        f"{result.elapsed:.1f} s. docs/moving_obstacles.md explains the readings and the "
        "rule of thumb.",
        "",
    ]


def _figure_lines(figures: Sequence[Path]) -> list[str]:
    return [f"![{p.stem}](figures/{p.name})" for p in figures if p.suffix == ".png"]


def study_section(result: MovingResult, figures: Sequence[Path]) -> Section:
    """The study's tables and figures."""
    lines = _design(result)
    for level in result.levels:
        noise = "without noise" if level == 0 else f"velocity noise {level:g} m/s"
        lines += [f"### Collisions, {noise}", "", *collision_table(result, level), ""]
    lines += [
        "### What the guarantees need (runs without noise)",
        "",
        "The avoidance modulates the velocity relative to each obstacle and adds the "
        "obstacle's velocity back, so `|f|` grows with the obstacles' speed V (the bound "
        "column: `2 (|f_b| + V) / min(r . n) + V` at the base field's cap, `r . n = 1` for "
        "discs); the injected energy is `sum dt max(0, xdot . F)` of the control force "
        "(world frame); the energy balance is `W_{t+1} - W_t = dt v.F + dt^2 |F|^2 / 2m`.",
        "",
        *guarantee_table(result),
        "",
        f"### Gamma_crit and R0 (velocity noise {result.noisy_level:g} m/s)",
        "",
        *analysis_table(result),
        "",
        *_figure_lines(figures),
    ]
    return Section(TITLE, lines)


def study_record(result: MovingResult, section: ClaimSection) -> dict[str, Any]:
    """The study's entry of ``summary.json``."""
    analysis = {}
    for c in result.obstacle_aware:
        for value in result.spec.gamma_criticals:
            analysis[f"{c}/gamma_critical={value:g}"] = [
                s._asdict() for s in series(result, c, gamma_critical=value)
            ]
    for c in result.controllers:
        for value in result.spec.distance_scalings:
            analysis[f"{c}/distance_scaling={value:g}"] = [
                s._asdict() for s in series(result, c, distance_scaling=value)
            ]
    return {
        "source": result.scene.source,
        "epochs": result.epochs,
        "seed": result.seed,
        "elapsed_s": result.elapsed,
        "spec": result.spec._asdict(),
        "start_box": {
            "center": list(result.scene.start.positions[0]),
            "half_widths": list(result.spec.start_spread),
        },
        "summaries": [s._asdict() for s in main_summaries(result)],
        "analysis": analysis,
        "claims": section.counts._asdict(),
        "parameters": result.scene.to_dict(),
    }


def study_report(result: MovingResult, out: Path) -> MovingSection:
    """Write the study's data and figures into ``out`` and assemble its report parts."""
    data = write_study_data(result, out)
    figures = study_figures(result, out / "figures")
    claims = moving_claims(result)
    return MovingSection(
        claims,
        study_section(result, figures),
        parameters_section(result.scene),
        study_record(result, claims),
        data,
        figures,
    )


def add_to_report(report: Report, study: MovingSection, *, alone: bool) -> Report:
    """``report`` with the study's parameters and record (its claims and section are
    passed to ``build_report``); ``alone``: the run had nothing else (the title then
    names the study)."""
    title = study.claims.title.capitalize() + " (beyond the paper)" if alone else report.title
    record = {**report.record, "moving_obstacles": study.record}
    return report._replace(
        title=title, parameters=[*report.parameters, study.parameters], record=record
    )


__all__ = [
    "TITLE",
    "MovingSection",
    "add_to_report",
    "analysis_table",
    "collision_table",
    "guarantee_table",
    "study_report",
    "study_section",
    "write_study_data",
]
