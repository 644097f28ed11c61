"""Command-line interface: ``passive-avoid <command>``.

* ``reproduce``: every built-in scene of the paper, report + figures + data;
* ``run SCENE.toml``: one scene file, same outputs;
* ``check-gains``: the discrete-time bound verdict and the paper's recommended gains;
* ``panda``: the paper's Franka Panda experiment in MuJoCo (needs ``[sim]``);
* ``verify``: the paper's guarantees as executable checks, with a report;
* ``demo``: the qualitative scene, printed (a ten-second smoke test).
"""

from __future__ import annotations

import argparse
import shlex
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import __version__
from .exceptions import PassiveAvoidError


def _progress_bar(total: int, description: str):
    from tqdm import tqdm

    return tqdm(
        total=total,
        desc=f"{description:<16}",
        unit="step",
        mininterval=0.5,
        file=sys.stderr,
        leave=True,
        dynamic_ncols=True,
    )


def _stderr_line(message: str) -> None:
    print(f"  {message}", file=sys.stderr)


def _require_matplotlib() -> None:
    try:
        import matplotlib  # noqa: F401
    except ImportError as error:  # pragma: no cover - depends on the installation
        raise SystemExit(
            "passive-avoid: figures need matplotlib; install it with "
            '`pip install "passive-avoid[plot]"`'
        ) from error


def _run_scenes(scene_refs: Sequence[str | Path], args: argparse.Namespace) -> int:
    from .experiments import figures, run_scene, total_steps
    from .experiments.report import write_outputs
    from .scenes import load_scene

    _require_matplotlib()
    started = time.perf_counter()
    out = Path(args.out)
    figure_dir = out / "figures"
    results, written = [], {}
    scenes = [load_scene(ref) for ref in scene_refs]
    print(
        f"passive-avoid {__version__}: the first run after installation compiles the kernels "
        "before the first bar moves (about a minute, once; then cached)",
        file=sys.stderr,
    )
    for scene in scenes:
        with _progress_bar(total_steps(scene, args.epochs), scene.name) as bar:
            result = run_scene(scene, epochs=args.epochs, seed=args.seed, progress=bar.update)
        results.append(result)
        written[scene.name] = figures.scene_figures(result, figure_dir)
    written["analysis"] = figures.passivity_figure(figure_dir) + figures.damping_basis_figure(
        figure_dir
    )
    sections: list[str] = []
    extra: dict = {}
    extra_claims = []
    if getattr(args, "robot", False):
        from .experiments.robot import run_robot

        print("robot arm (MuJoCo): 3 conditions x trials", file=sys.stderr)
        section, summary, extra_claims = run_robot(out, args.seed, progress=_stderr_line)
        sections.append(section)
        extra.update(summary)
        if not extra_claims:
            print("  skipped: " + section.splitlines()[2], file=sys.stderr)
    elapsed = time.perf_counter() - started
    command = "passive-avoid " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    report = write_outputs(
        results,
        out,
        command=command,
        seed=args.seed,
        epochs=args.epochs,
        elapsed=elapsed,
        figures=written,
        extra_sections=sections,
        extra_summary=extra,
        extra_claims=extra_claims,
    )
    from .experiments.claims import check_claims

    claims = [c for r in results for c in check_claims(r)] + extra_claims
    print(
        f"\nwrote {report} ({len(claims)} claims: "
        f"{sum(c.holds is True for c in claims)} hold, "
        f"{sum(c.holds is False for c in claims)} do not) in {elapsed:.1f} s"
    )
    for claim in claims:
        mark = {True: "holds", False: "FAILS", None: "n/a  "}[claim.holds]
        print(f"  [{mark}] {claim.experiment}: {claim.paper}")
    return 0


def _reproduce(args: argparse.Namespace) -> int:
    from .scenes import BUILTIN_SCENES

    names = list(BUILTIN_SCENES)
    choices = [*names, "panda"]
    if args.only:
        unknown = sorted(set(args.only) - set(choices))
        if unknown:
            raise SystemExit(
                f"passive-avoid: --only: unknown experiment(s) {', '.join(unknown)}; "
                f"choose from {', '.join(choices)}"
            )
        names = [n for n in names if n in args.only]
    args.robot = not args.only or "panda" in args.only
    return _run_scenes(names, args)


def _run(args: argparse.Namespace) -> int:
    return _run_scenes([args.scene], args)


def _check_gains(args: argparse.Namespace) -> int:
    from .analysis import discrete_stability, recommended_gains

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
    from .verify import DEFAULT_SCENES, verify, write_report

    started = time.perf_counter()
    scenes = args.scenes or list(DEFAULT_SCENES)
    verification = verify(
        scenes,
        samples=args.samples,
        seed=args.seed,
        progress=lambda name: print(f"verifying {name} ...", file=sys.stderr),
    )
    command = "passive-avoid " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    path = write_report(verification, Path(args.out), command)
    results = verification.results
    print(
        f"wrote {path}: {len(results)} checks, {len(verification.unexpected)} unexpected "
        f"({time.perf_counter() - started:.1f} s)"
    )
    for r in results:
        flag = "ok " if r.as_expected else "!! "
        print(f"  {flag}{r.outcome:<5} (expected {r.expected:<5}) {r.check}: {r.subject}")
    return 0 if not verification.unexpected else 1


def _demo(args: argparse.Namespace) -> int:
    from .experiments import run_scene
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
        "--out", default=default_out, help=f"output folder (default {default_out})"
    )
    parser.add_argument(
        "--epochs", type=int, default=10, help="runs per noise level (default 10, the paper's)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the noise (default 0)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="passive-avoid",
        description="Passive obstacle-aware control to follow desired velocities "
        "(Huber et al., RA-L 2024).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    reproduce = commands.add_parser(
        "reproduce",
        help="run the paper's evaluation: report, figures, data",
        description="Run every built-in scene of the paper and write DIR/report.md, "
        "DIR/figures/*.png|svg, DIR/data/*.csv and DIR/summary.json.",
    )
    _add_outputs(reproduce, "results")
    reproduce.add_argument(
        "--only",
        nargs="+",
        metavar="NAME",
        help="run only these experiments (scene names, or 'panda')",
    )
    reproduce.set_defaults(handler=_reproduce)

    run = commands.add_parser(
        "run",
        help="run one scene file (TOML)",
        description="Run one scene file; same outputs as reproduce.",
    )
    run.add_argument("scene", help="path to a scene .toml file, or a built-in scene name")
    _add_outputs(run, "results")
    run.set_defaults(handler=_run)

    gains = commands.add_parser(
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

    check = commands.add_parser(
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
        help="scene files or built-in names (default: the paper's scenes)",
    )
    check.add_argument("--samples", type=int, default=2000, help="states sampled per scene")
    check.add_argument("--seed", type=int, default=0, help="seed of the sampling")
    check.add_argument("--out", default="results/verify", help="output folder")
    check.set_defaults(handler=_verify)

    from .plants.panda import cli as panda_cli

    panda = commands.add_parser("panda", help=panda_cli.HELP, description=panda_cli.DESCRIPTION)
    panda_cli.add_arguments(panda)
    panda.set_defaults(handler=panda_cli.run)

    demo = commands.add_parser("demo", help="print the qualitative scene for both controllers")
    demo.set_defaults(handler=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except PassiveAvoidError as error:
        print(f"passive-avoid: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
