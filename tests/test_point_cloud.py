"""Point-cloud obstacles: nearest-point distance, normals, the sphere limit, scans, bad
input, and the avoidance and controllers on them."""

from __future__ import annotations

import numpy as np
import pytest

import passive_avoid as pa
from helpers import unit
from passive_avoid.exceptions import InvalidGeometryError


def test_distance_gamma_and_normal_from_the_nearest_point(rng):
    points = rng.uniform(-1, 1, (300, 3))
    cloud = pa.PointCloud(points, radius=0.05, margin=0.02, distance_scaling=0.4)
    x = rng.uniform(-3, 3, (200, 3))
    gaps = np.linalg.norm(x[:, None, :] - points[None], axis=-1)
    nearest = points[np.argmin(gaps, axis=1)]
    d = gaps.min(axis=1) - 0.07
    geometry = pa.ObstacleSet([cloud]).evaluate(x)
    np.testing.assert_allclose(geometry.distance[:, 0], d, atol=1e-12)
    np.testing.assert_allclose(
        geometry.gamma[:, 0], np.where(d >= 0, 1 + d / 0.4, 1 / (1 - d / 0.4))
    )
    expected = (x - nearest) / np.linalg.norm(x - nearest, axis=1, keepdims=True)
    np.testing.assert_allclose(geometry.normal[:, 0], expected, atol=1e-12)
    r = x - points.mean(axis=0)
    np.testing.assert_allclose(
        geometry.reference_direction[:, 0], r / np.linalg.norm(r, axis=1, keepdims=True)
    )
    np.testing.assert_allclose(
        pa.ObstacleSet([cloud]).evaluate(x, inflation=0.1).distance[:, 0], d - 0.1
    )


def test_dense_cloud_on_a_sphere_approximates_the_sphere(rng):
    directions = unit(rng, (20000, 3))
    cloud = pa.ObstacleSet([pa.PointCloud(0.5 * directions + [1, 0, 0], distance_scaling=0.5)])
    sphere = pa.ObstacleSet([pa.Ellipsoid([1, 0, 0], [0.5, 0.5, 0.5], distance_scaling=0.5)])
    x = [1, 0, 0] + unit(rng, (300, 3)) * rng.uniform(0.6, 3.0, (300, 1))
    np.testing.assert_allclose(cloud.gamma(x), sphere.gamma(x), atol=0.03 / 0.5)
    cosine = np.einsum("pkn,pkn->pk", cloud.normal(x), sphere.normal(x))
    assert cosine.min() > 0.99


def test_update_takes_a_new_scan_and_poses_move_the_cloud(rng):
    cloud = pa.PointCloud(rng.uniform(-1, 1, (100, 3)))
    obstacles = pa.ObstacleSet([cloud])
    scan = rng.uniform(2, 3, (50, 3))
    cloud.update(scan)
    np.testing.assert_allclose(np.sort(cloud.points, axis=0), np.sort(scan, axis=0))
    np.testing.assert_allclose(cloud.reference_point, scan.mean(axis=0))
    x = np.array([0.0, 0.0, 0.0])
    np.testing.assert_allclose(obstacles.distance(x)[0], np.linalg.norm(scan, axis=1).min())
    obstacles.set_pose(0, center=cloud.center + [1.0, 0, 0])
    np.testing.assert_allclose(
        obstacles.distance(x)[0], np.linalg.norm(scan + [1, 0, 0], axis=1).min()
    )


@pytest.mark.parametrize(
    "points", [np.zeros((0, 3)), np.full((3, 3), np.nan), np.zeros(3), [[0.0, np.inf]]]
)
def test_empty_or_nan_clouds_raise_naming_points(points):
    with pytest.raises(InvalidGeometryError, match=r"^points"):
        pa.PointCloud(points)


def test_controllers_and_simulate_work_with_clouds(rng):
    wall = np.column_stack([np.full(400, 1.0), rng.uniform(-1, 1, 400), rng.uniform(-1, 1, 400)])
    obstacles = pa.ObstacleSet(
        [
            pa.PointCloud(wall, radius=0.05, distance_scaling=0.3),
            pa.HalfSpace([0, 0, -1.2], [0, 0, 1]),
        ]
    )
    assert obstacles.compiled is None
    ds = pa.ModulationAvoider(pa.LinearAttractor([3.0, 0.2, 0.0], max_speed=1.0), obstacles)
    controller = pa.ObstacleAwareController(obstacles, 160, 64, 16)
    assert ds.compiled is None and controller.compiled is None
    x0 = np.array([[-1.0, 0.1, 0.0], [-1.0, -0.3, 0.2]])
    run = pa.simulate(controller, ds, pa.PointMass(1.0, 0.005), x0, steps=600)
    assert np.all(np.isfinite(run.position))
    assert run.distance.min() > 0.0
    f = ds(x0)
    np.testing.assert_allclose(f, ds(x0, obstacles.evaluate(x0)))
    np.testing.assert_allclose(
        controller.force(x0, 0 * x0, f), controller.force(x0, 0 * x0, f, obstacles.evaluate(x0))
    )


@pytest.mark.parametrize("layout", ["gaussian", "sphere", "duplicates", "line", "single", "grid"])
def test_the_k_d_tree_finds_the_exact_nearest_point(layout):
    from passive_avoid import _core

    rng = np.random.default_rng(7)
    n = 3
    points = {
        "gaussian": rng.normal(size=(2000, n)),
        "sphere": rng.normal(size=(3000, n)),
        "duplicates": np.repeat(rng.normal(size=(40, n)), 25, axis=0),
        "line": np.outer(np.linspace(-1, 1, 500), [1.0, 2.0, -0.5]),
        "single": rng.normal(size=(1, n)),
        "grid": np.stack(np.meshgrid(*[np.arange(6.0)] * n), -1).reshape(-1, n),
    }[layout]
    if layout == "sphere":
        points /= np.linalg.norm(points, axis=1, keepdims=True)
    tree = np.array(points)
    split = np.empty(len(tree), dtype=np.int64)
    _core.cloud_build(tree, split)
    assert sorted(map(tuple, tree)) == sorted(map(tuple, points))  # a reordering
    queries = np.concatenate([rng.uniform(-3, 3, (400, n)), points[:50] + 1e-9])
    m = len(queries)
    gamma, distance = np.empty((m, 1)), np.empty((m, 1))
    normal, ref_dir = np.empty((m, 1, n)), np.empty((m, 1, n))
    _core.cloud_geometry(m, queries, tree, split, np.zeros(n), np.eye(n), np.zeros(n), 0.0,
                         1.0, 0, gamma, normal, ref_dir, distance)  # fmt: skip
    brute = np.min(np.linalg.norm(queries[:, None] - points[None], axis=-1), axis=1)
    np.testing.assert_allclose(distance[:, 0], brute, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(normal[:, 0], axis=1), 1.0, atol=1e-12)
