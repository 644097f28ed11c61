"""The point-mass part of the ``reproduce`` / ``run`` report: per-scene sections, data
files, the readings that apply, and the report of the whole run.

A built-in scene gets the paper's claims; a user's own scene (any dimension) gets a report
about that scene only: its title, its tables and figures, the library's readings that
apply to its components, and its parameters. A user's edited copy of a built-in scene
keeps the paper's claims, labelled as evaluated on a modified scene.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..claims import check_claims, has_claims
from ..reporting.report import Report, Section, now, provenance
from ..reporting.sensitivity import Choice, choices_record, mark_dependence, sensitivity_lines
from ..reporting.tables import markdown_table
from ..reporting.verdicts import PAPER, Claim, ClaimSection
from ..scenes import BUILTIN_SCENES, PANDA_SCENE, Scene, load_scene
from .runner import RUN_COLUMNS, SceneResult

#: Columns of ``data/<scene>.csv`` by experiment kind (documented in docs/results.md).
CSV_COLUMNS = {kind: list(columns) for kind, columns in RUN_COLUMNS.items()}

#: The paper's protocol: epochs per noise level.
PAPER_EPOCHS = 10

CLAIMS_INTRO = (
    "Each claim quotes its sentence, states the criterion we read it by, and is decided "
    "from this run: **holds** or **fails** only when the 95 % interval of the deciding "
    "quantity lies on one side of the threshold (expanded bootstrap intervals of means and "
    "differences, Wilson intervals of rates; deterministic runs give exact values), "
    "*inconclusive* otherwise. docs/results.md explains each criterion. A claim marked "
    "**depends on** changes its verdict under another reasonable reading (see the "
    "sensitivity tables)."
)


def _flatten(data: Any, prefix: str = "") -> dict[str, Any]:
    if isinstance(data, dict):
        out = {}
        for key, value in data.items():
            out.update(_flatten(value, f"{prefix}.{key}" if prefix else str(key)))
        return out
    if isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        out = {}
        for index, value in enumerate(data):
            out.update(_flatten(value, f"{prefix}[{index}]"))
        return out
    return {prefix: data}


IDENTITY = ("name", "title", "figure", "description")


def changed_keys(scene: Any) -> list[str] | None:
    """Key paths where ``scene`` differs from the built-in scene of its name (``None`` for
    a scene that is not a built-in one; ``[]`` for an unchanged built-in)."""
    if scene.name not in (*BUILTIN_SCENES, PANDA_SCENE):
        return None
    ours, builtin = _flatten(scene.to_dict()), _flatten(load_scene(scene.name).to_dict())
    keys = sorted(set(ours) | set(builtin))
    return [k for k in keys if k not in IDENTITY and ours.get(k) != builtin.get(k)]


# -- readings --------------------------------------------------------------------------


def _controller_types(scene: Scene) -> set[str]:
    return {str(t.get("type")) for t in scene.to_dict().get("controllers", {}).values()}


def _obstacle_types(scene: Scene) -> set[str]:
    return {str(t.get("type")) for t in scene.to_dict().get("obstacles", [])}


READINGS: list[tuple[str, Any]] = [
    (
        "**w_p (narrow-passage weight).** The paper's printed `w_p = min(1, |n|^2 + "
        "dGamma^2)` makes `D_f = s_o I` everywhere (the authors' code behaves so); we use "
        "`w_p = dGamma^2 (1 - |n|^2)`, which keeps the compliant damping `s_c` across the "
        "motion away from narrow passages. Our obstacle-aware controller is therefore more "
        "compliant than the authors', and its noise rejection at high noise levels is "
        "weaker than their published curves.",
        lambda s: "obstacle_aware" in _controller_types(s),
    ),
    (
        "**|n| in the danger weight** (eq:weight_function): kept, the authors' code drops "
        "it. It matters only where normals of several obstacles cancel.",
        lambda s: "obstacle_aware" in _controller_types(s),
    ),
    (
        "**Box distance**: exact Euclidean distance to the margin-inflated box (what the "
        "authors' box scenes compute); the paper's ray formula gives other numbers "
        "(velocity-noise scene without noise: -0.069 / +0.017 m instead of +0.124 / "
        "+0.197 m).",
        lambda s: "cuboid" in _obstacle_types(s),
    ),
    (
        "**Position-noise start point**: the authors' script mutates its start point "
        "across epochs; every run here starts at (-2.5, -1.0).",
        lambda s: s.name == "position_noise",
    ),
    (
        "**Integration**: explicit Euler (the paper's eq:discrete_time_dynamics) unless a "
        "scene says otherwise; the authors' scripts update positions with the trapezoid "
        "rule. The discrete-time scenes run both.",
        lambda s: True,
    ),
    (
        "**Noise order**: velocity noise changes the true velocity after the control force "
        "is computed (a persistent disturbance), as in the authors' scripts; the paper's "
        "text says 'before computing the control force', which also reads as measurement "
        "noise.",
        lambda s: s.experiment.kind == "noise_sweep" and s.experiment.noise == "velocity",
    ),
]


def readings_for(scenes: Sequence[Scene]) -> list[str]:
    """The readings that change numbers and apply to at least one of ``scenes``."""
    return [text for text, applies in READINGS if any(applies(s) for s in scenes)]


# -- per-scene tables ------------------------------------------------------------------


def _summary(result: SceneResult, controller: str, level: float):
    return next(
        x for x in result.levels if x.controller == controller and np.isclose(x.level, level)
    )


def sweep_table(result: SceneResult) -> list[str]:
    experiment = result.scene.experiment
    names = [c.name for c in result.scene.controllers]
    header = [f"{experiment.noise} noise std [{experiment.unit}]"]
    for name in names:
        header += [f"{name}: mean min distance [m] (95 % CI)", "std", "collisions (Wilson 95 %)"]
    rows = []
    for level in experiment.levels:
        row = [f"{level:g}"]
        for name in names:
            r = _summary(result, name, level)
            row += [
                f"{r.mean:+.3f} [{r.ci_low:+.3f}, {r.ci_high:+.3f}]",
                f"{r.std:.3f}",
                f"{r.collisions}/{r.n} ({100 * r.collision_rate:.0f} %, "
                f"{100 * r.rate_low:.0f}-{100 * r.rate_high:.0f})",
            ]
        rows.append(row)
    return markdown_table(header, rows, "r" + "rrl" * len(names))


def disturbance_table(result: SceneResult) -> list[str]:
    runs = result.runs
    scene = result.scene
    labels = scene.start.labels or tuple(f"start {i}" for i in range(scene.start.count))
    conditions = ("disturbed", "undisturbed")
    header = ["start", *(f"{c.name} {cond}" for c in scene.controllers for cond in conditions)]
    rows = []
    for i, label in enumerate(labels):
        cells = [label]
        for c in scene.controllers:
            for cond in conditions:
                mask = runs.where(controller=c.name, condition=cond, start=i)
                cells.append(f"{float(runs['min_distance'][mask][0]):+.3f}")
        rows.append(cells)
    return markdown_table(header, rows, "l" + "r" * (len(header) - 1))


def gain_table(result: SceneResult) -> list[str]:
    header = [
        "update",
        "s [m/dt]",
        "max abs(1 - dt s/m)",
        "velocity error: start -> 1 step -> end [m/s]",
        "per-step growth",
        "error seen in positions, end [m/s]",
        "final distance to attractor [m]",
        "behaviour",
    ]
    rows = []
    for r in result.gains:
        final = "-" if not math.isfinite(r.final_distance) else f"{r.final_distance:.3g}"
        rows.append(
            [
                r.integrator,
                f"{r.factor:g}",
                f"{r.spectral_radius:.2f}",
                f"{r.initial_error:.3g} -> {r.error_after_one_step:.3g} -> {r.final_error:.3g}",
                f"{r.error_growth:.3g}",
                f"{r.final_apparent_error:.3g}",
                final,
                r.behaviour,
            ]
        )
    return markdown_table(header, rows, "lrrlrrrl")


def _reference(result: SceneResult) -> list[str]:
    ref = result.scene.reference
    if not ref:
        return []
    items = ", ".join(f"{k} = {v}" for k, v in ref.items() if k != "source")
    return [f"Reference ({ref.get('source', 'paper')}): {items}.", ""]


def scene_section(result: SceneResult, figures: Sequence[Path]) -> Section:
    """The section of one scene: description, table, reference, figures."""
    scene = result.scene
    lines = [scene.description, ""] if scene.description else []
    kind = scene.experiment.kind
    if kind == "noise_sweep":
        lines += [
            f"{result.epochs} epochs per level, seed {result.seed}, every controller sees "
            "the same noise sequences. Minimum distance to the margin-inflated surface; a "
            "negative value is a collision.",
            "",
            *sweep_table(result),
        ]
    elif kind == "disturbance":
        lines += [
            "Minimum distance to the margin-inflated surface [m] per start.",
            "",
            *disturbance_table(result),
        ]
    else:
        lines += gain_table(result)
    lines += ["", *_reference(result), f"Simulation time {result.elapsed:.2f} s.", ""]
    lines += [f"![{p.stem}](figures/{p.name})" for p in figures if p.suffix == ".png"]
    title = scene.title + (f" ({scene.figure})" if scene.figure else "")
    return Section(title, lines)


def parameters_section(scene: Any) -> Section:
    return Section(f"{scene.name} ({scene.source})", ["```toml", scene.to_toml().rstrip(), "```"])


def scene_record(result: SceneResult) -> dict[str, Any]:
    return {
        "source": result.scene.source,
        "kind": result.scene.experiment.kind,
        "dimension": result.scene.dimension,
        "epochs": result.epochs,
        "seed": result.seed,
        "elapsed_s": result.elapsed,
        "levels": [x._asdict() for x in result.levels],
        "gains": [x._asdict() for x in result.gains],
        "parameters": result.scene.to_dict(),
    }


def write_data(results: Sequence[SceneResult], out: Path) -> list[Path]:
    """``out/data/<scene>.csv`` for every result."""
    (out / "data").mkdir(parents=True, exist_ok=True)
    paths = []
    for result in results:
        columns = CSV_COLUMNS[result.scene.experiment.kind]
        missing = [c for c in columns if c not in result.runs.names]
        if missing:  # pragma: no cover - the runner always writes them
            raise RuntimeError(f"runs of {result.scene.name} lack columns {missing}")
        path = out / "data" / f"{result.scene.name}.csv"
        result.runs.to_csv(path)
        paths.append(path)
    return paths


# -- the whole report ------------------------------------------------------------------


def _sources(scenes: Sequence[Any], reproduction: bool) -> tuple[str, list[str]]:
    """The title and the provenance lines that say where the scenes come from."""
    status = {scene.name: changed_keys(scene) for scene in scenes}
    if reproduction and all(status[s.name] == [] for s in scenes):
        return "reproduction of Huber et al., RA-L 2024", [
            "scene definitions: the paper's experiments as the authors' scripts define them "
            "(built-in scene files), embedded below; no parameter was changed to make a "
            "claim pass"
        ]
    lines = []
    for scene in scenes:
        changed = status[scene.name]
        if changed is None:
            lines.append(f"scene file: `{scene.source}` (a scene of your own, embedded below)")
        elif changed:
            shown = ", ".join(changed[:6]) + (", ..." if len(changed) > 6 else "")
            lines.append(
                f"scene file: `{scene.source}`, a modified copy of the built-in scene "
                f"'{scene.name}' (changed: {shown}); the paper's claims are evaluated on "
                "it, but they are about the built-in scene"
            )
        else:
            lines.append(
                f"scene: the built-in scene '{scene.name}' (Huber et al., RA-L 2024, "
                "as the authors' scripts define it)"
            )
    names = ", ".join(s.name for s in scenes)
    title = scenes[0].title if len(scenes) == 1 else f"scenes {names}"
    return title, lines


def build_report(
    results: Sequence[SceneResult],
    *,
    command: str,
    seed: int,
    epochs: int,
    elapsed: float,
    figures: dict[str, list[Path]],
    choices: Sequence[Choice] = (),
    sensitivity: str = "off",
    sensitivity_size: str = "",
    robot: Any = None,
    robot_scene: Any = None,
    beyond: Sequence[ClaimSection] = (),
    extra_sections: Sequence[Section] = (),
    reproduction: bool = False,
) -> Report:
    """Assemble the report of a ``reproduce`` or ``run`` command.

    Args:
        results: The point-mass scene results.
        command, seed, epochs, elapsed: Provenance.
        figures: Figure paths by scene name.
        choices: Sensitivity readings of the point-mass scenes.
        sensitivity: ``quick``, ``full`` or ``off`` (for the provenance line).
        sensitivity_size: The re-runs' sizes, in words.
        robot: A :class:`~passive_avoid.experiments.robot.RobotSection` (or ``None``).
        robot_scene: Its scene (or ``None``).
        beyond: Claim sections of studies beyond the paper (each counted on its own,
            never mixed into the paper's claims or their sensitivity labels).
        extra_sections: Those studies' own sections (tables, figures), after the scenes'.
        reproduction: The run is ``reproduce`` (titled a reproduction if every scene is
            an unchanged built-in one).
    """
    scenes: list[Any] = [r.scene for r in results]
    if robot_scene is not None and not isinstance(robot_scene, str):
        scenes.append(robot_scene)
    claims: list[Claim] = [c for r in results for c in check_claims(r)]
    all_choices = list(choices)
    if robot is not None:
        claims += robot.claims
        all_choices += robot.choices
    claims = mark_dependence(claims, all_choices)
    title, sources = _sources(scenes, reproduction) if scenes else ("no scenes", [])
    lines = provenance(command, now())
    sweeps = [r for r in results if r.scene.experiment.kind == "noise_sweep"]
    size = f"seed {seed}"
    if sweeps:
        size += f"; {epochs} epochs per noise level" + (
            " (the paper's protocol)"
            if epochs == PAPER_EPOCHS
            else f" (the paper's protocol is {PAPER_EPOCHS}: `--epochs {PAPER_EPOCHS}`)"
        )
    lines.append(size + f"; total wall time {elapsed:.1f} s")
    if claims:
        lines.append(
            "sensitivity re-runs: off (`--sensitivity quick` or `full`)"
            if sensitivity == "off"
            else f"sensitivity re-runs: {sensitivity} ({sensitivity_size})"
        )
    lines += sources
    applies = any(has_claims(r.scene.name) for r in results) or bool(robot and robot.claims)
    sections = []
    if claims or applies:
        intro = CLAIMS_INTRO
        if sweeps:
            intro += f" Noise sweeps at {epochs} epochs per level" + (
                " (the paper's protocol)." if epochs == PAPER_EPOCHS else "."
            )
        sections.append(ClaimSection(PAPER, "The paper's claims", PAPER, tuple(claims), intro))
    sections += list(beyond)
    parts = [scene_section(r, figures.get(r.scene.name, [])) for r in results]
    record: dict[str, Any] = {
        "command": command,
        "seed": seed,
        "epochs": epochs,
        "elapsed_s": elapsed,
        "generated": lines[0].rsplit("generated ", 1)[-1],
        "scenes": {r.scene.name: scene_record(r) for r in results},
        "sensitivity": {
            "mode": sensitivity,
            "size": sensitivity_size,
            "choices": choices_record(all_choices),
        },
    }
    report_sections = parts
    sensitivity_text = sensitivity_lines(claims, all_choices) if all_choices else []
    if robot is not None:
        record.update(robot.record)
        report_sections = [*parts, Section(robot.title, robot.lines)]
        sensitivity_text += robot.sensitivity
    report_sections = [*report_sections, *extra_sections]
    parameters = [parameters_section(r.scene) for r in results]
    if robot_scene is not None and not isinstance(robot_scene, str):
        parameters.append(parameters_section(robot_scene))
    return Report(
        title=title,
        provenance=lines,
        claims=sections,
        sensitivity=sensitivity_text,
        readings=readings_for([r.scene for r in results]),
        sections=report_sections,
        parameters=parameters,
        record=record,
    )
