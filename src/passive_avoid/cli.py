"""Command-line interface: ``passive-avoid <command>``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from . import __version__


def _demo(args: argparse.Namespace) -> int:
    """Simulate the paper's qualitative scene (SPEC 8) for both controllers."""
    from . import (
        Cuboid,
        Impulse,
        LinearAttractor,
        ModulationAvoider,
        ObstacleAwareController,
        ObstacleSet,
        PointMass,
        VelocityPreservingController,
        simulate,
    )

    obstacles = ObstacleSet(
        [
            Cuboid([0, 0], [0.6, 0.6], margin=0.15),
            Cuboid([0, 1.5], [0.5, 0.5], margin=0.15),
            Cuboid([1.0, 0.2], [0.3, 0.3], margin=0.15),
        ]
    )
    ds = ModulationAvoider(LinearAttractor([2.5, 0.5], gain=4.0, max_speed=2.0), obstacles)
    plant = PointMass(1.0, 0.01)
    starts = np.array([(-2.2, 0.5), (-2.2, 1.8), (-2.2, -0.8)])
    kick = Impulse(100, np.array([[700.0, -700.0], [700.0, 350.0], [700.0, -700.0]]))
    controllers = {
        "velocity-preserving": VelocityPreservingController(100, 20),
        "obstacle-aware": ObstacleAwareController(obstacles, 200, 100, 20, 3.0),
    }
    print("Qualitative scene (dt 0.01 s, 400 steps): minimum distance to the inflated")
    print("surface [m] per start; negative means a collision.\n")
    print(f"{'controller':<22}{'toward lone box':>17}{'into the gap':>14}{'away':>8}")
    for name, controller in controllers.items():
        result = simulate(controller, ds, plant, starts, steps=400, impulses=[kick],
                          obstacles=obstacles)  # fmt: skip
        d = result.distance.min(axis=0)
        print(f"{name:<22}{d[0]:>17.3f}{d[1]:>14.3f}{d[2]:>8.3f}")
    undisturbed = simulate(controllers["obstacle-aware"], ds, plant, starts, steps=400)
    d = undisturbed.distance.min(axis=0)
    print(f"{'undisturbed':<22}{d[0]:>17.3f}{d[1]:>14.3f}{d[2]:>8.3f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="passive-avoid",
        description="Passive obstacle-aware control to follow desired velocities "
        "(Huber et al., RA-L 2024).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    demo = commands.add_parser("demo", help="simulate the qualitative scene for both controllers")
    demo.set_defaults(handler=_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    return int(args.handler(args))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
