"""Time the obstacles of real scenes: a full 3-D control step with 10 mixed obstacles, batched
throughput per shape against boxes, update_from_mujoco, point-cloud queries, inflation.

Run:  python benchmarks/bench_obstacles.py [--quick]

Prints one table (medians; batched: median of 5 runs). Speed claims live here, never in the
unit tests.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import passive_avoid as pa


def timings(function, repeats: int) -> np.ndarray:
    function()
    samples = np.empty(repeats)
    for i in range(repeats):
        start = time.perf_counter_ns()
        function()
        samples[i] = time.perf_counter_ns() - start
    return samples / 1e3


def mixed_scene() -> pa.ObstacleSet:
    return pa.ObstacleSet([
        pa.Boundary(pa.Cuboid([0, 0, 1.25], [4, 3, 2.5], margin=0.1, distance_scaling=0.3)),
        pa.HalfSpace([0, 0, 0.75], [0, 0, 1], distance_scaling=0.3),
        pa.Cuboid([0.2, -0.9, 0.72], [1.2, 0.8, 0.06], margin=0.05, distance_scaling=0.3),
        pa.Capsule([-0.2, 0.1, 1.0], [0.25, 0.35, 1.15], 0.05, margin=0.05),
        pa.Capsule([0.5, -0.3, 1.3], [0.6, -0.1, 1.6], 0.05, margin=0.05),
        pa.Cylinder([0.9, 0.5, 1.0], [0, 0, 1], 0.06, 1.0, margin=0.05),
        pa.Cylinder([-1.0, 0.8, 1.0], [0, 0.2, 1], 0.1, 0.5, margin=0.05),
        pa.Ellipsoid([-0.9, -0.2, 1.1], [0.25, 0.2, 0.3], margin=0.05),
        pa.Cuboid([1.2, -0.5, 1.4], [0.2, 0.3, 0.2], margin=0.05),
        pa.Ellipsoid([0.0, 0.9, 1.8], [0.2, 0.2, 0.2], margin=0.05),
    ])  # fmt: skip


def full_step(obstacles, repeats):
    ds = pa.ModulationAvoider(pa.LinearAttractor([1.6, 0.9, 1.2], max_speed=0.5), obstacles)
    controller = pa.ObstacleAwareController(obstacles, 320.0, 128.0, 32.0)
    plant = pa.PointMass(2.0, 0.002)
    run = pa.simulate(controller, ds, plant, [-1.6, -0.1, 1.05], steps=400)
    states = [(run.position[t, 0].copy(), run.velocity[t, 0].copy()) for t in range(400)]
    index = [0]

    def step():
        x, v = states[index[0]]
        index[0] = (index[0] + 1) % 400
        f = ds(x)
        return plant.step(x, v, controller.force(x, v, f))

    return timings(step, repeats)


def batched(obstacles, points, runs=5):
    ds = pa.ModulationAvoider(pa.LinearAttractor([1.6, 0.9, 1.2], max_speed=0.5), obstacles)
    ds(points[:10])
    rates = []
    for _ in range(runs):
        start = time.perf_counter()
        ds(points)
        rates.append(len(points) / (time.perf_counter() - start))
    return float(np.median(rates)), min(rates), max(rates)


UPDATE_LABEL = "update_from_mujoco, 10 moving mocap geoms (velocities from poses)"


def mujoco_update(repeats):
    """``update_from_mujoco`` as a control loop calls it: every call at a new time (2 ms
    later) with the 10 mocap bodies moved and turned, so that their velocities are
    estimated from the pose differences each time (two prepared states, alternating)."""
    import mujoco

    bodies = "".join(
        f'<body name="b{i}" mocap="true" pos="{0.2 * i} 0 1"><geom name="g{i}" '
        f'type="{("box", "capsule", "cylinder", "sphere", "ellipsoid")[i % 5]}" '
        'size="0.05 0.06 0.07"/></body>'
        for i in range(10)
    )
    model = mujoco.MjModel.from_xml_string(f"<mujoco><worldbody>{bodies}</worldbody></mujoco>")
    states = [mujoco.MjData(model) for _ in range(2)]
    quaternion = np.array([np.cos(0.025), 0.0, 0.0, np.sin(0.025)])  # 0.05 rad about z
    states[1].mocap_pos[:] = states[0].mocap_pos + [0.01, 0.0, 0.0]
    states[1].mocap_quat[:] = quaternion
    for data in states:
        mujoco.mj_forward(model, data)
    obstacles = pa.ObstacleSet.from_mujoco(model, states[0])
    clock = {"step": 0}

    def update():
        clock["step"] += 1
        data = states[clock["step"] % 2]
        data.time = 0.002 * clock["step"]
        obstacles.update_from_mujoco(data)

    return timings(update, repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    repeats = 2000 if args.quick else 20000
    rng = np.random.default_rng(0)
    load = os.getloadavg()[0]
    print(f"passive-avoid {pa.__version__}, Python {platform.python_version()}, "
          f"NumPy {np.__version__}, {os.cpu_count()} cores, load {load:.2f}\n")  # fmt: skip
    rows = []
    step = full_step(mixed_scene(), repeats)
    rows.append(("full step, 3-D, 10 mixed obstacles", "us", np.median(step),
                 f"p90 {np.percentile(step, 90):.1f}", "<= 15"))  # fmt: skip
    points = rng.uniform(-1.5, 1.5, (200_000, 3)) + [0, 0, 1.25]
    shapes = {
        "boxes": lambda c: pa.Cuboid(c, [0.3, 0.2, 0.4], margin=0.05),
        "capsules": lambda c: pa.Capsule(c, c + [0.3, 0.1, 0.2], 0.1, margin=0.05),
        "cylinders": lambda c: pa.Cylinder(c, [0.1, 0.3, 1.0], 0.1, 0.2, margin=0.05),
        "half-spaces": lambda c: pa.HalfSpace(c, [0.1, 0.3, 1.0]),
        "boundaries": lambda c: pa.Boundary(pa.Cuboid(c, [6.0, 5.0, 4.0], margin=0.1)),
    }
    centers = rng.uniform(-1.0, 1.0, (5, 3)) + [0, 0, 1.25]
    box_rate = None
    for name, make in shapes.items():
        rate, low, high = batched(pa.ObstacleSet([make(c) for c in centers]), points)
        box_rate = box_rate or rate
        rows.append((f"ds(x) batched, 200k points, 5 {name}", "points/s", rate,
                     f"range {low:.2e}-{high:.2e}; boxes / this {box_rate / rate:.2f}",
                     "within 1.5x of boxes"))  # fmt: skip
    radii = rng.uniform(0.05, 0.15, 20)
    arm = rng.uniform(-1, 1, (20, 3)) + [0, 0, 1.25]
    scene = mixed_scene()
    ds = pa.ModulationAvoider(pa.LinearAttractor([1.6, 0.9, 1.2]), scene)
    controller = pa.ObstacleAwareController(scene, 320.0, 128.0, 32.0)
    zero = np.zeros_like(arm)
    inflated = timings(lambda: controller.force(arm, zero, ds(arm, inflation=radii),
                                                inflation=radii), repeats // 4)  # fmt: skip
    rows.append(("20 arm spheres x 10 obstacles: ds + force with inflation", "us",
                 np.median(inflated), f"p90 {np.percentile(inflated, 90):.1f}", "-"))  # fmt: skip
    try:
        update = mujoco_update(repeats)
        rows.append((UPDATE_LABEL, "us", np.median(update),
                     f"p90 {np.percentile(update, 90):.1f}", "<= 10"))  # fmt: skip
    except ImportError:
        rows.append(
            (
                "update_from_mujoco, 10 moving mocap geoms (velocities from poses)",
                "us",
                float("nan"),
                "needs [sim]",
                "<= 10",
            )
        )
    cloud = pa.ObstacleSet([pa.PointCloud(rng.uniform(-1, 1, (10_000, 3)), radius=0.01)])
    one = np.array([1.5, 0.2, 0.1])
    query = timings(lambda: cloud.evaluate(one), repeats)
    rows.append(("point cloud 1e4 points, one query (evaluate)", "us", np.median(query),
                 f"p90 {np.percentile(query, 90):.1f}", "<= 20"))  # fmt: skip
    many = rng.uniform(-1.5, 1.5, (1_000_000, 3))
    rates = []
    for _ in range(3):
        start = time.perf_counter()
        cloud.evaluate(many)
        rates.append(len(many) / (time.perf_counter() - start))
    rows.append(("point cloud 1e4 points, batched evaluate (1e6 points; 3 runs)", "points/s",
                 float(np.median(rates)), f"range {min(rates):.2e}-{max(rates):.2e}",
                 ">= 1e6"))  # fmt: skip
    print("| case | unit | median | p90 / range | target |\n|---|---|---:|---|---|")
    for name, unit, value, spread, target in rows:
        shown = f"{value:.3g}" if unit != "us" else f"{value:.1f}"
        print(f"| {name} | {unit} | {shown} | {spread} | {target} |")
    print(f"\nload average after the run: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
