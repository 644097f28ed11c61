"""Your own plant through ``simulate``: a point mass with drag and saturated actuators.

Anything with ``dt``, ``dimension`` and ``step(x, xdot, force) -> (x, xdot)`` on batches
is a ``Plant``; ``simulate`` then runs its general loop (your ``step`` once per period)
with the same noise, impulses and records as for the built-in point mass.

    python examples/custom_plant.py [--agents 500]
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_avoid as pa


class SaturatedPointMass:
    """``m xddot = clip(force, +-limit) - c xdot``, semi-implicit Euler; any dimension."""

    dimension = None

    def __init__(self, mass: float, drag: float, limit: float, dt: float) -> None:
        self.mass, self.drag, self.limit, self.dt = mass, drag, limit, dt

    def step(self, x: np.ndarray, xdot: np.ndarray, force: np.ndarray):
        norm = np.linalg.norm(force, axis=-1, keepdims=True)
        applied = force * np.minimum(1.0, self.limit / np.maximum(norm, 1e-12))
        xdot = xdot + self.dt * (applied - self.drag * xdot) / self.mass
        return x + self.dt * xdot, xdot


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=500)
    args = parser.parse_args()

    obstacles = pa.ObstacleSet(
        [
            pa.Cuboid([-1.0, 2.0], [0.6, 4.0], margin=0.15),
            pa.Cuboid([1.0, -2.0], [0.5, 4.0], margin=0.15),
        ]
    )
    ds = pa.ModulationAvoider(pa.LinearAttractor([2.5, -1.0], max_speed=1.0), obstacles)
    plant = SaturatedPointMass(mass=1.0, drag=0.5, limit=60.0, dt=0.02)
    starts = np.tile([-2.5, 1.0], (args.agents, 1))
    for name, controller in {
        "velocity-preserving": pa.VelocityPreservingController(40.0, 5.0),
        "obstacle-aware": pa.ObstacleAwareController(obstacles, 50.0, 40.0, 5.0),
    }.items():
        run = pa.simulate(
            controller, ds, plant, starts, steps=400, velocity_noise=0.5, seed=0,
            store_states=False,
        )  # fmt: skip
        closest = run.distance.min(axis=0)
        print(
            f"{name:<20} velocity noise 0.5 m/s: mean closest distance {closest.mean():+.3f} m, "
            f"{np.mean(closest < 0):.0%} of {args.agents} runs collide"
        )


if __name__ == "__main__":
    main()
