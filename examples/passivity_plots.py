"""The passivity region and the damping bases of a scene, drawn (needs matplotlib).

For a state next to the obstacle of a 2-D scene: the non-passive region in velocity space
(lemma:passivity; an ellipse for the obstacle-aware ``D``) and the bases ``q_1^f``,
``q_1^o``, ``q_2^o`` of the damping design (fig:damping_basis_construction), with the
danger weight ``w``. Writes two PNGs.

    python examples/passivity_plots.py [--out examples-output]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import passive_avoid as pa


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("examples-output"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    obstacles = pa.ObstacleSet([pa.Ellipsoid([0.0, 0.0], [1.0, 0.6], margin=0.1)])
    ds = pa.ModulationAvoider(pa.LinearAttractor([3.0, 0.4], max_speed=1.0), obstacles)
    ctrl = pa.ObstacleAwareController(obstacles, 200.0, 100.0, 20.0)
    x = np.array([-0.6, 0.95])
    f = ds(x)
    xdot = f - 0.3 * obstacles.normal(x)[0]  # pushed toward the obstacle
    diag = ctrl.diagnostics(x, xdot, f)

    # 1. the non-passive region {v : v^T D (v - f) < 0} for D = I and the obstacle-aware D
    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    grid = np.stack(np.meshgrid(np.linspace(-1.2, 1.6, 300), np.linspace(-1.0, 1.8, 300)), -1)
    for ax, (title, damping) in zip(
        axes,
        [
            ("D = I", np.eye(2)),
            (f"obstacle-aware D, w = {float(diag.danger_weight):.2f}", diag.damping),
        ],
        strict=True,
    ):
        region = pa.analysis.non_passive_region(damping, f)
        ax.contourf(
            grid[..., 0],
            grid[..., 1],
            region.contains(grid),
            levels=[0.5, 1.5],
            colors=["#F0E442"],
        )
        ax.plot(*region.boundary().T, color="black")
        ax.annotate("", xy=f, xytext=(0, 0), arrowprops=dict(arrowstyle="-|>", color="#0072B2"))
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xlabel("velocity x [m/s]")
        ax.set_ylabel("velocity y [m/s]")
    fig.tight_layout()
    fig.savefig(args.out / "passivity_region.png", dpi=120)

    # 2. the damping bases at x
    q = pa.orthonormal_basis(diag.normal_direction, diag.velocity_direction)
    fig, ax = plt.subplots(figsize=(5, 4))
    X, Y = np.meshgrid(np.linspace(-2, 2, 200), np.linspace(-1.2, 2, 200))
    distance = obstacles.min_distance(np.stack([X, Y], -1))
    ax.contourf(X, Y, distance, levels=[-np.inf, 0.0], colors=["#4D4D4D"])
    for vector, color, label in (
        (diag.velocity_direction, "#D55E00", "q_1^f = f / |f|"),
        (q[:, 0], "#0072B2", "q_1^o = n / |n|"),
        (q[:, 1], "#009E73", "q_2^o"),
    ):
        ax.annotate(
            "", xy=x + 0.6 * vector, xytext=x, arrowprops=dict(arrowstyle="-|>", color=color, lw=2)
        )
        ax.plot([], [], color=color, lw=2, label=label)
    ax.set_aspect("equal")
    ax.legend(fontsize=8)
    ax.set_title("damping bases (fig:damping_basis_construction)")
    fig.savefig(args.out / "damping_basis.png", dpi=120)
    print(f"wrote {args.out / 'passivity_region.png'} and {args.out / 'damping_basis.png'}")
    eigenvalues = np.linalg.eigvalsh(diag.damping)
    print(f"w = {float(diag.danger_weight):.3f}, eig(D) = {np.round(eigenvalues, 2)} N s/m")


if __name__ == "__main__":
    main()
