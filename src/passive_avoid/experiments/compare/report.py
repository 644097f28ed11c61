"""``report.md``, ``summary.json``, ``data/*.csv`` and the figure of ``passive-avoid compare``."""

from __future__ import annotations

import csv
import json
import platform
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from ... import __version__
from ..claims import check_claims
from ..point_mass.runner import LevelSummary, SceneResult
from ..reporting.runs import RunTable
from ..reporting.statistics import summarize
from ..reporting.tables import table_row
from ..reporting.verdicts import Claim, count_verdicts
from .controllers import CONTROLLERS, LABELS
from .point_mass import SceneRuns


def _level_summaries(runs: SceneRuns, as_ours: str) -> list[LevelSummary]:
    """The scene's rows as the claim checks read them: the velocity-preserving controller
    as ``baseline``, controller ``as_ours`` as ``obstacle_aware``."""
    names = {"velocity_preserving": "baseline", as_ours: "obstacle_aware"}
    out = []
    for row in runs.rows:
        if row.controller not in names:
            continue
        per_run = runs.runs[row.controller]
        mask = np.isclose(per_run["level"], row.level)
        std = summarize(per_run["min_distance"][mask]).std
        out.append(
            LevelSummary(names[row.controller], row.level, row.n, row.min_distance, std,
                         row.distance_low, row.distance_high, row.collisions,
                         row.collision_rate, row.rate_low, row.rate_high, row.max_force)
        )  # fmt: skip
    return out


def claims_under(runs: SceneRuns, scene, as_ours: str) -> list[Claim]:
    """The paper's claims of a noise scene with ``as_ours`` in the role of its controller
    (and the velocity-preserving controller in the baseline's): the claim checks of
    ``passive-avoid reproduce`` on these runs (same seeds, same noise)."""
    names = {"velocity_preserving": "baseline", as_ours: "obstacle_aware"}
    columns: dict[str, list] = {k: [] for k in ("controller", "level", "epoch", "min_distance",
                                                "collided", "max_force")}  # fmt: skip
    for name, role in names.items():
        per_run = runs.runs[name]
        columns["controller"] += [role] * len(per_run["level"])
        for key in ("level", "epoch", "min_distance", "collided", "max_force"):
            columns[key] += list(per_run[key])
    result = SceneResult(scene, RunTable(columns), _level_summaries(runs, as_ours), [], {},
                         runs.epochs, runs.seed, 0.0)  # fmt: skip
    return check_claims(result)


def _fmt_level(level: float, unit: str) -> str:
    return f"start {int(level)}" if unit == "start" else f"{level:g} {unit}"


def scene_table(runs: SceneRuns, labels=None) -> list[str]:
    """One Markdown table: every controller at every level."""
    labels = labels or {}
    lines = [
        "| level | controller | collisions [95 % Wilson] | min distance [m] (95 % bootstrap) "
        "| max force [N] | tracking error [m/s] | energy injected [J] | CBF correction "
        "energy [J] | control time [us/step] |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for level in runs.levels:
        for row in runs.rows:
            if not np.isclose(row.level, level):
                continue
            lines.append(
                table_row([
                    _fmt_level(level, runs.unit), LABELS.get(row.controller, row.controller),
                    f"{row.collisions}/{row.n} = {100 * row.collision_rate:.0f} % "
                    f"[{100 * row.rate_low:.0f}, {100 * row.rate_high:.0f}]",
                    f"{row.min_distance:+.3f} [{row.distance_low:+.3f}, {row.distance_high:+.3f}]",
                    f"{row.max_force:.1f}", f"{row.tracking_error:.3f}", f"{row.energy:.2f}",
                    f"{row.filter_energy:.2f}" if row.controller == "cbf" else "-",
                    f"{row.control_us:.1f}",
                ])
            )  # fmt: skip
    return lines


def panda_table(rows) -> list[str]:
    lines = [
        "| controller | contacts [95 % Wilson] | closest distance [mm] (95 % bootstrap) | "
        "max force [N] | tracking error [m/s] | energy injected [J] | control time [us/step] |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            table_row([
                LABELS.get(r.controller, r.controller),
                f"{r.collisions}/{r.trials} [{100 * r.rate_low:.0f}, {100 * r.rate_high:.0f} %]",
                f"{r.closest_mm:.1f} [{r.closest_low_mm:.1f}, {r.closest_high_mm:.1f}]",
                f"{r.max_force:.1f}", f"{r.tracking_error:.3f}", f"{r.energy:.2f}",
                f"{r.control_us:.0f}",
            ])
        )  # fmt: skip
    return lines


def write_csv(runs: SceneRuns, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        columns = ("level", "min_distance", "collided", "max_force", "tracking_error",
                   "energy", "filter_energy")  # fmt: skip
        writer.writerow(("scene", "controller", "run", "seed", *columns))
        for name, data in runs.runs.items():
            for i in range(len(data["level"])):
                writer.writerow((runs.scene, name, i, runs.seed,
                                 *(data[c][i].item() for c in columns)))  # fmt: skip


def collision_figure(scenes: list[SceneRuns], out: Path) -> Path:
    """Collision rate vs noise, one line per controller, one panel per noise scene."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    noisy = [s for s in scenes if s.unit != "start"]
    fig, axes = plt.subplots(1, max(len(noisy), 1), figsize=(5.5 * max(len(noisy), 1), 4))
    axes = np.atleast_1d(axes)
    for ax, runs in zip(axes, noisy, strict=False):
        for name in CONTROLLERS:
            rows = [r for r in runs.rows if r.controller == name]
            if not rows:
                continue
            levels = [r.level for r in rows]
            rate = np.array([r.collision_rate for r in rows])
            low = np.array([r.rate_low for r in rows])
            high = np.array([r.rate_high for r in rows])
            (line,) = ax.plot(levels, 100 * rate, marker="o", ms=3, label=LABELS[name])
            ax.fill_between(levels, 100 * low, 100 * high, color=line.get_color(), alpha=0.15)
        ax.set_xlabel(f"noise std [{runs.unit}]")
        ax.set_ylabel("collision rate [%]")
        ax.set_title(f"{runs.scene} ({runs.epochs} epochs per level, Wilson 95 %)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = out / "collision_rate.png"
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def write_report(scenes, scene_objects, panda_rows, out: Path, *, command: str, seed: int,
                 epochs: int, elapsed: float, panda_note: str = "") -> Path:  # fmt: skip
    """Write every output into ``out``; returns the path of ``report.md``."""
    out.mkdir(parents=True, exist_ok=True)
    figure = collision_figure(scenes, out / "figures")
    lines = [
        "# passive-avoid: head-to-head comparison",
        "",
        f"- passive-avoid {__version__}, NumPy {np.__version__}, Python "
        f"{platform.python_version()}; {datetime.now(UTC):%Y-%m-%d %H:%M UTC}",
        f"- command: `{command}`; seed {seed}; {epochs} epochs per noise level; {elapsed:.0f} s",
        "- controllers and their parameter rules: `docs/comparison.md`",
        "",
        f"![collision rate]({figure.relative_to(out)})",
        "",
    ]
    claim_rows = []
    for runs in scenes:
        lines += [f"## {runs.scene}", "", *scene_table(runs), ""]
        data = out / "data" / f"{runs.scene}.csv"
        write_csv(runs, data)
        scene = scene_objects[runs.scene]
        if scene.experiment.kind == "noise_sweep":
            for name in ("obstacle_aware", "authors"):
                for claim in claims_under(runs, scene, name):
                    claim_rows.append((name, claim))
    if claim_rows:
        lines += [
            "## The paper's noise claims under our formula and under the authors'",
            "",
            "The checks of `passive-avoid reproduce`, with the named controller in the role "
            "of the obstacle-aware controller (same seeds, same noise).",
            "",
            "| claim | formula | measured | verdict |",
            "|---|---|---|---|",
        ]
        for name, claim in claim_rows:
            note = f" ({claim.note})" if claim.note else ""
            lines.append(table_row([f"{claim.experiment}: {claim.quote}", LABELS[name],
                                    claim.measured + note, claim.verdict]))  # fmt: skip
        for name in ("obstacle_aware", "authors"):
            counts = count_verdicts(c for n, c in claim_rows if n == name)
            lines.append(f"\n{LABELS[name]}: {counts}.")
        lines.append("")
    if panda_rows:
        lines += ["## panda push", "", *panda_table(panda_rows), ""]
    elif panda_note:
        lines += ["## panda push", "", panda_note, ""]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    summary = {
        "version": __version__,
        "command": command,
        "seed": seed,
        "epochs": epochs,
        "elapsed": elapsed,
        "scenes": {s.scene: [r._asdict() for r in s.rows] for s in scenes},
        "elapsed_by_controller": {s.scene: s.elapsed for s in scenes},
        "claims": [{"controller": n, **c.record()} for n, c in claim_rows],
        "panda": [r._asdict() for r in panda_rows],
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n",
                                      encoding="utf-8")  # fmt: skip
    return path
