"""The table of tab:evaluation_on_robot_arm beside the paper's numbers, and the JSON record."""

from __future__ import annotations

import json
import math
import platform
import sys
from pathlib import Path
from typing import Any, NamedTuple

from ...robots.panda._deps import require_mujoco
from ..reporting.report import jsonable
from ..reporting.statistics import wilson_interval
from ..reporting.tables import markdown_table as table
from ..scenes import PANDA_SCENE
from .metrics import ConditionSummary
from .results import PandaResults


class PaperValue(NamedTuple):
    """One column of the paper's table: mean and std over its ten runs."""

    closest_distance_mean: float  # mm
    closest_distance_std: float
    max_force_mean: float  # N
    max_force_std: float


#: tab:evaluation_on_robot_arm (10 runs per condition on the real Panda).
PAPER_TABLE: dict[str, PaperValue] = {
    "obstacle-aware": PaperValue(105.0, 21.0, 4.12, 0.25),
    "velocity-preserving": PaperValue(18.0, 21.0, 3.58, 0.24),
    "undisturbed": PaperValue(167.0, 9.0, 2.86, 0.37),
}


def _header(condition: str) -> str:
    return condition[:1].upper() + condition[1:]


def _pm(mean: float, std: float, digits: int) -> str:
    if math.isnan(mean):
        return "n/a"
    return f"{mean:.{digits}f} ± {std:.{digits}f}"


def _paper(value: PaperValue | None, metric: str, digits: int) -> str:
    if value is None:
        return "-"
    return _pm(getattr(value, f"{metric}_mean"), getattr(value, f"{metric}_std"), digits)


def _collisions(summary: ConditionSummary) -> str:
    low, high = wilson_interval(summary.collisions, summary.trials)
    return f"{summary.collisions}/{summary.trials} ({100 * low:.0f}-{100 * high:.0f} %)"


def is_paper_scene(results: PandaResults) -> bool:
    """Whether the results are of the paper's scene (its table has the paper's columns)."""
    return results.scene.name == PANDA_SCENE


def table_rows(results: PandaResults) -> list[tuple[str, list[str]]]:
    """The table as ``(row label, one cell per condition)`` in the scene's column order;
    the paper's values beside the simulated ones for the paper's scene only."""
    ordered: list[ConditionSummary] = list(results.summaries)
    paper = [PAPER_TABLE.get(s.condition) for s in ordered]
    on_paper = is_paper_scene(results)
    geoms = results.scene.metrics.distance == "geoms"
    distance = "Closest distance of any robot geom [mm]" if geoms else "Closest distance [mm]"
    rows = [
        (
            f"{distance}, simulated",
            [
                _pm(1000 * s.closest_distance_mean, 1000 * s.closest_distance_std, 0)
                for s in ordered
            ],
        ),
    ]
    if on_paper:
        rows.append(
            ("Closest distance [mm], paper", [_paper(p, "closest_distance", 0) for p in paper])
        )
    else:
        rows.append(
            (
                "Closest distance, 95 % CI of the mean [mm]",
                [
                    f"[{1000 * s.closest_distance_ci_low:.0f}, "
                    f"{1000 * s.closest_distance_ci_high:.0f}]"
                    for s in ordered
                ],
            )
        )
        rows.append(
            (
                "TCP closest distance [mm]",
                [_pm(1000 * s.tcp_distance_mean, 1000 * s.tcp_distance_std, 0) for s in ordered],
            )
        )
    rows.append(
        (
            "Maximum force [N], simulated",
            [_pm(s.max_force_mean, s.max_force_std, 2) for s in ordered],
        )
    )
    if on_paper:
        rows.append(("Maximum force [N], paper", [_paper(p, "max_force", 2) for p in paper]))
    obstacle = "the box" if on_paper else "an obstacle"
    rows += [
        (
            f"Collisions with {obstacle}, simulated (Wilson 95 %)",
            [_collisions(s) for s in ordered],
        ),
        (
            "Time to reach the attractor [s], simulated",
            [
                _pm(s.time_to_reach_mean, s.time_to_reach_std, 2)
                + ("" if s.reached == s.trials else f" ({s.reached}/{s.trials})")
                for s in ordered
            ],
        ),
        (
            "Energy injected by the damping [J]",
            [_pm(s.energy_injected_mean, s.energy_injected_std, 2) for s in ordered],
        ),
    ]
    return rows


def _caption(results: PandaResults) -> str:
    trials = results.summaries[0].trials
    t = results.timing
    paper = "paper: 10 runs on the real robot" if is_paper_scene(results) else "beyond the paper"
    return (
        f"Mean ± std over {trials} trials per condition (seed {results.seed}, passive-avoid "
        f"{results.version}); {paper}. Energy injected: the integral of the damping "
        "power's positive part (the start from rest included). Simulation "
        f"{t.real_time_factor:.0f}x real time, torque law {1e6 * t.controller_cost:.0f} us "
        f"of {1e6 * t.step_cost:.0f} us per 2 ms step."
    )


def markdown_table(results: PandaResults) -> str:
    """The table in Markdown (for the reproduce report and ``docs/panda.md``)."""
    names = [s.condition for s in results.summaries]
    rows = [[label, *cells] for label, cells in table_rows(results)]
    lines = table(["", *(_header(n) for n in names)], rows, "l" + "r" * len(names))
    return "\n".join(lines) + "\n\n" + _caption(results) + "\n"


def text_table(results: PandaResults) -> str:
    """The table as aligned plain text (for the terminal)."""
    rows = table_rows(results)
    headers = [_header(s.condition) for s in results.summaries]
    label_width = max(len(label) for label, _ in rows)
    widths = [max(len(h), *(len(cells[i]) for _, cells in rows)) for i, h in enumerate(headers)]
    out = [
        " " * label_width
        + "  "
        + "  ".join(h.rjust(w) for h, w in zip(headers, widths, strict=True))
    ]
    for label, cells in rows:
        out.append(
            label.ljust(label_width)
            + "  "
            + "  ".join(c.rjust(w) for c, w in zip(cells, widths, strict=True))
        )
    return "\n".join(out) + "\n" + _caption(results) + "\n"


def results_record(results: PandaResults) -> dict[str, Any]:
    """JSON-ready record: version, seed, every parameter, summaries, per-trial metrics."""
    mujoco = require_mujoco()
    trials = []
    for r in results.trials:
        draw = r.draw
        trials.append(
            {
                "condition": r.condition,
                "trial": draw.index,
                "controller": results.scene.condition(r.condition).controller,
                "pushed": r.pushed,
                "start": draw.start,
                "push": {**draw.push._asdict(), "applied_direction": r.push_direction},
                "metrics": r.metrics._asdict(),
                "wall_time": r.wall_time,
                "real_time_factor": r.real_time_factor,
            }
        )
    t = results.timing
    record = {
        "experiment": (
            "Franka Panda in MuJoCo (tab:evaluation_on_robot_arm)"
            if is_paper_scene(results)
            else f"Franka Panda in MuJoCo: {results.scene.title}"
        ),
        "scene_name": results.scene.name,
        "passive_avoid_version": results.version,
        "seed": results.seed,
        "trial_rng": "trial i draws from numpy.random.default_rng([seed, i])",
        "trials_per_condition": results.summaries[0].trials,
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "platform": sys.platform,
        "scene": results.scene.to_dict(),
        "summaries": [s._asdict() for s in results.summaries],
        "paper": (
            {name: value._asdict() for name, value in PAPER_TABLE.items()}
            if is_paper_scene(results)
            else {}
        ),
        "timing": {
            **t._asdict(),
            "real_time_factor": t.real_time_factor,
            "step_cost_s": t.step_cost,
            "controller_cost_s": t.controller_cost,
        },
        "trials": trials,
    }
    return jsonable(record)


def write_outputs(results: PandaResults, out_dir: Path) -> dict[str, Path]:
    """Write the tables, the JSON record and the figures (PNG and SVG) into ``out_dir``:
    two, plus ``panda_geom_distance`` and ``panda_closest_approach`` with whole-arm
    conditions; the paths by kind (the figures' kinds name their PNG)."""
    from .figures import plot_distance_force, plot_trajectories

    out_dir.mkdir(parents=True, exist_ok=True)
    files = {
        "table_md": out_dir / "panda_table.md",
        "table_txt": out_dir / "panda_table.txt",
        "json": out_dir / "panda_results.json",
    }
    files["table_md"].write_text(markdown_table(results), encoding="utf-8")
    files["table_txt"].write_text(text_table(results), encoding="utf-8")
    files["json"].write_text(
        json.dumps(results_record(results), indent=1) + "\n", encoding="utf-8"
    )
    plots = [("trajectories", plot_trajectories), ("distance_force", plot_distance_force)]
    if any(c.whole_arm for c in results.scene.conditions):
        from .whole_arm_figures import plot_closest_approach, plot_geom_distance

        plots += [
            ("geom_distance", plot_geom_distance),
            ("closest_approach", plot_closest_approach),
        ]
    for kind, plot in plots:
        png, svg = plot(results, out_dir)
        files[kind], files[f"{kind}_svg"] = png, svg
    return files
