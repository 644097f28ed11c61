"""A 3-D scene of your own: a box, an ellipsoid and a rotated slab between start and goal.

Both controllers follow the same obstacle-avoiding velocity; a push toward the box halfway
shows the difference. Prints the closest distance of each controller to the surfaces.

    python examples/scene_3d.py [--agents 200] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

import passive_avoid as pa


def build_scene() -> tuple[pa.ObstacleSet, pa.ModulationAvoider]:
    tilt = [np.cos(np.pi / 8), 0.0, np.sin(np.pi / 8), 0.0]  # quaternion (w, x, y, z)
    obstacles = pa.ObstacleSet(
        [
            pa.Cuboid([0.0, 0.0, 0.0], [0.6, 0.6, 0.6], margin=0.1),
            pa.Ellipsoid([1.2, 0.8, 0.3], [0.3, 0.5, 0.3], margin=0.1),
            pa.Cuboid([-1.2, -0.6, 0.0], [0.2, 1.2, 0.8], rotation=tilt, margin=0.05),
        ]
    )
    goal = pa.LinearAttractor([2.5, 0.2, 0.2], gain=1.0, max_speed=1.0)
    return obstacles, pa.ModulationAvoider(goal, obstacles)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    obstacles, ds = build_scene()
    plant = pa.PointMass(mass=1.0, dt=0.01)
    rng = np.random.default_rng(args.seed)
    starts = np.array([-2.5, 0.0, 0.0]) + 0.1 * rng.standard_normal((args.agents, 3))
    push = pa.Impulse(120, np.array([0.0, 0.0, -150.0]))  # one step of 150 N downward
    controllers = {
        "velocity-preserving": pa.VelocityPreservingController(s_follow=100, s_compliant=20),
        "obstacle-aware": pa.ObstacleAwareController(
            obstacles, s_obstacle=200, s_follow=100, s_compliant=20, gamma_critical=3.0
        ),
    }
    print(f"{args.agents} agents, 3-D, {len(obstacles)} obstacles, seed {args.seed}")
    for name, controller in controllers.items():
        run = pa.simulate(
            controller, ds, plant, starts, steps=900, impulses=[push], velocity_noise=0.1,
            seed=args.seed, store_states=False,
        )  # fmt: skip
        closest = run.distance.min(axis=0)
        reached = np.linalg.norm(run.final_position - goal_of(ds), axis=1) < 0.05
        print(
            f"  {name:<20} closest distance: mean {closest.mean():+.3f} m, worst "
            f"{closest.min():+.3f} m, collided {np.mean(closest < 0):5.1%}, "
            f"reached the goal {reached.mean():5.1%}"
        )


def goal_of(ds: pa.ModulationAvoider) -> np.ndarray:
    return ds.base.attractor


if __name__ == "__main__":
    main()
