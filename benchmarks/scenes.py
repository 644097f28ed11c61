"""Benchmark scenes (the paper's two noise experiments and a 3-D clutter scene)."""

from __future__ import annotations

import numpy as np

import passive_avoid as pa


def velocity_noise_scene():
    """Two elongated boxes (the velocity-noise experiment)."""
    obstacles = pa.ObstacleSet(
        [
            pa.Cuboid([-1.0, 2.0], [0.6, 4.0], margin=0.15),
            pa.Cuboid([1.0, -2.0], [0.5, 4.0], margin=0.15),
        ]
    )
    return obstacles, pa.LinearAttractor([2.5, -1.0], gain=1.0, max_speed=1.0), 0.02


def position_noise_scene():
    """Two concave L-shaped obstacles, each two boxes sharing a reference point."""
    boxes = []
    for corner, (a, b), (ra, rb) in [
        ((-0.9, -0.2), ((-0.5, 0.0), (0.0, -0.5)), (0.0, 90.0)),
        ((0.9, 0.2), ((0.5, 0.0), (0.0, 0.5)), (180.0, -90.0)),
    ]:
        c = np.array(corner)
        for offset, angle in ((a, ra), (b, rb)):
            boxes.append(
                pa.Cuboid(
                    c + offset,
                    [1.3, 0.3],
                    rotation=np.deg2rad(angle),
                    margin=0.15,
                    reference_point=[0.5, 0.0],
                )
            )
    return pa.ObstacleSet(boxes), pa.LinearAttractor([2.5, 1.0], max_speed=1.0), 0.02


def clutter_scene(count: int = 10, dimension: int = 3, seed: int = 0):
    """``count`` mixed boxes and ellipsoids scattered in an N-D workspace."""
    rng = np.random.default_rng(seed)
    obstacles = []
    for index in range(count):
        center = rng.uniform(-3.0, 3.0, dimension)
        q, _ = np.linalg.qr(rng.standard_normal((dimension, dimension)))
        if np.linalg.det(q) < 0:
            q[:, 0] *= -1
        if index % 2:
            obstacles.append(
                pa.Cuboid(center, rng.uniform(0.3, 1.0, dimension), rotation=q, margin=0.1)
            )
        else:
            obstacles.append(
                pa.Ellipsoid(center, rng.uniform(0.2, 0.6, dimension), rotation=q, margin=0.1)
            )
    attractor = pa.LinearAttractor(np.full(dimension, 4.0), max_speed=1.0)
    return pa.ObstacleSet(obstacles), attractor, 0.002
