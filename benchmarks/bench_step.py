"""Time one full control step (ds + obstacle-aware force + plant), batched throughput and the
first-run cost.

Run:  python benchmarks/bench_step.py [--quick]

Prints one table: medians and 90th percentiles of the single-agent cases, the batched
throughput of ``simulate`` (median and range of 5 runs) and the first-run cost in a new
process (median and range of 3 fresh interpreters). The compiled core is built when the
package is installed, so there is no compile cache to clear: a new process pays only the
imports. Then the scaling with the number of obstacles and the dimension. Speed claims of
the project live here, never in the unit tests.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from scenes import clutter_scene, position_noise_scene, velocity_noise_scene

import passive_avoid as pa


def timings(function, repeats: int) -> np.ndarray:
    function()  # warm-up (caches, page faults, lazily bound symbols)
    samples = np.empty(repeats)
    clock = time.perf_counter_ns
    for i in range(repeats):
        start = clock()
        function()
        samples[i] = clock() - start
    return samples / 1e3  # microseconds


def full_step(obstacles, base, dt, *, start, strict: bool = True):
    """One control step at the states of a recorded trajectory, cycled (so that the
    timings cover the approach, the pass between obstacles and the arrival)."""
    ds = pa.ModulationAvoider(base, obstacles, strict=strict)
    controller = pa.ObstacleAwareController(obstacles, 0.9 / dt, 0.8 / dt, 0.1 / dt, strict=strict)
    plant = pa.PointMass(1.0, dt)
    run = pa.simulate(controller, ds, plant, np.array(start, dtype=float), steps=400)
    states = [(run.position[t, 0].copy(), run.velocity[t, 0].copy()) for t in range(400)]
    index = [0]

    def step():
        x, v = states[index[0]]
        index[0] = (index[0] + 1) % len(states)
        f = ds(x)
        tau = controller.force(x, v, f)
        return plant.step(x, v, tau)

    return step


def batched_throughput(obstacles, base, dt, agents: int, steps: int) -> float:
    rng = np.random.default_rng(0)
    ds = pa.ModulationAvoider(base, obstacles)
    controller = pa.ObstacleAwareController(obstacles, 0.9 / dt, 0.8 / dt, 0.1 / dt)
    plant = pa.PointMass(1.0, dt)
    x0 = np.array([-2.5, 1.0]) + 0.05 * rng.standard_normal((agents, 2))
    pa.simulate(controller, ds, plant, x0, steps=2, store_states=False)  # warm-up
    start = time.perf_counter()
    pa.simulate(
        controller, ds, plant, x0, steps=steps, velocity_noise=0.1, seed=0, store_states=False
    )
    return agents * steps / (time.perf_counter() - start)


_FIRST_CALL = """
import time
start = time.perf_counter()
import numpy as np
import passive_avoid as pa
from scenes import velocity_noise_scene
obstacles, base, dt = velocity_noise_scene()
ds = pa.ModulationAvoider(base, obstacles)
controller = pa.ObstacleAwareController(obstacles, 45.0, 40.0, 5.0)
x, v = np.array([-2.5, 1.0]), np.zeros(2)
f = ds(x)
pa.PointMass(1.0, dt).step(x, v, controller.force(x, v, f))
print(time.perf_counter() - start)
"""


_FIRST_SIMULATE = """
import time
start = time.perf_counter()
import numpy as np
import passive_avoid as pa
from scenes import velocity_noise_scene
obstacles, base, dt = velocity_noise_scene()
ds = pa.ModulationAvoider(base, obstacles)
controller = pa.ObstacleAwareController(obstacles, 45.0, 40.0, 5.0)
pa.simulate(controller, ds, pa.PointMass(1.0, dt), np.zeros((1000, 2)), steps=2)
print(time.perf_counter() - start)
"""


def first_call_seconds(script: str = _FIRST_CALL) -> float:
    """Wall time of the imports + ``script`` in a fresh interpreter (no state is shared with
    this process; the compiled core has no cache to warm)."""
    import subprocess

    done = subprocess.run(
        [sys.executable, "-c", script],
        check=True,
        capture_output=True,
        text=True,
        cwd=os.path.dirname(__file__),
    )
    return float(done.stdout.strip().splitlines()[-1])


def row(name: str, samples: np.ndarray, target: str) -> str:
    return (
        f"| {name} | us | {np.median(samples):8.1f} | p90 {np.percentile(samples, 90):.1f} | "
        f"{target} |"
    )


def spread_row(name: str, unit: str, values: list[float], target: str) -> str:
    return (
        f"| {name} | {unit} | {np.median(values):.3g} | range {min(values):.3g}-"
        f"{max(values):.3g} | {target} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeats = 2000 if args.quick else 20000

    from passive_avoid import _core

    threads = "OpenMP" if _core.OPENMP else "serial build (no OpenMP)"
    print(
        f"passive-avoid {pa.__version__}, Python {platform.python_version()}, "
        f"NumPy {np.__version__}, {platform.machine()}, {os.cpu_count()} cores, "
        f"compiled core: {threads}\n"
    )
    print("| case | unit | median | p90 / range | target |")
    print("|---|---|---:|---|---|")
    two, two_base, dt2 = velocity_noise_scene()
    four, four_base, dt4 = position_noise_scene()
    clutter, clutter_base, dt3 = clutter_scene()
    print(
        row(
            "full step, two boxes, 2-D",
            timings(full_step(two, two_base, dt2, start=[-2.5, 1.0]), repeats),
            "<= 10",
        )
    )
    print(
        row(
            "full step, two boxes, 2-D, strict=False",
            timings(full_step(two, two_base, dt2, start=[-2.5, 1.0], strict=False), repeats),
            "-",
        )
    )
    print(
        row(
            "full step, four boxes, 2-D",
            timings(full_step(four, four_base, dt4, start=[-2.5, -1.0]), repeats),
            "<= 15",
        )
    )
    print(
        row(
            "full step, 3-D, 10 obstacles",
            timings(full_step(clutter, clutter_base, dt3, start=[-4.0, -4.0, -4.0]), repeats),
            "<= 30",
        )
    )
    baseline = pa.VelocityPreservingController(64.0, 16.0)
    x3, v3, f3 = np.array([0.1, 0.2, 0.3]), np.array([0.0, 0.1, 0.0]), np.array([0.2, 0.0, 0.1])
    print(
        row(
            "baseline force alone, 3-D",
            timings(lambda: baseline.force(x3, v3, f3), repeats),
            "<= 3",
        )
    )

    agents = 10_000
    steps = 50 if args.quick else 200
    rates = [batched_throughput(two, two_base, dt2, agents, steps) for _ in range(5)]
    print(
        spread_row(
            f"batched, {agents} agents, two boxes (simulate, velocity noise; 5 runs)",
            "agent-steps/s",
            rates,
            ">= 5e6",
        )
    )
    first_step = [first_call_seconds(_FIRST_CALL) for _ in range(3)]
    print(
        spread_row("import + first control step, new process (3 runs)", "s", first_step, "<= 10")
    )
    first_simulate = [first_call_seconds(_FIRST_SIMULATE) for _ in range(3)]
    print(
        spread_row(
            "import + first 2-D simulate, 1000 agents, new process (3 runs)",
            "s",
            first_simulate,
            "-",
        )
    )
    print(
        "\n(The compiled core is built at install time: a new process has no compile cache "
        "to fill, the first-run cost is the imports.)"
    )

    print("\nScaling with the number of obstacles K (3-D, full step, median us):")
    print("| K | median [us] | per obstacle [us] |\n|---:|---:|---:|")
    for k in (1, 2, 5, 10, 20, 50):
        obstacles, base, dt = clutter_scene(k)
        t = np.median(
            timings(full_step(obstacles, base, dt, start=[-4.0, -4.0, -4.0]), repeats // 4)
        )
        print(f"| {k} | {t:.1f} | {t / k:.2f} |")
    print("\nScaling with the dimension N (10 obstacles, full step, median us):")
    print("| N | median [us] |\n|---:|---:|")
    for n in (2, 3, 6):
        obstacles, base, dt = clutter_scene(10, n)
        t = np.median(timings(full_step(obstacles, base, dt, start=[-4.0] * n), repeats // 4))
        print(f"| {n} | {t:.1f} |")


if __name__ == "__main__":
    main()
