"""Command-line interface: ``passive-avoid <command>``.

* ``reproduce``: every built-in experiment of the paper, report + figures + data, and the
  studies beyond the paper (moving obstacles), each in its own section;
* ``run SCENE``: one scene file (point-mass or Panda), same outputs;
* ``panda``: the Franka Panda experiments in MuJoCo (needs ``[sim]``): ``--experiment
  paper`` (the paper's), ``whole-arm`` (a link at risk) or ``moving`` (a forearm reaching
  in), the last two beyond the paper;
* ``check-gains``: the discrete-time bound verdict and the paper's recommended gains;
* ``verify``: the paper's guarantees as executable checks, with a report;
* ``compare``: five controllers head to head (velocity-preserving, obstacle-aware, the
  authors' formula, a CBF filter, an energy tank), report + figure + data;
* ``sweep NAME_OR_FILE``: a parameter sweep on Dask, resumable (needs ``[sweep]``);
* ``demo``: the qualitative scene, printed (a ten-second smoke test).

Every error a user can cause (a bad argument, a bad scene file, an unwritable ``--out``) is
one line on stderr and exit status 2; outputs are written into a staging folder that
replaces ``--out`` only when the run completes.
"""

from __future__ import annotations

import argparse
import contextlib
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .. import __version__
from ..exceptions import InvalidParameterError, PassiveAvoidError
from .workers import progress_bar, worker_count, worker_pool

PROG = "passive-avoid"
#: Runs per noise level of ``reproduce`` and ``run`` (the paper's protocol is 10).
DEFAULT_EPOCHS = 1000


class _Parser(argparse.ArgumentParser):
    """argparse, with its errors as one line and exit status 2 (no usage dump)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _count(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value

    return parse


def _stderr_line(message: str) -> None:
    print(f"  {message}", file=sys.stderr)


def _command_line() -> str:
    return f"{PROG} " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _require_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError as error:  # pragma: no cover - depends on the installation
        raise InvalidParameterError(
            'figures need matplotlib; install it with `pip install "passive-avoid[plot]"`'
        ) from error


def _run_scenes(
    scenes: list[Any],
    args: argparse.Namespace,
    robot: Any = None,
    *,
    reproduction: bool = False,
    whole_arm: Any = None,
    moving: bool = False,
) -> int:
    """Run point-mass scenes (and the Panda scene ``robot``, and the whole-arm Panda scene
    ``whole_arm``) into ``args.out``: figures, data, the paper's claims where they apply,
    the sensitivity re-runs, the claims beyond the paper, the report; ``moving``: also the
    moving-obstacle study (beyond the paper, its own section)."""
    from . import run_scene, total_steps
    from .claims import has_claims
    from .point_mass import figures
    from .point_mass.report import build_report, write_data
    from .point_mass.sensitivity import QUICK_EPOCHS, run_sensitivity
    from .reporting.outputs import staged_directory
    from .reporting.report import write_report
    from .reporting.verdicts import Verdict, count_verdicts
    from .robot import QUICK_DURATION, run_robot

    _require_matplotlib()
    started = time.perf_counter()
    mode = args.sensitivity
    rerun_epochs = args.epochs if mode == "full" else min(args.epochs, QUICK_EPOCHS)
    size = f"point mass {rerun_epochs} epochs per noise level"
    if robot is not None:
        size += (
            ", robot the scene's trials"
            if mode == "full"
            else f", robot trials of {QUICK_DURATION:g} s"
        )
    with contextlib.ExitStack() as stack:
        out = stack.enter_context(staged_directory(args.out))
        pool = 1  # the Panda experiments' conditions: in worker processes, one pool for all
        if (robot is not None and not isinstance(robot, str)) or whole_arm is not None:
            if worker_count(args.workers) > 1:
                pool = stack.enter_context(worker_pool(args.workers))
        figure_dir = out / "figures"
        results, written, choices = [], {}, []
        for scene in scenes:
            with progress_bar(total_steps(scene, args.epochs), scene.name, "step") as bar:
                result = run_scene(scene, epochs=args.epochs, seed=args.seed, progress=bar.update)
            results.append(result)
            written[scene.name] = figures.scene_figures(result, figure_dir)
            if mode != "off" and has_claims(scene.name):
                choices += run_sensitivity(result, rerun_epochs, args.seed, _stderr_line)
        section = None
        if robot is not None:
            print("robot arm (MuJoCo): conditions x trials", file=sys.stderr)
            section = run_robot(
                robot, out, args.seed, _stderr_line, sensitivity=mode, workers=pool
            )
            if not section.claims:
                print("  skipped: " + section.lines[0], file=sys.stderr)
        beyond, extra_sections, extra_record = [], [], {}
        if whole_arm is not None:
            from .panda.whole_arm import run_whole_arm

            print("whole-arm avoidance (MuJoCo): conditions x trials", file=sys.stderr)
            claim_section, part, extra_record = run_whole_arm(
                whole_arm, out, args.seed, _stderr_line, workers=pool
            )
            beyond, extra_sections = [claim_section], [part]
        study = None
        if moving:
            from .moving import run_moving_study
            from .moving import total_steps as moving_steps
            from .moving.report import add_to_report, study_report
            from .moving.study import load_study_scene

            moving_scene = load_study_scene()
            with progress_bar(moving_steps(moving_scene), moving_scene.name, "step") as bar:
                moving_result = run_moving_study(
                    moving_scene, epochs=args.epochs, seed=args.seed, progress=bar.update
                )
            study = study_report(moving_result, out)
            beyond.append(study.claims)
            extra_sections.append(study.section)
        write_data(results, out)
        elapsed = time.perf_counter() - started
        report = build_report(
            results,
            command=_command_line(),
            seed=args.seed,
            epochs=args.epochs,
            elapsed=elapsed,
            figures=written,
            choices=choices,
            sensitivity=mode,
            sensitivity_size=size,
            robot=section,
            robot_scene=robot,
            beyond=beyond,
            extra_sections=extra_sections,
            reproduction=reproduction,
        )
        report.record.update(extra_record)
        if study is not None:
            alone = not scenes and robot is None and whole_arm is None
            report = add_to_report(report, study, alone=alone)
        path = write_report(report, out)
    claims = [c for s in report.claims for c in s.claims]
    if not claims:
        print(f"\nwrote {args.out / path.name} in {elapsed:.1f} s")
        return 0
    counts = count_verdicts(claims)
    print(
        f"\nwrote {args.out / path.name} in {elapsed:.1f} s: {counts.total} claims, "
        f"{counts.holds} hold, {counts.fails} fail, {counts.inconclusive} inconclusive"
    )
    marks = {Verdict.HOLDS: "holds", Verdict.FAILS: "FAILS", Verdict.INCONCLUSIVE: "inconclusive"}
    for claim in claims:
        depends = f" [depends on {'; '.join(claim.depends_on)}]" if claim.depends_on else ""
        print(f"  [{marks[claim.verdict]:<12}] {claim.experiment}: {claim.quote}{depends}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from ..robots.panda import simulation_available
    from .moving import MOVING_SCENE
    from .scenes import BUILTIN_SCENES, PANDA_SCENE, PANDA_WHOLE_ARM_SCENE, load_scene

    panda_scenes = (PANDA_SCENE, PANDA_WHOLE_ARM_SCENE)
    choices = [*BUILTIN_SCENES, *panda_scenes, MOVING_SCENE]
    names = list(BUILTIN_SCENES)
    if args.only:
        unknown = sorted(set(args.only) - set(choices))
        if unknown:
            raise InvalidParameterError(
                f"--only: unknown experiment(s) {', '.join(unknown)}; "
                f"choose from {', '.join(choices)}"
            )
        names = [n for n in names if n in args.only]
    wants_robot = not args.only or PANDA_SCENE in args.only
    robot = PANDA_SCENE if wants_robot else None
    if robot is not None and simulation_available():
        robot = load_scene(PANDA_SCENE)
    whole_arm = None  # beyond the paper; needs the simulator (the Panda section says so)
    if (not args.only or PANDA_WHOLE_ARM_SCENE in args.only) and simulation_available():
        whole_arm = load_scene(PANDA_WHOLE_ARM_SCENE)
    moving = not args.only or MOVING_SCENE in args.only
    scenes = [load_scene(n) for n in names]
    return _run_scenes(scenes, args, robot, reproduction=True, whole_arm=whole_arm, moving=moving)


def _run(args: argparse.Namespace) -> int:
    from .scenes import PandaScene, load_scene

    scene = load_scene(args.scene)
    if isinstance(scene, PandaScene):
        return _run_scenes([], args, scene)
    return _run_scenes([scene], args)


def _panda(args: argparse.Namespace) -> int:
    from ..robots.panda._deps import INSTALL_HINT, simulation_available

    if not simulation_available():
        raise InvalidParameterError(f"panda: MuJoCo or example-robot-data missing: {INSTALL_HINT}")
    if args.video is not None and args.video.suffix.lower() != ".mp4":
        raise InvalidParameterError(f"--video: expected a .mp4 path, got {args.video}")
    if args.rerun is not None and args.experiment == "moving":
        raise InvalidParameterError("--rerun: not available for --experiment moving")
    if args.rerun is not None and args.rerun.suffix.lower() != ".rrd":
        raise InvalidParameterError(f"--rerun: expected a .rrd path, got {args.rerun}")
    if args.rerun is not None:
        from .panda.recording import require_rerun

        require_rerun()
    from .panda.experiment import run_experiment
    from .panda.report import text_table
    from .reporting.outputs import staged_directory
    from .scenes import PANDA_EXPERIMENTS, PandaScene, load_scene

    experiment = "paper" if args.experiment is None else args.experiment
    if experiment not in PANDA_EXPERIMENTS:
        raise InvalidParameterError(
            f"--experiment: expected one of {', '.join(PANDA_EXPERIMENTS)}, got {experiment!r}"
        )
    if args.scene is not None and args.experiment is not None:
        raise InvalidParameterError("--scene: give either --scene or --experiment, not both")
    scene = load_scene(PANDA_EXPERIMENTS[experiment] if args.scene is None else args.scene)
    if args.out is None:
        from .reporting.outputs import check_output_dir

        folder = "panda" if args.scene is not None else PANDA_EXPERIMENTS[experiment]
        args.out = check_output_dir(Path("results") / folder)
    if not isinstance(scene, PandaScene):
        raise InvalidParameterError(
            f"--scene: {args.scene} is not a Panda scene ([experiment] kind = 'panda')"
        )
    if experiment == "moving" and args.scene is None:
        return _panda_moving(args, scene)
    with staged_directory(args.out) as out:
        video = None
        if args.video is not None:
            video = args.video if args.video.is_absolute() else out / args.video
        rerun = None
        if args.rerun is not None:
            rerun = args.rerun if args.rerun.is_absolute() else out / args.rerun
        results = run_experiment(
            trials=args.trials,
            seed=args.seed,
            out_dir=out,
            progress=None if args.quiet else print,
            scene=scene,
            video=video,
            rerun=rerun,
            workers=args.workers,
        )
    print()
    print(text_table(results))
    for kind, path in results.files.items():
        final = args.out / Path(path).relative_to(out) if Path(path).is_relative_to(out) else path
        print(f"  {kind:<15} {final}")
    return 0


def _panda_moving(args: argparse.Namespace, scene: Any) -> int:
    """``panda --experiment moving``: the forearm's reach at three speeds."""
    from .moving.panda import run_moving_panda, text_summary
    from .reporting.outputs import staged_directory

    with staged_directory(args.out) as out:
        output = run_moving_panda(
            scene, trials=args.trials, seed=args.seed, out_dir=out,
            progress=None if args.quiet else print, video=args.video, command=_command_line(),
            workers=args.workers,
        )  # fmt: skip
    print()
    print(text_summary(output))
    for kind, path in output.files.items():
        final = args.out / Path(path).relative_to(out) if Path(path).is_relative_to(out) else path
        print(f"  {kind:<15} {final}")
    return 0


def _check_gains(args: argparse.Namespace) -> int:
    from ..analysis import discrete_stability, recommended_gains

    gains = [g for g in (args.s_obstacle, args.s_follow, args.s_compliant) if g is not None]
    recommended = recommended_gains(args.mass, args.dt)
    print(
        f"mass {args.mass:g} kg, dt {args.dt:g} s: bound 2 min eig(M) / dt = "
        f"{2 * recommended.s_follow:g} N s/m"
    )
    print(
        f"recommended (appendix): s_obstacle = {recommended.s_obstacle:g} (on the bound: "
        "the error along that direction flips sign without decaying), "
        f"s_follow = {recommended.s_follow:g} (deadbeat), "
        f"s_compliant = {recommended.s_compliant:g} N s/m"
    )
    if not gains:
        return 0
    verdict = discrete_stability(gains, args.mass, args.dt)
    print(
        f"largest damping {verdict.largest_damping:g} N s/m, max |1 - dt s / m| = "
        f"{verdict.spectral_radius:.4g}: "
        + ("stable" if verdict.stable else "UNSTABLE (the velocity error grows every step)")
    )
    return 0 if verdict.stable else 1


def _verify(args: argparse.Namespace) -> int:
    from .reporting.outputs import staged_directory
    from .verify import DEFAULT_SCENES, verify, write_report

    started = time.perf_counter()
    scenes = args.scenes or list(DEFAULT_SCENES)
    if not args.scenes:
        from ..robots.panda import simulation_available
        from .scenes import PANDA_WHOLE_ARM_SCENE

        if simulation_available():  # the whole-arm checks on the Panda
            scenes.append(PANDA_WHOLE_ARM_SCENE)
    verification = verify(
        scenes,
        samples=args.samples,
        seed=args.seed,
        progress=lambda name: print(f"verifying {name} ...", file=sys.stderr),
    )
    with staged_directory(args.out) as out:
        path = write_report(verification, out, _command_line())
    results = verification.results
    print(
        f"wrote {args.out / path.name}: {len(results)} checks, "
        f"{len(verification.unexpected)} unexpected ({time.perf_counter() - started:.1f} s)"
    )
    for r in results:
        flag = "ok " if r.as_expected else "!! "
        print(f"  {flag}{r.outcome:<5} (expected {r.expected:<5}) {r.check}: {r.subject}")
    return 0 if not verification.unexpected else 1


def _compare(args: argparse.Namespace) -> int:
    try:
        import qpsolvers  # noqa: F401
    except ImportError as error:  # pragma: no cover - depends on the installation
        raise InvalidParameterError(
            'compare needs a QP solver; install it with `pip install "passive-avoid[compare]"`'
        ) from error
    _require_matplotlib()
    from .compare import QUICK_EPOCHS, run_compare
    from .reporting.outputs import staged_directory

    epochs = args.epochs if args.epochs is not None else (QUICK_EPOCHS if args.quick else 1000)
    started = time.perf_counter()
    with staged_directory(args.out) as out:
        report = run_compare(
            out, epochs=epochs, seed=args.seed, quick=args.quick, command=_command_line(),
            progress=lambda line: print(f"  {line}", file=sys.stderr),
        )  # fmt: skip
    print(f"wrote {args.out / report.name} in {time.perf_counter() - started:.1f} s")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from .reporting.outputs import check_output_dir
    from .sweep import load_sweep, require_dask, run_sweep

    require_dask()
    _require_matplotlib()
    sweep = load_sweep(args.sweep)
    out = check_output_dir(args.sweep_out or Path("results/sweeps") / sweep.name)
    try:
        run = run_sweep(
            sweep, out, workers=args.workers, scheduler=args.scheduler, command=_command_line()
        )
    except KeyboardInterrupt:
        print(
            f"{PROG}: interrupted; finished tasks are kept in {out / 'tasks'}: "
            "run the same command to resume",
            file=sys.stderr,
        )
        return 130
    for key, error in run.failed:
        print(f"  task {key} failed: {error}", file=sys.stderr)
    summary = (
        f"{run.tasks} tasks: {run.skipped} from earlier runs, {run.computed} computed, "
        f"{len(run.failed)} failed, {run.retried} retried, {run.elapsed:.1f} s"
    )
    if run.failed:
        print(f"{summary}; finished tasks are kept: run the same command to retry the others")
        return 1
    print(f"wrote {run.files.get('report', run.files['csv'])} ({summary})")
    return 0


def _demo(args: argparse.Namespace) -> int:
    from . import run_scene
    from .scenes import load_scene

    scene = load_scene("qualitative")
    result = run_scene(scene)
    print("Qualitative scene (dt 0.01 s, 400 steps): minimum distance to the inflated")
    print("surface [m] per start; negative means a collision.\n")
    labels = scene.start.labels
    print(f"{'controller':<30}" + "".join(f"{label:>26}" for label in labels))
    runs = result.runs
    for spec in scene.controllers:
        for condition in ("disturbed", "undisturbed"):
            mask = runs.where(controller=spec.name, condition=condition)
            values = runs["min_distance"][mask]
            print(
                f"{spec.label + ' ' + condition:<30}"
                + "".join(f"{v:>26.3f}" for v in np.asarray(values, dtype=float))
            )
    return 0


def _add_outputs(parser: argparse.ArgumentParser, default_out: str) -> None:
    parser.add_argument(
        "--out",
        type=Path,
        default=Path(default_out),
        help=f"output folder (default {default_out})",
    )
    parser.add_argument(
        "--epochs",
        type=_count(1),
        default=DEFAULT_EPOCHS,
        help=f"runs per noise level (default {DEFAULT_EPOCHS}, enough for firm verdicts "
        "where the effect allows; 10 is the paper's protocol)",
    )
    parser.add_argument("--seed", type=_count(0), default=0, help="seed of the noise (default 0)")
    parser.add_argument(
        "--sensitivity",
        choices=("quick", "full", "off"),
        default="quick",
        help="re-run the claims under the readings that can flip them: quick (default; "
        "200 epochs, short robot trials), full (the main run's sizes; minutes) or off",
    )
    parser.add_argument(
        "--workers", type=_count(1), default=None, metavar="N",
        help="processes for the Panda experiments' conditions (default: one per core; the "
        "results do not depend on it)",
    )  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog=PROG,
        description="Passive obstacle-aware control to follow desired velocities "
        "(Huber et al., RA-L 2024).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(
        dest="command", required=True, metavar="COMMAND", parser_class=_Parser
    )
    command = commands.add_parser
    reproduce = command(
        "reproduce",
        help="run the paper's evaluation: report, figures, data",
        description="Run every built-in experiment of the paper and write DIR/report.md, "
        "DIR/figures/*.png|svg, DIR/data/*.csv and DIR/summary.json.",
    )
    _add_outputs(reproduce, "results")
    reproduce.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (scene names, 'panda', 'panda_whole_arm' or "
        "'moving_obstacles')",
    )
    reproduce.set_defaults(handler=_reproduce)

    run = command(
        "run",
        help="run one scene file (TOML)",
        description="Run one scene file (point-mass or Panda); same outputs as reproduce.",
    )
    run.add_argument("scene", help="path to a scene .toml file, or a built-in scene name")
    _add_outputs(run, "results")
    run.set_defaults(handler=_run)

    panda = command(
        "panda",
        help="simulate the Franka Panda experiments in MuJoCo (needs [sim])",
        description="--experiment paper: the Panda passing a cube, pushed toward it (Huber "
        "et al., RA-L 2024, sec. V-D): obstacle-aware vs velocity-preserving vs undisturbed "
        "(and whole-arm), the paper's table beside the simulated one. --experiment "
        "whole-arm: the elbow pushed toward a pole beside its path: whole-arm vs TCP-only "
        "obstacle-aware vs velocity-preserving, and both undisturbed motions. Figures, an "
        "optional MP4 and an optional 3-D recording.",
    )
    panda.add_argument(
        "--experiment", default=None, metavar="NAME",
        help="paper (default), whole-arm or moving (a person's forearm reaches in at 0.5, "
        "1 and 2 m/s)",
    )  # fmt: skip
    panda.add_argument(
        "--trials", type=_count(1), default=None, metavar="N",
        help="trials per condition (default: the scene file's, 10)",
    )  # fmt: skip
    panda.add_argument(
        "--seed", type=_count(0), default=None,
        help="seed of the per-trial randomisation (default: the scene file's, 0)",
    )  # fmt: skip
    panda.add_argument(
        "--out", type=Path, default=None, metavar="DIR",
        help="output folder (default: results/panda, results/panda_whole_arm for whole-arm)",
    )  # fmt: skip
    panda.add_argument(
        "--video", type=Path, default=None, metavar="PATH.mp4",
        help="also render an MP4 (needs [video]; relative paths go into --out)",
    )  # fmt: skip
    panda.add_argument(
        "--scene", type=Path, default=None, metavar="FILE.toml",
        help="scene file (default: the experiment's built-in scene)",
    )  # fmt: skip
    panda.add_argument(
        "--rerun", type=Path, default=None, metavar="PATH.rrd",
        help="also write a 3-D recording for the rerun viewer (needs [viz]; relative paths "
        "go into --out)",
    )  # fmt: skip
    panda.add_argument(
        "--workers", type=_count(1), default=None, metavar="N",
        help="processes running the conditions (and speeds) side by side (default: one per "
        "core; the results do not depend on it)",
    )  # fmt: skip
    panda.add_argument("--quiet", action="store_true", help="no per-trial progress lines")
    panda.set_defaults(handler=_panda)

    gains = command(
        "check-gains",
        help="discrete-time stability verdict and recommended gains",
        description="Check damping values against the bound s <= 2 min eig(M) / dt "
        "(the paper's appendix lemma); exit code 1 if they violate it.",
    )
    gains.add_argument("--mass", type=float, required=True, help="(smallest) mass [kg]")
    gains.add_argument("--dt", type=float, required=True, help="control period [s]")
    gains.add_argument("--s-obstacle", type=float, help="damping toward obstacles [N s/m]")
    gains.add_argument("--s-follow", type=float, help="damping along the motion [N s/m]")
    gains.add_argument("--s-compliant", type=float, help="compliant damping [N s/m]")
    gains.set_defaults(handler=_check_gains)

    check = command(
        "verify",
        help="check the paper's guarantees on scenes and write a report",
        description="Passivity, energy balance / BIBO, discrete bound, collision lemma and "
        "continuity checks; writes DIR/verification.md and .json. Exit code 1 if any check "
        "does not come out as expected.",
    )
    check.add_argument(
        "scenes",
        nargs="*",
        metavar="SCENE",
        help="scene files or built-in names (default: the paper's scenes, and the whole-arm "
        "Panda scene with [sim])",
    )
    check.add_argument("--samples", type=_count(1), default=2000, help="states sampled per scene")
    check.add_argument("--seed", type=_count(0), default=0, help="seed of the sampling")
    check.add_argument("--out", type=Path, default=Path("results/verify"), help="output folder")
    check.set_defaults(handler=_verify)

    compare = command(
        "compare",
        help="five controllers head to head: report, figure, data (needs [compare])",
        description="Velocity-preserving, obstacle-aware, the authors' formula, a CBF "
        "safety filter and an energy-tank controller on the qualitative, velocity-noise and "
        "position-noise scenes and the Panda push scene; writes DIR/report.md, "
        "DIR/summary.json, DIR/data/*.csv and DIR/figures/collision_rate.png.",
    )
    compare.add_argument(
        "--quick", action="store_true",
        help="10 epochs per noise level and one Panda trial (under a minute)",
    )  # fmt: skip
    compare.add_argument(
        "--epochs", type=_count(1), default=None, metavar="N",
        help="runs per noise level (default 1000; 10 with --quick)",
    )  # fmt: skip
    compare.add_argument("--seed", type=_count(0), default=0, help="seed of the noise")
    compare.add_argument(
        "--out", type=Path, default=Path("results/compare"), metavar="DIR",
        help="output folder (default results/compare)",
    )  # fmt: skip
    compare.set_defaults(handler=_compare)

    sweep = command(
        "sweep",
        help="run a parameter sweep on Dask, resumable (needs [sweep])",
        description="Run a sweep file (or a shipped sweep: quick, gains, panda-push, damping, "
        "distance-scaling) on a Dask cluster: every finished task is written to DIR/tasks at "
        "once, and the same command with the same --out computes only the missing tasks. "
        "Writes DIR/results.parquet|csv, DIR/report.md and DIR/figures/*.png|svg.",
    )
    sweep.add_argument("sweep", metavar="NAME_OR_FILE", help="a shipped sweep or a sweep file")
    where = sweep.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=_count(1), default=None, metavar="N",
        help="worker processes of a local Dask cluster (default: one per core)",
    )  # fmt: skip
    where.add_argument(
        "--scheduler", default=None, metavar="tcp://HOST:PORT",
        help="use a running Dask scheduler instead of a local cluster",
    )  # fmt: skip
    sweep.add_argument(
        "--out", dest="sweep_out", type=Path, default=None, metavar="DIR",
        help="output folder, resumed if it holds this sweep (default: results/sweeps/NAME)",
    )  # fmt: skip
    sweep.set_defaults(handler=_sweep)

    demo = command("demo", help="print the qualitative scene for both controllers")
    demo.set_defaults(handler=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if getattr(args, "out", None) is not None:
            from .reporting.outputs import check_output_dir

            args.out = check_output_dir(args.out)
        return int(args.handler(args))
    except PassiveAvoidError as error:
        print(f"{PROG}: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"{PROG}: error: {error.strerror or error}: {error.filename or ''}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; earlier outputs are unchanged", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
