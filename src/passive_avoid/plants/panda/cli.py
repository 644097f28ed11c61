"""``passive-avoid panda``: the robot-arm experiment in MuJoCo (tab:evaluation_on_robot_arm).

Wire into the main CLI with::

    from .plants.panda import cli as panda_cli
    panda = commands.add_parser("panda", help=panda_cli.HELP, description=panda_cli.DESCRIPTION)
    panda_cli.add_arguments(panda)
    panda.set_defaults(handler=panda_cli.run)

Importing this module does not import MuJoCo; :func:`run` does, and without the ``[sim]``
extra prints how to install it and returns 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ...exceptions import PassiveAvoidError
from ._deps import INSTALL_HINT, simulation_available

HELP = "simulate the paper's Franka Panda experiment in MuJoCo (needs [sim])"
DESCRIPTION = (
    "Franka Panda passing a cube, pushed toward it (Huber et al., RA-L 2024, sec. V-D): "
    "obstacle-aware vs velocity-preserving vs undisturbed, the paper's table beside "
    "the simulated one, figures and an optional MP4."
)
DEFAULT_OUT = Path("results/panda")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``panda`` options to ``parser``."""
    parser.add_argument(
        "--trials",
        type=int,
        default=None,
        metavar="N",
        help="trials per condition (default: the scene file's, 10)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=None,
        help="seed of the per-trial randomisation (default: the scene file's, 0)",
    )
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output folder (default: {DEFAULT_OUT})",
    )
    parser.add_argument(
        "--video",
        type=Path,
        default=None,
        metavar="PATH.mp4",
        help="also render an MP4 (needs [video]; relative paths go into --out)",
    )
    parser.add_argument(
        "--scene",
        type=Path,
        default=None,
        metavar="FILE.toml",
        help="scene file (default: the packaged panda_scene.toml)",
    )
    parser.add_argument("--quiet", action="store_true", help="no per-trial progress lines")


def run(args: argparse.Namespace) -> int:
    """Run the experiment, print the table, write the outputs; 0 on success."""
    if not simulation_available():
        print(
            f"passive-avoid panda: MuJoCo or example-robot-data missing: {INSTALL_HINT}",
            file=sys.stderr,
        )
        return 2
    from .config import load_scene
    from .experiment import run_experiment
    from .report import text_table

    if args.video is not None and args.video.suffix.lower() != ".mp4":
        print(
            f"passive-avoid panda: --video: expected a .mp4 path, got {args.video}",
            file=sys.stderr,
        )
        return 2
    try:
        scene = load_scene(args.scene)
        results = run_experiment(
            trials=args.trials,
            seed=args.seed,
            out_dir=args.out,
            progress=None if args.quiet else print,
            scene=scene,
            video=args.video,
        )
    except (PassiveAvoidError, ValueError) as error:
        print(f"passive-avoid panda: {error}", file=sys.stderr)
        return 2
    print()
    print(text_table(results))
    for kind, path in results.files.items():
        print(f"  {kind:<15} {path}")
    return 0
