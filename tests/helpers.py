"""Independent reference formulas and random scene builders for the tests."""

from __future__ import annotations

import numpy as np

import passive_avoid as pa


def random_rotation(rng: np.random.Generator, n: int) -> np.ndarray:
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    q *= np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def unit(rng: np.random.Generator, shape) -> np.ndarray:
    v = rng.standard_normal(shape)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def box_sdf(p_local: np.ndarray, half: np.ndarray, radius: float) -> np.ndarray:
    """Signed distance to a box rounded by ``radius`` (textbook formula, NumPy)."""
    q = np.abs(p_local) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return outside + inside - radius


def random_obstacle(rng: np.random.Generator, n: int, kind: str, *, spread: float = 3.0):
    center = rng.uniform(-spread, spread, n)
    rotation = random_rotation(rng, n)
    margin = float(rng.uniform(0.0, 0.3))
    if kind == "ellipsoid":
        axes = rng.uniform(0.3, 1.2, n)
        ref = rng.uniform(-0.4, 0.4, n) * (axes + margin) / np.sqrt(n)
        return pa.Ellipsoid(center, axes, rotation=rotation, margin=margin, reference_point=ref)
    if kind == "cuboid":
        lengths = rng.uniform(0.4, 2.0, n)
        ref = rng.uniform(-0.4, 0.4, n) * lengths
        mode = "euclidean" if rng.uniform() < 0.7 else "ray"
        return pa.Cuboid(
            center, lengths, rotation=rotation, margin=margin, reference_point=ref, distance=mode
        )
    radius = float(rng.uniform(0.5, 1.0))
    return pa.StarShape(
        center[:2],
        radius,
        float(rng.uniform(-0.4, 0.4)) * radius,
        int(rng.integers(1, 6)),
        rotation=float(rng.uniform(0, 6.28)),
        margin=margin,
    )


def random_scene(rng: np.random.Generator, n: int, count: int) -> pa.ObstacleSet:
    kinds = ["ellipsoid", "cuboid"] + (["star"] if n == 2 else [])
    return pa.ObstacleSet(
        [random_obstacle(rng, n, kinds[int(rng.integers(len(kinds)))]) for _ in range(count)],
        dimension=n,
    )
