"""Fit the sphere model of the Panda's links (``robots/panda/panda_spheres.toml``).

Offline tool (needs ``[sim]``), run once; its output is shipped with the package:

    python tools/fit_panda_spheres.py [--overshoot 0.019] [--out PATH]

Per body, the vertices of its collision geoms (the meshes as MuJoCo collides them: their
convex hulls; the finger boxes by their corners) are covered greedily by spheres whose
centres lie on a 5 mm grid inside the geoms and whose radius is at most the centre's depth
in its geom plus ``overshoot``: a sphere of radius ``r`` around a centre at depth ``d``
inside a convex geom sticks out of it by at most ``r - d`` (the ball of radius ``d`` lies
inside), so every sphere sticks out of its link by at most ``overshoot``. Each sphere is
then shrunk to the farthest vertex it alone is needed for.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

from passive_avoid.robots.panda.arm import PandaArm
from passive_avoid.robots.panda.spheres import SPHERE_FILE, body_geom_vertices


def _depths(points: np.ndarray, hulls: list[ConvexHull]) -> np.ndarray:
    """Largest depth of each point inside any of the hulls [m] (negative: outside all)."""
    best = np.full(len(points), -np.inf)
    for hull in hulls:
        eq = hull.equations  # n . x + b <= 0 inside
        depth = -(points @ eq[:, :3].T + eq[:, 3]).max(axis=1)
        best = np.maximum(best, depth)
    return best


def fit_body(geoms: list[np.ndarray], overshoot: float, grid: float = 0.005):
    vertices = np.concatenate(geoms)
    hulls = [ConvexHull(v) for v in geoms]
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    axes = [np.arange(a, b + grid, grid) for a, b in zip(lo, hi, strict=True)]
    candidates = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    depth = _depths(candidates, hulls)
    keep = depth > 0
    candidates, depth = candidates[keep], depth[keep]
    radius = depth + overshoot
    distance = np.linalg.norm(vertices[None] - candidates[:, None], axis=-1)
    covers = distance <= radius[:, None]
    uncovered = np.ones(len(vertices), dtype=bool)
    chosen = []
    while uncovered.any():
        gain = (covers & uncovered).sum(axis=1)
        best = int(np.argmax(gain))
        if gain[best] == 0:
            raise RuntimeError("a vertex cannot be covered")
        chosen.append(best)
        uncovered &= ~covers[best]
    centres = candidates[chosen]
    # shrink: each vertex is assigned to the chosen sphere it is deepest inside
    slack = radius[chosen][:, None] - distance[chosen]
    owner = np.argmax(slack, axis=0)
    radii = np.array([distance[c][owner == i].max() + 1e-4 for i, c in enumerate(chosen)])
    return centres, radii, radii - depth[chosen]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--overshoot", type=float, default=0.019)
    parser.add_argument("--out", type=Path, default=SPHERE_FILE)
    args = parser.parse_args()
    arm = PandaArm()
    lines = [
        "# Sphere model of the Franka Panda's links (example-robot-data collision meshes).",
        "# Centres in the body frame [m], radii [m]. Written by tools/fit_panda_spheres.py",
        f"# (overshoot {args.overshoot:g} m: no sphere sticks out of its link's collision",
        "# geoms by more); every collision-mesh vertex lies inside a sphere of its body.",
        "",
    ]
    total = 0
    for body, geoms in body_geom_vertices(arm).items():
        centres, radii, out = fit_body(geoms, args.overshoot)
        total += len(radii)
        print(
            f"{body:<18} {len(radii)} spheres, radii {radii.min():.3f}-{radii.max():.3f} m, "
            f"overshoot <= {1000 * out.max():.1f} mm"
        )
        for c, r in zip(centres, radii, strict=True):
            lines += [
                "[[spheres]]",
                f'body = "{body}"',
                f"center = [{c[0]:.4f}, {c[1]:.4f}, {c[2]:.4f}]",
                f"radius = {r:.4f}",
                "",
            ]
    args.out.write_text("\n".join(lines), encoding="utf-8")
    print(f"{total} spheres -> {args.out}")


if __name__ == "__main__":
    main()
