"""The robot-arm experiment inside ``passive-avoid reproduce`` (needs ``[sim]``).

:func:`run_robot` runs the scene's trials, evaluates the paper's claims
(:func:`~.claims.robot_claims`) and, unless switched off, re-runs the two choices that
the paper does not fix and that decide verdicts: the **push magnitude** (the paper gives
none; the scene's 32 N was set once from the baseline's outcome) and the **cube
placement** (under the path, where the arm passes over it, or beside it, where the
prototype had put it). Quick sensitivity re-runs are shorter than the main trials: they
keep the pushed conditions only and stop at
:data:`QUICK_DURATION` s, after every closest approach, force peak and contact (at 16 N,
32 N, 96 N and beside the path the metrics equal those of the full 6 s trials; see
docs/results.md).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .claims import BASELINE, OURS, UNDISTURBED, ConditionTrials, robot_claims
from .reporting.sensitivity import Choice, Reading
from .reporting.tables import markdown_table
from .reporting.verdicts import Claim

Progress = Callable[[str], None]

#: Push magnitudes [N] of the sensitivity table (the scene's own is added), quick / full.
QUICK_MAGNITUDES = (16.0, 24.0, 96.0)
FULL_MAGNITUDES = (16.0, 20.0, 24.0, 28.0, 40.0, 48.0, 64.0, 80.0, 96.0)
#: Length of the trials of a quick sensitivity table [s] (the scene's trial count: with
#: fewer than 9 trials, zero collisions cannot firmly mean "not numerous").
QUICK_DURATION = 3.0
#: The prototype's cube centre [m], beside the path.
BESIDE = (0.54, 0.0, 0.25)

PUSH_MAGNITUDE = "push magnitude"
CUBE_PLACEMENT = "cube placement"


class RobotSection(NamedTuple):
    """The robot experiment's part of a report.

    Attributes:
        title: Heading of its section.
        lines: Markdown of the section (table, figures).
        record: Its part of ``summary.json``.
        claims: The paper's claims about it.
        choices: The sensitivity readings (for the "depends on" labels).
        sensitivity: Markdown of the sensitivity numbers (distances, collisions, forces
            per push magnitude and cube placement).
    """

    title: str
    lines: list[str]
    record: dict[str, Any]
    claims: list[Claim]
    choices: list[Choice]
    sensitivity: list[str]


def condition_trials(results: Any) -> dict[str, ConditionTrials]:
    """Per-condition trial arrays of :class:`~.panda.results.PandaResults`."""
    out = {}
    for summary in results.summaries:
        trials = sorted(results.condition_trials(summary.condition), key=lambda t: t.draw.index)
        out[summary.condition] = ConditionTrials(
            np.array([t.metrics.closest_distance for t in trials]),
            np.array([t.metrics.max_force for t in trials]),
            np.array([t.metrics.collided for t in trials], dtype=bool),
        )
    return out


def _variant(scene: Any, changes: dict[str, Any], pushed_only: bool, duration: float | None):
    from .scenes import scene_from_dict, with_values

    variant = with_values(scene, changes)
    data = variant.to_dict()
    if pushed_only:
        # the paper's pushed conditions (the whole-arm condition is beyond the paper)
        data["conditions"] = [
            c for c in data["conditions"] if c.get("pushed", True) and not c.get("whole_arm")
        ]
    if duration is not None:
        data["experiment"]["duration"] = min(duration, data["experiment"]["duration"])
    return scene_from_dict(data, variant.source)


def _mm(values: np.ndarray) -> str:
    std = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
    return f"{1e3 * float(np.mean(values)):.0f} ± {1e3 * std:.0f}"


def _force(values: np.ndarray) -> str:
    std = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
    return f"{float(np.mean(values)):.1f} ± {std:.1f}"


def _hits(values: np.ndarray) -> str:
    return f"{int(np.count_nonzero(values))}/{len(values)}"


def _verdicts(claims: Sequence[Claim]) -> list[str]:
    by_key = {c.key: c.verdict for c in claims}
    keys = ("robot.larger_distance", "robot.numerous_collisions", "robot.higher_forces")
    return [str(by_key.get(k, "-")) for k in keys]


def _numbers_table(label: str, rows: list[tuple[str, dict[str, ConditionTrials], list[Claim]]]):
    header = [
        label,
        "closest distance [mm]: obstacle-aware",
        "velocity-preserving",
        "undisturbed",
        "collisions: obstacle-aware",
        "velocity-preserving",
        "max force [N]: obstacle-aware",
        "velocity-preserving",
        "larger distance",
        "numerous collisions",
        "higher forces",
    ]
    body = []
    for name, trials, claims in rows:
        ours, base = trials.get(OURS), trials.get(BASELINE)
        still = trials.get(UNDISTURBED)
        body.append(
            [
                name,
                _mm(ours.closest_distance) if ours else "-",
                _mm(base.closest_distance) if base else "-",
                _mm(still.closest_distance) if still else "-",
                _hits(ours.collided) if ours else "-",
                _hits(base.collided) if base else "-",
                _force(ours.max_force) if ours else "-",
                _force(base.max_force) if base else "-",
                *_verdicts(claims),
            ]
        )
    return markdown_table(header, body, "l" + "r" * 7 + "lll")


def robot_sensitivity(
    scene: Any,
    main: dict[str, ConditionTrials],
    main_claims: list[Claim],
    seed: int,
    *,
    full: bool = False,
    progress: Progress | None = None,
    workers: Any = 1,
) -> tuple[list[str], list[Choice], dict[str, Any]]:
    """Re-run the push magnitudes and the cube placement; Markdown, choices, record."""
    from .panda.experiment import run_experiment

    trials = scene.experiment.trials
    duration = None if full else QUICK_DURATION
    size = f"{trials} trials" + ("" if full else f" of {QUICK_DURATION:g} s")
    nominal = scene.push.magnitude
    magnitudes = [m for m in (FULL_MAGNITUDES if full else QUICK_MAGNITUDES) if m != nominal]

    def run(changes: dict[str, Any], pushed_only: bool) -> dict[str, ConditionTrials]:
        variant = _variant(scene, changes, pushed_only, duration)
        results = run_experiment(trials, seed, None, None, scene=variant, workers=workers)
        return condition_trials(results)

    push_rows = [(f"{nominal:g} (main run)", main, main_claims)]
    push_readings = []
    for magnitude in magnitudes:
        if progress is not None:
            progress(f"sensitivity: push {magnitude:g} N ({size})")
        data = run({"push.magnitude": magnitude}, pushed_only=True)
        claims = robot_claims(data)
        push_rows.append((f"{magnitude:g}", data, claims))
        push_readings.append(
            Reading(f"{magnitude:g} N", f"push.magnitude = {magnitude:g}", tuple(claims), size)
        )
    push_rows.sort(key=lambda row: float(row[0].split()[0]))
    if progress is not None:
        progress(f"sensitivity: cube beside the path ({size})")
    center = [float(v) for v in BESIDE]
    beside = run({"obstacles[0].center": center}, pushed_only=not full)
    beside_claims = robot_claims(beside)
    choices = [
        Choice(
            PUSH_MAGNITUDE,
            "The paper pushes the arm 'towards the box' without giving the force; the main "
            f"run pushes with {nominal:g} N for {scene.push.duration:g} s:",
            f"{nominal:g} N",
            tuple(push_readings),
            "robot arm",
        ),
        Choice(
            CUBE_PLACEMENT,
            "The paper places the cube 'in front of the robot base'; the main run puts it "
            "under the path (the arm passes over it), the prototype had it beside the path "
            f"at {tuple(center)} m:",
            "under the path",
            (
                Reading(
                    "beside the path",
                    f"obstacles[0].center = {center}",
                    tuple(beside_claims),
                    size,
                ),
            ),
            "robot arm",
        ),
    ]
    lines = [
        "### Robot arm: push magnitude and cube placement",
        "",
        f"Mean ± std over the trials (sensitivity rows: {size} per condition"
        + ("" if full else ", the pushed conditions only")
        + "; the main rows: the section's trials).",
        "",
        *_numbers_table("push [N]", push_rows),
        "",
        *_numbers_table(
            "cube",
            [
                ("under the path (main run)", main, main_claims),
                (f"beside the path {tuple(center)} m", beside, beside_claims),
            ],
        ),
        "",
    ]
    record = {
        "size": size,
        "push": {
            name.split()[0]: {c: t._asdict() for c, t in data.items()}
            for name, data, _ in push_rows
        },
        "beside": {c: t._asdict() for c, t in beside.items()},
    }
    return lines, choices, record


def run_robot(
    scene: Any,
    out: Path,
    seed: int,
    progress: Progress | None = None,
    *,
    sensitivity: str = "quick",
    workers: Any = 1,
) -> RobotSection:
    """Run the Panda experiment of ``scene`` (a :class:`PandaScene`, or its name when MuJoCo
    is not installed: then the section says how to install it).

    ``sensitivity`` is ``"quick"`` (short re-runs), ``"full"`` (the scene's trials and
    duration, more magnitudes) or ``"off"``.
    """
    from ..robots.panda import simulation_available

    if not simulation_available():
        text = [
            "Skipped: the simulator is not installed. Install it with "
            '`pip install "passive-avoid[sim]"` and run again (or run `passive-avoid panda`).',
        ]
        skipped = {"panda": "skipped: passive-avoid[sim] not installed"}
        return RobotSection("Franka Panda (MuJoCo)", text, skipped, [], [], [])
    from .panda.experiment import run_experiment
    from .panda.report import markdown_table as panda_table
    from .panda.report import results_record
    from .scenes import PANDA_SCENE

    results = run_experiment(
        seed=seed, out_dir=out / "panda", progress=progress, scene=scene, workers=workers
    )
    trials = condition_trials(results)
    # the paper's claims are about its scene (or an edited copy of it), not any Panda scene
    paper = scene.name == PANDA_SCENE
    claims = robot_claims(trials) if paper else []
    figures = [Path(p) for p in results.files.values() if Path(p).suffix == ".png"]
    intro = (
        "The paper's robot experiment, simulated (see docs/panda.md for how the "
        "simulation differs from the lab). Outputs in `panda/`. Two values are calibrated, "
        "not results: the cube's height (chosen for the undisturbed 167 mm) and the push "
        f"magnitude ({scene.push.magnitude:g} N, chosen for the velocity-preserving "
        "controller's ~2 cm); the sensitivity tables show the claims under other pushes "
        "and another placement."
        if paper
        else f"{scene.description} Outputs in `panda/`."
    )
    lines = [
        intro,
        "",
        panda_table(results),
        *(f"![{p.stem}](panda/{p.name})" for p in figures),
        "",
    ]
    record: dict[str, Any] = {"panda": results_record(results)}
    choices: list[Choice] = []
    more: list[str] = []
    if sensitivity != "off" and paper:
        more, choices, numbers = robot_sensitivity(
            scene, trials, claims, seed, full=sensitivity == "full", progress=progress,
            workers=workers,
        )  # fmt: skip
        record["panda_sensitivity"] = numbers
    title = "Franka Panda in MuJoCo" + (" (tab:evaluation_on_robot_arm)" if paper else "")
    return RobotSection(title, lines, record, claims, choices, more)
