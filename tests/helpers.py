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


def varied_obstacle(rng: np.random.Generator, n: int, kind: str) -> pa.Obstacle:
    """A random obstacle of ``kind`` ("ellipsoid", "cuboid", "ray" (a cuboid with the ray
    distance) or "star"): random center, rotation, margin (also negative), reference
    point and distance scaling R0."""
    center = rng.uniform(-3.0, 3.0, n)
    r0 = float(10.0 ** rng.uniform(-1.0, 1.0))
    rotation = float(rng.uniform(0.0, 2 * np.pi)) if n == 2 and rng.uniform() < 0.5 else None
    if rotation is None:
        rotation = random_rotation(rng, n)
    if kind == "star":
        radius = float(rng.uniform(0.3, 1.2))
        amplitude = float(rng.uniform(-0.9, 0.9)) * radius
        margin = float(rng.uniform(-0.5, 1.0)) * (radius - abs(amplitude)) * 0.5
        return pa.StarShape(
            center,
            radius,
            amplitude,
            int(rng.integers(1, 9)),
            rotation=float(rng.uniform(0.0, 2 * np.pi)),
            margin=margin,
            distance_scaling=r0,
        )
    sizes = rng.uniform(0.2, 1.5, n)
    if kind == "ellipsoid":
        margin = float(rng.uniform(-0.5, 1.0)) * 0.5 * sizes.min()
        reference = rng.uniform(-0.9, 0.9, n) * (sizes + margin) / np.sqrt(n)
        return pa.Ellipsoid(
            center,
            sizes,
            rotation=rotation,
            margin=margin,
            reference_point=reference,
            distance_scaling=r0,
        )
    margin = float(rng.uniform(-0.5, 1.0)) * 0.25 * sizes.min()
    core = 0.5 * sizes + min(margin, 0.0)
    return pa.Cuboid(
        center,
        sizes,
        rotation=rotation,
        margin=margin,
        reference_point=rng.uniform(-0.9, 0.9, n) * core,
        distance_scaling=r0,
        distance="ray" if kind == "ray" else "euclidean",
    )


def with_velocity(obstacle: pa.Obstacle, velocity: np.ndarray, rng) -> pa.Obstacle:
    """A copy of ``obstacle`` moving with ``velocity`` (plus a random angular velocity in
    2-D and 3-D)."""
    n = obstacle.dimension
    angular = None if n > 3 else rng.standard_normal(1 if n == 2 else 3)
    common = dict(
        rotation=obstacle.rotation,
        margin=obstacle.margin,
        distance_scaling=obstacle.distance_scaling,
        linear_velocity=velocity,
        angular_velocity=angular,
    )
    if isinstance(obstacle, pa.Ellipsoid):
        return pa.Ellipsoid(
            obstacle.center,
            obstacle.semi_axes,
            reference_point=obstacle.local_reference_point,
            **common,
        )
    if isinstance(obstacle, pa.Cuboid):
        return pa.Cuboid(
            obstacle.center,
            obstacle.axes_lengths,
            distance=obstacle.distance_mode,
            reference_point=obstacle.local_reference_point,
            **common,
        )
    common["rotation"] = 0.0
    return pa.StarShape(
        obstacle.center, obstacle.radius, obstacle.amplitude, obstacle.n_lobes, **common
    )


def surface_point(obstacle: pa.Obstacle, direction: np.ndarray) -> np.ndarray:
    """The point on the obstacle's surface along ``direction`` from its reference point
    (bisection on Gamma of that obstacle alone), as close to Gamma = 1 as floats allow."""
    single = pa.ObstacleSet([obstacle])
    origin = obstacle.reference_point
    lo, hi = 0.0, 50.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if single.gamma(origin + mid * direction)[0] > 1.0:
            hi = mid
        else:
            lo = mid
    return origin + lo * direction


def segment_distance(x: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Euclidean distance from each row of ``x`` to the segment ``start``-``end``."""
    axis = end - start
    t = np.clip((x - start) @ axis / (axis @ axis), 0.0, 1.0)
    return np.linalg.norm(x - start - t[:, None] * axis, axis=-1)


def cylinder_sdf(local: np.ndarray, radius: float, half_length: float) -> np.ndarray:
    """Signed distance to the cylinder of ``radius`` and ``half_length`` about local z
    (textbook formula in the (radial, axial) half plane)."""
    q = np.stack(
        [np.linalg.norm(local[:, :2], axis=1) - radius, np.abs(local[:, 2]) - half_length], axis=1
    )
    return np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)


def new_shape(rng: np.random.Generator, n: int, kind: str) -> pa.Obstacle:
    """A random capsule, cylinder (3-D), half-space or boundary (a room around a rounded
    box or an ellipsoid), with a positive margin (rounded edges) and a random R0."""
    center = rng.uniform(-2.0, 2.0, n)
    r0 = float(10.0 ** rng.uniform(-1.0, 0.5))
    margin = float(rng.uniform(0.02, 0.3))
    if kind == "capsule":
        return pa.Capsule(center, center + rng.uniform(-1.5, 1.5, n), float(rng.uniform(0.1, 0.6)),
                          margin=margin, distance_scaling=r0)  # fmt: skip
    if kind == "cylinder" and n == 3:
        return pa.Cylinder(center, unit(rng, 3), float(rng.uniform(0.1, 0.8)),
                           float(rng.uniform(0.1, 0.8)), margin=margin,
                           distance_scaling=r0)  # fmt: skip
    if kind == "boundary":
        sizes = rng.uniform(6.0, 10.0, n)
        if rng.uniform() < 0.5:
            inner = pa.Ellipsoid(np.zeros(n), 0.5 * sizes, rotation=random_rotation(rng, n),
                                 distance_scaling=r0)  # fmt: skip
        else:
            inner = pa.Cuboid(np.zeros(n), sizes - 1.0, rotation=random_rotation(rng, n),
                              margin=0.5, distance_scaling=r0)  # fmt: skip
        return pa.Boundary(inner, margin=float(rng.uniform(0.0, 0.3)))
    up = np.eye(n)[-1]
    return pa.HalfSpace(center - 3.0 * up, unit(rng, n) + 2.0 * up, margin=margin,
                        distance_scaling=r0)  # fmt: skip


def edge_point(obstacle: pa.Obstacle, rng: np.random.Generator) -> np.ndarray:
    """A point on an edge of the inflated shape (a capsule's end cap, a cylinder's rim, a
    room's corner region) or on its surface."""
    n = obstacle.dimension
    if isinstance(obstacle, pa.Capsule):
        direction = unit(rng, n)
        return obstacle.end + (obstacle.radius + obstacle.margin) * direction
    if isinstance(obstacle, pa.Cylinder):
        frame = obstacle.rotation
        angle = rng.uniform(0, 2 * np.pi)
        radial = np.cos(angle) * frame[:, 0] + np.sin(angle) * frame[:, 1]
        return (
            obstacle.center
            + obstacle.radius * radial
            + obstacle.half_length * frame[:, 2]
            + obstacle.margin * unit(rng, 3)
        )
    return surface_point(obstacle, unit(rng, n))
