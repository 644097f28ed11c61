"""Write the reproduction outputs: ``report.md``, ``summary.json``, ``data/*.csv``."""

from __future__ import annotations

import json
import math
import platform
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from ... import __version__
from ..claims import SEED_DEPENDENT, Claim, check_claims
from ..point_mass.runner import RUN_COLUMNS, SceneResult

#: Columns of ``data/<scene>.csv`` by experiment kind (documented in docs/results.md).
CSV_COLUMNS = {kind: list(columns) for kind, columns in RUN_COLUMNS.items()}

READINGS_THAT_CHANGE_NUMBERS = [
    "**w_p (narrow-passage weight).** The paper's printed `w_p = min(1, |n|^2 + dGamma^2)` "
    "makes `D_f = s_o I` everywhere (the authors' code behaves so); we use "
    "`w_p = dGamma^2 (1 - |n|^2)`, which keeps the compliant damping `s_c` across the "
    "motion away from narrow passages. Our obstacle-aware controller is therefore more "
    "compliant than the authors', and its noise rejection at high noise levels is weaker "
    "than their published curves.",
    "**|n| in the danger weight** (eq:weight_function): kept, the authors' code drops it. "
    "It matters only where normals of several obstacles cancel.",
    "**Box distance**: exact Euclidean distance to the margin-inflated box (what the "
    "authors' box scenes compute); the paper's ray formula gives other numbers "
    "(velocity-noise scene without noise: -0.069 / +0.017 m instead of +0.124 / +0.197 m).",
    "**Position-noise start point**: the authors' script mutates its start point across "
    "epochs; every run here starts at (-2.5, -1.0).",
    "**Integration**: explicit Euler (the paper's eq:discrete_time_dynamics); the authors' "
    "scripts update positions with the trapezoid rule. The discrete-time scenes are run "
    "with both.",
    "**Noise order**: noise changes the true state after the control force is computed (a "
    "persistent disturbance), as in the authors' scripts; the paper's text says 'before "
    "computing the control force'.",
]


def _number(value: Any) -> Any:
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def _jsonable(record: Any) -> Any:
    if isinstance(record, dict):
        return {k: _jsonable(v) for k, v in record.items()}
    if isinstance(record, list | tuple):
        if hasattr(record, "_asdict"):
            return _jsonable(record._asdict())
        return [_jsonable(v) for v in record]
    return _number(record)


def _holds(value: bool | None) -> str:
    return {True: "yes", False: "**no**", None: "n/a"}[value]


def _claims_table(claims: list[Claim]) -> list[str]:
    lines = ["| experiment | paper says | we measure | holds? | note |", "|---|---|---|---|---|"]
    for c in claims:
        lines.append(table_row([c.experiment, c.paper, c.measured, _holds(c.holds), c.note]))
    return lines


def _failures(claims: list[Claim], epochs: int) -> list[str]:
    lines = [
        f"- **{c.experiment}**: {c.paper} We measure {c.measured}."
        + (f" ({c.note})" if c.note else "")
        for c in claims
        if c.holds is False
    ]
    shaky = [c for c in claims if c.holds and c.note == SEED_DEPENDENT]
    for c in shaky:
        lines.append(
            f"- **{c.experiment}** (seed-dependent at {epochs} epochs): {c.paper} "
            f"We measure {c.measured}; run `--epochs 1000` for a firm verdict."
        )
    return lines or ["- Every claim holds at this number of epochs."]


def table_row(cells: list[str]) -> str:
    """A Markdown table row; pipes inside cells (``|n|``) are escaped."""
    return "| " + " | ".join(str(cell).replace("|", "\\|") for cell in cells) + " |"


def _sweep_table(result: SceneResult) -> list[str]:
    experiment = result.scene.experiment
    names = [c.name for c in result.scene.controllers]
    head = f"| {experiment.noise} noise std [{experiment.unit}] |"
    rule = "|---:|"
    for name in names:
        head += f" {name}: mean min distance [m] (95 % CI) | std | collisions |"
        rule += "---|---:|---|"
    lines = [head, rule]
    for level in experiment.levels:
        row = f"| {level:g} |"
        for name in names:
            r = next(
                x for x in result.levels if x.controller == name and np.isclose(x.level, level)
            )
            row += (
                f" {r.mean:+.3f} [{r.ci_low:+.3f}, {r.ci_high:+.3f}] | {r.std:.3f} | "
                f"{r.collisions}/{r.n} ({100 * r.collision_rate:.0f} %, "
                f"{100 * r.rate_low:.0f}-{100 * r.rate_high:.0f}) |"
            )
        lines.append(row)
    return lines


def _disturbance_table(result: SceneResult) -> list[str]:
    runs = result.runs
    labels = result.scene.start.labels or tuple(
        f"start {i}" for i in range(result.scene.start.count)
    )
    lines = [
        "| start | "
        + " | ".join(
            f"{c.name} {cond}"
            for c in result.scene.controllers
            for cond in ("disturbed", "undisturbed")
        )
        + " |"
    ]
    lines.append("|---|" + "---:|" * (2 * len(result.scene.controllers)))
    for i, label in enumerate(labels):
        cells = []
        for c in result.scene.controllers:
            for cond in ("disturbed", "undisturbed"):
                mask = runs.where(controller=c.name, condition=cond, start=i)
                cells.append(f"{float(runs['min_distance'][mask][0]):+.3f}")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines


def _gain_table(result: SceneResult) -> list[str]:
    lines = [
        "| update | s [m/dt] | max abs(1 - dt s/m) | velocity error: start -> 1 step -> end "
        "[m/s] | error seen in positions, end [m/s] | final distance to attractor [m] | "
        "behaviour |",
        "|---|---:|---:|---|---:|---:|---|",
    ]
    for r in result.gains:
        final = "-" if not math.isfinite(r.final_distance) else f"{r.final_distance:.3g}"
        lines.append(
            f"| {r.integrator} | {r.factor:g} | {r.spectral_radius:.2f} | "
            f"{r.initial_error:.3g} -> {r.error_after_one_step:.3g} -> {r.final_error:.3g} "
            f"| {r.final_apparent_error:.3g} | {final} | {r.behaviour} |"
        )
    return lines


def _reference(result: SceneResult) -> list[str]:
    ref = result.scene.reference
    if not ref:
        return []
    items = ", ".join(f"{k} = {v}" for k, v in ref.items() if k != "source")
    return [f"Reference ({ref.get('source', 'paper')}): {items}."]


def write_outputs(
    results: list[SceneResult],
    out: Path,
    *,
    command: str,
    seed: int,
    epochs: int,
    elapsed: float,
    figures: dict[str, list[Path]],
    extra_sections: list[str] | None = None,
    extra_summary: dict[str, Any] | None = None,
    extra_claims: list[Claim] | None = None,
) -> Path:
    """Write ``report.md``, ``summary.json`` and ``data/<scene>.csv``; return the report."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "data").mkdir(exist_ok=True)
    claims: list[Claim] = []
    for result in results:
        claims += check_claims(result)
        columns = CSV_COLUMNS[result.scene.experiment.kind]
        table = result.runs
        missing = [c for c in columns if c not in table.names]
        if missing:  # pragma: no cover - the runner always writes them
            raise RuntimeError(f"runs of {result.scene.name} lack columns {missing}")
        table.to_csv(out / "data" / f"{result.scene.name}.csv")

    claims += extra_claims or []
    now = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "# passive-avoid: reproduction of Huber et al., RA-L 2024",
        "",
        f"- passive-avoid {__version__}, NumPy {np.__version__}, Python "
        f"{platform.python_version()}, {platform.machine()}; generated {now}",
        f"- command: `{command}`",
        f"- seed {seed}; {epochs} epochs per noise level; total wall time {elapsed:.1f} s",
        "- scene definitions: the authors' scripts (SPEC section 8), embedded below; no "
        "parameter was changed to make a claim pass",
        "",
        "## The paper's claims",
        "",
        *(_claims_table(claims) if claims else ["(no built-in scene was run)"]),
        "",
        f"{sum(c.holds is True for c in claims)} of {len(claims)} claims hold; "
        f"{sum(c.holds is False for c in claims)} do not.",
        "",
        "## Where the paper does not hold",
        "",
        *_failures(claims, epochs),
        "",
        "## Where our readings change numbers relative to the authors'",
        "",
        *[f"- {text}" for text in READINGS_THAT_CHANGE_NUMBERS],
    ]
    for result in results:
        scene = result.scene
        lines += [
            "",
            f"## {scene.title}" + (f" ({scene.figure})" if scene.figure else ""),
            "",
            scene.description,
            "",
        ]
        kind = scene.experiment.kind
        if kind == "noise_sweep":
            lines += [
                f"{result.epochs} epochs per level, seed {result.seed}, both controllers "
                "see the same noise sequences. Minimum distance to the margin-inflated "
                "surface; a negative value is a collision.",
                "",
            ]
            lines += _sweep_table(result)
        elif kind == "disturbance":
            lines += ["Minimum distance to the margin-inflated surface [m] per start.", ""]
            lines += _disturbance_table(result)
        else:
            lines += _gain_table(result)
        lines += ["", *_reference(result), f"Simulation time {result.elapsed:.2f} s.", ""]
        for path in figures.get(scene.name, []):
            if path.suffix == ".png":
                lines.append(f"![{scene.title}](figures/{path.name})")
    analysis = [p for p in figures.get("analysis", []) if p.suffix == ".png"]
    if analysis:
        lines += [
            "",
            "## Analysis figures",
            "",
            "Non-passive region in velocity space (lemma:passivity; an ellipse for a "
            "general D) and the damping bases (fig:damping_basis_construction).",
            "",
        ]
        lines += [f"![{p.stem}](figures/{p.name})" for p in analysis]
    for section in extra_sections or []:
        lines += ["", section]
    lines += ["", "## Parameters", ""]
    for result in results:
        lines += [
            f"### {result.scene.name} ({result.scene.source})",
            "",
            "```toml",
            result.scene.to_toml().rstrip(),
            "```",
            "",
        ]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")

    summary = {
        "version": __version__,
        "generated": now,
        "command": command,
        "seed": seed,
        "epochs": epochs,
        "elapsed_s": elapsed,
        "claims": [c._asdict() for c in claims],
        "scenes": {
            r.scene.name: {
                "source": r.scene.source,
                "kind": r.scene.experiment.kind,
                "epochs": r.epochs,
                "seed": r.seed,
                "elapsed_s": r.elapsed,
                "levels": [x._asdict() for x in r.levels],
                "gains": [x._asdict() for x in r.gains],
                "parameters": r.scene.to_dict(),
            }
            for r in results
        },
    }
    if extra_summary:
        summary.update(extra_summary)
    (out / "summary.json").write_text(
        json.dumps(_jsonable(summary), indent=2) + "\n", encoding="utf-8"
    )
    return report
