"""Time per step of the CBF safety filter's block-diagonal QP, by solver and batch size.

States beside a box (every agent active: the worst case; in the comparison's scenes most
agents keep the nominal force and skip the solver). Prints the median of several repeats
of ``CBFSafetyFilter.diagnostics`` and of its solve alone.

    python benchmarks/bench_cbf.py
"""

from __future__ import annotations

import time

import numpy as np

import passive_avoid as pa
from passive_avoid.control.cbf import SOLVERS, CBFSafetyFilter


def main(sizes=(1, 10, 100, 1000), repeats: int = 7) -> None:
    obstacles = pa.ObstacleSet(
        [pa.Cuboid([0.0, 0.0], [1.0, 1.0], margin=0.1), pa.Cuboid([0.0, 3.0], [1.0, 1.0])]
    )
    nominal = pa.VelocityPreservingController(40.0, 5.0)
    rng = np.random.default_rng(0)
    print(f"{'solver':<10}{'agents':>8}{'step [ms]':>12}{'solve [ms]':>12}{'per agent [us]':>16}")
    for solver in SOLVERS:
        flt = CBFSafetyFilter(nominal, obstacles, alpha1=10.0, alpha0=25.0, solver=solver)
        for m in sizes:
            x = np.column_stack([rng.uniform(0.65, 0.9, m), rng.uniform(-0.5, 0.5, m)])
            v = np.column_stack([rng.uniform(-2.0, -0.5, m), rng.standard_normal(m)])
            f = np.tile([-1.0, 0.0], (m, 1))
            steps, solves = [], []
            for _ in range(repeats):
                started = time.perf_counter()
                d = flt.diagnostics(x, v, f)
                steps.append(time.perf_counter() - started)
                solves.append(d.solve_time)
            step, solve = np.median(steps), np.median(solves)
            print(f"{solver:<10}{m:>8}{1e3 * step:>12.2f}{1e3 * solve:>12.2f}"
                  f"{1e6 * step / m:>16.1f}")  # fmt: skip


if __name__ == "__main__":
    main()
