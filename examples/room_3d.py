"""A 3-D room: walls (a Boundary), a table top, a person's forearm (a capsule), a pole (a
cylinder) and a scanned object (a point cloud), and both controllers crossing it.

The agent starts at one end of the room and goes to the other, past the forearm, under
which it is pushed halfway. Prints the closest distance of each controller to every
obstacle; ``--out DIR`` also writes ``DIR/room_3d.png`` (needs matplotlib).

    python examples/room_3d.py [--agents 20] [--seed 0] [--out docs]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import passive_avoid as pa

NAMES = ("room", "table", "forearm", "pole", "scan")


def build_scene(seed: int) -> pa.ObstacleSet:
    rng = np.random.default_rng(seed)
    room = pa.Boundary(pa.Cuboid([0.0, 0.0, 1.25], [4.0, 3.0, 2.5], margin=0.1,
                                 distance_scaling=0.3), margin=0.05)  # fmt: skip
    table = pa.Cuboid([0.2, -0.9, 0.72], [1.2, 0.8, 0.06], margin=0.05, distance_scaling=0.3)
    forearm = pa.Capsule([-0.2, 0.1, 1.0], [0.25, 0.35, 1.15], 0.05, margin=0.05,
                         distance_scaling=0.3)  # fmt: skip
    pole = pa.Cylinder([0.9, 0.5, 1.0], [0.0, 0.0, 1.0], 0.06, 1.0, margin=0.05,
                       distance_scaling=0.3)  # fmt: skip
    # a scanned object: points on a 0.25 m ball, as a depth camera would return them
    directions = rng.standard_normal((2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    scan = pa.PointCloud([-0.9, -0.2, 1.1] + 0.25 * directions, radius=0.01, margin=0.05,
                         distance_scaling=0.3)  # fmt: skip
    return pa.ObstacleSet([room, table, forearm, pole, scan])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()

    obstacles = build_scene(args.seed)
    ds = pa.ModulationAvoider(pa.LinearAttractor([1.6, 0.9, 1.2], max_speed=0.5), obstacles)
    dt = 0.01
    plant = pa.PointMass(mass=2.0, dt=dt)
    rng = np.random.default_rng(args.seed)
    starts = np.array([-1.6, -0.1, 1.05]) + 0.03 * rng.standard_normal((args.agents, 3))
    push = pa.Impulse(150, np.array([0.0, 0.0, 100.0]))  # up, toward the forearm, 0.01 s
    controllers = {
        "obstacle-aware": pa.ObstacleAwareController(obstacles, 320.0, 128.0, 32.0),
        "velocity-preserving": pa.VelocityPreservingController(128.0, 32.0),
    }
    print(f"{args.agents} agents, 3-D room with {len(obstacles)} obstacles "
          f"({', '.join(type(o).__name__ for o in obstacles)})")  # fmt: skip
    runs = {}
    for name, controller in controllers.items():
        run = pa.simulate(controller, ds, plant, starts, steps=1000, obstacles=obstacles,
                          impulses=[push], seed=args.seed)  # fmt: skip
        runs[name] = run
        closest = obstacles.distance(run.position).min(axis=(0, 1))
        pairs = zip(NAMES, closest, strict=True)
        listed = ", ".join(f"{n} {1000 * d:+.0f} mm" for n, d in pairs)
        reached = np.mean(np.linalg.norm(run.final_position - [1.6, 0.9, 1.2], axis=1) < 0.05)
        print(f"{name}: closest distance per obstacle: {listed}; reached {100 * reached:.0f}%")
    if args.out is not None:
        plot(obstacles, runs, args.out)


def plot(obstacles: pa.ObstacleSet, runs: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure = plt.figure(figsize=(9, 5))
    axes = figure.add_subplot(projection="3d")
    _, _, forearm, pole, scan = list(obstacles)
    axes.plot(*np.array([forearm.start, forearm.end]).T, lw=8, color="tab:brown", alpha=0.6)
    axes.plot(*np.array([pole.center - pole.axis, pole.center + pole.axis]).T, lw=5,
              color="tab:gray")  # fmt: skip
    corners = np.array([[x, y, 0.75] for x in (-0.4, 0.8) for y in (-1.3, -0.5)])
    axes.plot_trisurf(corners[:, 0], corners[:, 1], corners[:, 2], color="tan", alpha=0.5)
    points = scan.points[::5]
    axes.scatter(*points.T, s=1, color="tab:green", alpha=0.4)
    for (name, run), color in zip(runs.items(), ("tab:blue", "tab:red"), strict=True):
        for agent in range(min(5, run.position.shape[1])):
            axes.plot(*run.position[:, agent].T, color=color, lw=1,
                      label=name if agent == 0 else None)  # fmt: skip
    axes.set(xlim=(-2, 2), ylim=(-1.5, 1.5), zlim=(0, 2.5), xlabel="x [m]", ylabel="y [m]",
             zlabel="z [m]", title="Room, table, forearm, pole, cloud")  # fmt: skip
    axes.legend(loc="upper left")
    out.mkdir(parents=True, exist_ok=True)
    figure.savefig(out / "room_3d.png", dpi=110, bbox_inches="tight")
    print(f"wrote {out / 'room_3d.png'}")


if __name__ == "__main__":
    main()
