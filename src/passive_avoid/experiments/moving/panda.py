"""The Panda moving-obstacle study (beyond the paper): a person's forearm reaches into the
arm's path at three speeds (``passive-avoid panda --experiment moving``).

The scene ``panda_moving`` holds one reach (a capsule on a mocap body, waypoints in, a
pause, out); :func:`reach_at_speed` sets its speed (its arrival and pause kept) and
:func:`run_moving_panda` runs the scene's conditions (whole-arm, TCP-only obstacle-aware,
velocity-preserving) at each speed with
:func:`~..panda.experiment.run_experiment`: the forearm is played on its mocap body and the
controllers see it only through ``update_from_mujoco`` (:class:`~.world.MovingWorld`). Trial
``i`` has the same start and the same time shift of the reach in every condition and at
every speed (common random numbers). Outputs: ``report.md`` and ``summary.json`` (the
study's claims, a section of origin ``BEYOND``, and its tables), the per-speed tables and
records, two figures and, optionally, the MP4 of the fastest reach.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ...exceptions import InvalidParameterError
from ..reporting.plotting import GREY, pyplot, save_figure
from ..reporting.report import Report, Section, now, provenance, write_report
from ..reporting.statistics import Interval, mean_difference, wilson_interval
from ..reporting.tables import markdown_table
from ..reporting.verdicts import (
    BEYOND,
    Claim,
    ClaimSection,
    Verdict,
    above,
    all_above,
    below,
)
from ..scenes import PANDA_MOVING_SCENE, PandaScene, load_scene, with_values
from ..workers import worker_count, worker_pool

#: Speeds of the reach [m/s].
PANDA_SPEEDS = (0.5, 1.0, 2.0)
WHOLE_ARM, TCP_ONLY, BASELINE = "whole-arm", "obstacle-aware", "velocity-preserving"
#: Legend labels of the figures.
LABELS = {
    WHOLE_ARM: "whole-arm obstacle-aware",
    TCP_ONLY: "obstacle-aware, TCP only",
    BASELINE: "velocity-preserving (baseline)",
}

Progress = Callable[[str], None]


class SpeedRun(NamedTuple):
    """The trials at one speed: the :class:`~..panda.results.PandaResults` and the speed."""

    speed: float
    results: Any


class MovingPandaResults(NamedTuple):
    """Everything :func:`run_moving_panda` produced.

    Attributes:
        scene: The scene (its own speed; each run has its own variant).
        runs: One :class:`SpeedRun` per speed, slowest first.
        trials: Trials per condition and speed.
        seed: Seed of the randomisation.
        elapsed: Wall time [s].
        files: Written outputs by kind.
        workers: Processes that ran the speeds.
    """

    scene: PandaScene
    runs: tuple[SpeedRun, ...]
    trials: int
    seed: int
    elapsed: float
    files: dict[str, Path]
    workers: int = 1


def _moving_tables(scene: PandaScene) -> list[int]:
    return [i for i, t in enumerate(scene.obstacles) if "motion" in t.data]


def reach_at_speed(scene: PandaScene, speed: float) -> PandaScene:
    """``scene`` with every waypoint path at ``speed`` [m/s]: the segments that move take
    their length over ``speed``, the pauses keep their length, and the path keeps the time
    at which it first stops (the arrival; the first waypoint if it never stops)."""
    if not speed > 0:
        raise InvalidParameterError(f"speed: must be > 0, got {speed}")
    changes = {}
    for index in _moving_tables(scene):
        motion = scene.obstacles[index].data["motion"]
        if not isinstance(motion, dict) or motion.get("type") != "waypoints":
            raise InvalidParameterError(
                f"{scene.source}: obstacles[{index}].motion: the speed is set for waypoint "
                "paths only"
            )
        knots = np.asarray(motion["times"], dtype=float)
        points = np.asarray(motion["points"], dtype=float)
        lengths = np.linalg.norm(np.diff(points, axis=0), axis=-1)
        durations = np.where(lengths > 0, lengths / speed, np.diff(knots))
        rests = np.flatnonzero(lengths == 0)
        anchor = int(rests[0]) if rests.size else 0
        times = np.concatenate([[0.0], np.cumsum(durations)])
        times += knots[anchor] - times[anchor]
        changes[f"obstacles[{index}].motion.times"] = times.tolist()
    if not changes:
        raise InvalidParameterError(f"{scene.source}: obstacles: none has a 'motion'")
    return with_values(scene, changes)


def run_moving_panda(
    scene: PandaScene | None = None,
    speeds: Sequence[float] = PANDA_SPEEDS,
    trials: int | None = None,
    seed: int | None = None,
    out_dir: Path | str | None = None,
    progress: Progress | None = print,
    *,
    video: Path | str | None = None,
    command: str = "",
    workers: int | None = 1,
) -> MovingPandaResults:
    """Run the study (module docstring) and, given ``out_dir``, write its outputs.

    Args:
        scene: Default the built-in ``panda_moving``.
        speeds: Speeds of the reach [m/s].
        trials, seed: Default the scene file's.
        out_dir: Folder of the outputs (none if ``None``).
        progress: Called with one line per trial (one line per speed with ``workers > 1``).
        video: Also render the MP4 of the first trial of each condition at the fastest
            speed (a relative path is taken inside ``out_dir``).
        command: The command line, for the report.
        workers: Processes that run the (speed, condition) pairs side by side (``None``:
            one per core). Every trial is seeded by its index alone, so the results do not
            depend on it.
    """
    from ..panda.experiment import (
        panda_results,
        run_experiment,
        submit_conditions,
    )

    started = time.perf_counter()
    scene = load_scene(PANDA_MOVING_SCENE) if scene is None else scene
    trials = scene.experiment.trials if trials is None else int(trials)
    seed = scene.experiment.seed if seed is None else int(seed)
    ordered = sorted(float(s) for s in speeds)
    variants = [reach_at_speed(scene, speed) for speed in ordered]
    workers = min(worker_count(workers), len(ordered) * len(scene.conditions))
    runs = []
    if workers == 1:
        for speed, variant in zip(ordered, variants, strict=True):
            lines = None
            if progress is not None:
                lines = lambda line, v=speed: progress(f"{v:g} m/s {line}")  # noqa: E731
            results = run_experiment(trials=trials, seed=seed, progress=lines, scene=variant)
            runs.append(SpeedRun(speed, results))
    else:
        with worker_pool(workers) as pool:  # every (speed, condition) a task, all queued
            pending = [submit_conditions(pool, v, trials, seed) for v in variants]
            for speed, variant, futures in zip(ordered, variants, pending, strict=True):
                trial_results = [r for future in futures for r in future.result()]
                runs.append(SpeedRun(speed, panda_results(variant, seed, trial_results)))
                if progress is not None:
                    progress(f"{speed:g} m/s: {trials} trials per condition done "
                             f"({time.perf_counter() - started:.0f} s)")  # fmt: skip
    output = MovingPandaResults(
        scene, tuple(runs), trials, seed, time.perf_counter() - started, {}, workers
    )
    if out_dir is not None:
        output.files.update(write_moving_panda(output, Path(out_dir), command, video, progress))
    return output


# -- claims ----------------------------------------------------------------------------


def _trials(run: SpeedRun, condition: str, metric: str) -> np.ndarray:
    trials = sorted(run.results.condition_trials(condition), key=lambda t: t.draw.index)
    return np.array([getattr(t.metrics, metric) for t in trials], dtype=float)


def _mm(interval: Interval) -> str:
    return f"[{1e3 * interval.low:+.1f}, {1e3 * interval.high:+.1f}]"


def moving_panda_claims(output: MovingPandaResults) -> ClaimSection:
    """The study's claims: contacts, clearance against the TCP-only and baseline
    controllers, what the speed does, and the TCP's force (the deciding quantities with
    Wilson or paired bootstrap intervals)."""
    runs, seed = output.runs, output.seed
    experiment, source = "moving obstacles, Panda", "our hypothesis"
    claims = []
    contacts = [(r.speed, int(_trials(r, WHOLE_ARM, "collided").sum()),
                 len(_trials(r, WHOLE_ARM, "collided"))) for r in runs]  # fmt: skip
    worst = max(contacts, key=lambda c: c[1])
    ci = wilson_interval(worst[1], worst[2])
    claims.append(Claim(
        "panda_moving.no_contacts", experiment, source,
        "The whole-arm controller does not touch the forearm (or the cube) at any speed of "
        "the reach.",
        "no contact in any trial at any speed (0/N; the Wilson interval is given)",
        "; ".join(f"{v:g} m/s: {h}/{n}" for v, h, n in contacts)
        + f" (Wilson 95 % of the worst {100 * ci.low:.0f}-{100 * ci.high:.0f} %)",
        Verdict.HOLDS if worst[1] == 0 else Verdict.FAILS, float(worst[1]),
        Interval(float(worst[1]), float(worst[1])), 0.0,
    ))  # fmt: skip
    for other, name in ((TCP_ONLY, "TCP-only obstacle-aware"), (BASELINE, "velocity-preserving")):
        found = []
        for r in runs:
            a = _trials(r, WHOLE_ARM, "closest_geom_distance")
            b = _trials(r, other, "closest_geom_distance")
            found.append((r.speed, mean_difference(a, b, seed=seed)))
        verdict, weakest = all_above([e.ci for _, e in found])
        low = found[weakest]
        claims.append(Claim(
            f"panda_moving.larger_distance.{other}", experiment, source,
            f"At every speed the whole-arm arm stays further from the forearm than the {name} "
            "one.",
            "at every speed, paired bootstrap interval (same trial draws) of the mean "
            "difference of the closest distance of any robot geom above 0",
            "; ".join(f"{v:g} m/s: {1e3 * e.value:+.1f} mm {_mm(e.ci)}" for v, e in found),
            verdict, low[1].value, low[1].ci, 0.0,
        ))  # fmt: skip
    slow, fast = runs[0], runs[-1]
    for condition, name in ((WHOLE_ARM, "whole-arm"), (BASELINE, "velocity-preserving")):
        a = _trials(slow, condition, "closest_geom_distance")
        b = _trials(fast, condition, "closest_geom_distance")
        e = mean_difference(a, b, seed=seed)
        claims.append(Claim(
            f"panda_moving.faster_closer.{condition}", experiment, source,
            f"A faster reach brings the forearm closer to the {name} arm: its closest "
            f"distance is smaller at {fast.speed:g} m/s than at {slow.speed:g} m/s.",
            "paired bootstrap interval (same trial draws) of the mean closest distance at the "
            "slowest minus the fastest speed above 0",
            f"{1e3 * a.mean():.1f} vs {1e3 * b.mean():.1f} mm, difference "
            f"{1e3 * e.value:+.1f} mm {_mm(e.ci)}",
            above(e.ci, 0.0), e.value, e.ci, 0.0,
        ))  # fmt: skip
    for condition, name in ((WHOLE_ARM, "whole-arm"), (TCP_ONLY, "TCP-only obstacle-aware")):
        a = _trials(fast, condition, "max_force")
        b = _trials(slow, condition, "max_force")
        e = mean_difference(a, b, seed=seed)
        claims.append(Claim(
            f"panda_moving.force.{condition}", experiment, source,
            f"Avoiding a faster reach takes a larger TCP force ({name}).",
            "paired bootstrap interval of the mean maximum TCP force at the fastest minus the "
            "slowest speed above 0",
            f"{a.mean():.1f} vs {b.mean():.1f} N, difference {e.value:+.1f} N "
            f"[{e.ci.low:+.1f}, {e.ci.high:+.1f}]",
            above(e.ci, 0.0), e.value, e.ci, 0.0,
        ))  # fmt: skip
    share, residual, work = 0.0, 0.0, 0.0
    for trial in (t for r in runs for t in r.results.trials):
        m = trial.metrics
        exchanged = abs(m.motor_work) + abs(m.push_work) + abs(m.contact_work)
        if abs(m.energy_residual) / max(exchanged, 1e-12) >= share:
            share = abs(m.energy_residual) / max(exchanged, 1e-12)
            residual, work = abs(m.energy_residual), exchanged
    claims.append(Claim(
        "panda_moving.energy_balance", experiment, "guarantee, docs/moving_obstacles.md",
        "The energy balance of every trial closes with the forearm moving (it does work only "
        "through contacts, which the balance counts).",
        "in every trial |Delta(KE + PE) - (motor + push + constraint work)| below 1 % of the "
        "work exchanged (the sum of the works' magnitudes)",
        f"largest share {100 * share:.2f} % ({1e3 * residual:.2f} mJ of {work:.2f} J)",
        below(share, 0.01), share, Interval(share, share), 0.01,
    ))  # fmt: skip
    return ClaimSection(
        "panda_moving", "a person's forearm reaches into the Panda's path", BEYOND,
        tuple(claims),
        "Claims of our own about the Panda with a moving obstacle (the paper has none), "
        "decided like the paper's: firm only when the 95 % interval lies on one side.",
    )  # fmt: skip


# -- tables, figures, outputs ----------------------------------------------------------


def speed_table(output: MovingPandaResults) -> list[str]:
    """One row per (speed, condition): closest distance of any geom (mean, CI), contacts,
    TCP's closest distance, maximum force, time to reach, injected energy."""
    header = ["reach [m/s]", "condition", "closest geom [mm] (95 % CI)", "contacts (Wilson 95 %)",
              "TCP closest [mm]", "max TCP force [N]", "time to reach [s]",
              "energy injected [J]"]  # fmt: skip
    rows = []
    for run in output.runs:
        for s in run.results.summaries:
            ci = wilson_interval(s.collisions, s.trials)
            rows.append([
                f"{run.speed:g}", s.condition,
                f"{1e3 * s.geom_distance_mean:.1f} ± {1e3 * s.geom_distance_std:.1f} "
                f"[{1e3 * s.closest_distance_ci_low:.1f}, {1e3 * s.closest_distance_ci_high:.1f}]",
                f"{s.collisions}/{s.trials} ({100 * ci.low:.0f}-{100 * ci.high:.0f} %)",
                f"{1e3 * s.tcp_distance_mean:.0f} ± {1e3 * s.tcp_distance_std:.0f}",
                f"{s.max_force_mean:.1f} ± {s.max_force_std:.1f}",
                f"{s.time_to_reach_mean:.2f} ({s.reached}/{s.trials})",
                f"{s.energy_injected_mean:.2f} ± {s.energy_injected_std:.2f}",
            ])  # fmt: skip
    return markdown_table(header, rows, "rlllrrrr")


def distance_figure(output: MovingPandaResults, out: Path) -> list[Path]:
    """Closest distance of any robot geom to the forearm over time, one panel per speed
    (mean of the trials, +- one std band), the forearm's reach shaded."""
    from ..panda.figures import _color

    plt = pyplot()
    runs = output.runs
    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 3.4), squeeze=False,
                             sharey=True)  # fmt: skip
    for ax, run in zip(axes[0], runs, strict=True):
        scene = run.results.scene
        index = _moving_tables(scene)[0]
        knots = scene.obstacles[index].data["motion"]["times"]
        ax.axvspan(knots[0], knots[-1], color=GREY, alpha=0.15, linewidth=0,
                   label="forearm moving or in place (nominal)")  # fmt: skip
        for summary in run.results.summaries:
            trials = run.results.condition_trials(summary.condition)
            t = trials[0].log.time
            d = 1e3 * np.stack([tr.log.geom_distance for tr in trials])
            mean, std = d.mean(axis=0), d.std(axis=0)
            color = _color(summary.condition)
            label = LABELS.get(summary.condition, summary.condition)
            ax.plot(t, mean, color=color, linewidth=1.2, label=label)
            ax.fill_between(t, mean - std, mean + std, color=color, alpha=0.2, linewidth=0)
        ax.axhline(0.0, color="black", linewidth=0.8)
        ax.set_xlim(0.0, 3.5)
        ax.set_ylim(bottom=-5.0)
        ax.set_title(f"reach at {run.speed:g} m/s")
        ax.set_xlabel("time [s]")
    axes[0, 0].set_ylabel("closest distance of any robot geom\nto the forearm [mm] (up to 250)")
    handles, labels = axes[0, -1].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=7, frameon=False)
    fig.suptitle(f"A person's forearm reaches into the path ({output.trials} trials per "
                 "condition and speed; mean, band: ± 1 std)", fontsize=9)  # fmt: skip
    fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
    return save_figure(fig, out, "panda_moving_distance")


def speed_figure(output: MovingPandaResults, out: Path) -> list[Path]:
    """Closest distance (95 % CI), TCP force and contacts against the reach's speed."""
    from ..panda.figures import _color

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.2))
    speeds = [r.speed for r in output.runs]
    for condition in [s.condition for s in output.runs[0].results.summaries]:
        rows = [next(s for s in r.results.summaries if s.condition == condition)
                for r in output.runs]  # fmt: skip
        color, label = _color(condition), LABELS.get(condition, condition)
        mean = np.array([1e3 * s.closest_distance_mean for s in rows])
        low = mean - np.array([1e3 * s.closest_distance_ci_low for s in rows])
        high = np.array([1e3 * s.closest_distance_ci_high for s in rows]) - mean
        axes[0].errorbar(speeds, mean, yerr=[low, high], color=color, marker="o", capsize=2,
                         label=label)  # fmt: skip
        axes[1].errorbar(speeds, [s.max_force_mean for s in rows],
                         yerr=[s.max_force_std for s in rows], color=color, marker="o",
                         capsize=2)  # fmt: skip
        axes[2].plot(speeds, [100 * s.collisions / s.trials for s in rows], color=color,
                     marker="o")  # fmt: skip
    axes[0].set_ylabel("closest distance of any geom [mm]")
    axes[1].set_ylabel("max TCP force [N] (± std)")
    axes[2].set_ylabel("trials with a contact [%]")
    for ax in axes:
        ax.set_xlabel("speed of the reach [m/s]")
        ax.set_xscale("log", base=2)
        ax.set_xticks(speeds, [f"{v:g}" for v in speeds])
    axes[2].set_ylim(-5, 105)
    axes[0].legend(fontsize=7, frameon=False)
    fig.tight_layout()
    return save_figure(fig, out, "panda_moving_speeds")


def write_moving_panda(
    output: MovingPandaResults, out: Path, command: str = "", video: Any = None,
    progress: Progress | None = None,
) -> dict[str, Path]:  # fmt: skip
    """Write the report, the records, the per-speed tables, the figures (and the MP4)."""
    from ..panda.report import markdown_table as panda_table
    from ..panda.report import results_record

    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    figures = distance_figure(output, out) + speed_figure(output, out)
    files["distance"], files["speeds"] = figures[0], figures[2]
    for run in output.runs:
        path = out / f"panda_table_{run.speed:g}.md"
        path.write_text(panda_table(run.results), encoding="utf-8")
        files[f"table_{run.speed:g}"] = path
    if video is not None:
        from ..panda.video import render_video

        path = Path(video) if Path(video).is_absolute() else out / video
        files["video"] = render_video(output.runs[-1].results, path, progress=progress)
    claims = moving_panda_claims(output)
    scene = output.scene
    lines = [
        scene.description,
        "",
        f"Reach speeds {', '.join(f'{r.speed:g}' for r in output.runs)} m/s; "
        f"{output.trials} trials per condition and speed (seed {output.seed}); each trial "
        "shifts the reach in time by U(-0.1, 0.1) s and the start by the scene's jitter, "
        "the same in every condition and at every speed. The controllers see the forearm "
        "only through ObstacleSet.update_from_mujoco (docs/moving_obstacles.md).",
        "",
        *speed_table(output),
        "",
        *(f"![{p.stem}]({p.name})" for p in figures if p.suffix == ".png"),
    ]
    if "video" in files:
        lines += ["", f"Video of the first trial at {output.runs[-1].speed:g} m/s: "
                      f"`{files['video'].name}`."]  # fmt: skip
    timing = [r.results.timing for r in output.runs]
    steps = sum(t.steps for t in timing)
    loops = sum(t.wall_time for t in timing)
    simulated = sum(t.simulated_time for t in timing)
    per_step = 1e6 * sum(t.controller_time for t in timing) / max(steps, 1)
    lines += [
        "",
        f"Wall time {output.elapsed:.1f} s with {output.workers} worker process(es); "
        f"simulation loops {loops:.1f} s (summed over the workers) for "
        f"{simulated:.0f} s simulated ({simulated / max(loops, 1e-9):.1f}x real time); torque "
        f"law and tracking {per_step:.0f} us per step.",
    ]
    size = (
        f"seed {output.seed}; {output.trials} trials per condition and speed; "
        f"{output.workers} worker process(es)"
    )
    report = Report(
        title=scene.title + " (beyond the paper)",
        provenance=[
            *provenance(command, now()),
            f"{size}; total wall time {output.elapsed:.1f} s",
        ],
        claims=[claims],
        sensitivity=[],
        readings=[],
        sections=[Section("The reach at three speeds", lines)],
        parameters=[
            Section(f"{scene.name} ({scene.source})", ["```toml", scene.to_toml().rstrip(), "```"])
        ],
        record={
            "speeds": {f"{r.speed:g}": results_record(r.results) for r in output.runs},
            "elapsed_s": output.elapsed,
        },
    )
    files["report"] = write_report(report, out)
    files["summary"] = out / "summary.json"
    return files


def text_summary(output: MovingPandaResults) -> str:
    """The table for the console."""
    rows = ["reach  condition             closest geom [mm]   contacts   max force [N]"]
    for run in output.runs:
        for s in run.results.summaries:
            rows.append(
                f"{run.speed:>4g}   {s.condition:<20}  {1e3 * s.geom_distance_mean:7.1f} ± "
                f"{1e3 * s.geom_distance_std:4.1f}     {s.collisions:>2}/{s.trials:<3}   "
                f"{s.max_force_mean:6.1f}"
            )
    return "\n".join(rows)


__all__ = [
    "PANDA_SPEEDS",
    "MovingPandaResults",
    "SpeedRun",
    "moving_panda_claims",
    "reach_at_speed",
    "run_moving_panda",
    "speed_table",
    "text_summary",
    "write_moving_panda",
]
