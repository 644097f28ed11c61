"""Obstacles: Gamma, normals, distances (eq:levelFunc, eq:distance_function)."""

import numpy as np
import pytest

import passive_avoid as pa
from helpers import box_sdf, random_obstacle, random_rotation, unit
from passive_avoid.exceptions import InvalidGeometryError, ShapeError

DIMENSIONS = [2, 3, 5]


def surface_points(obstacle, rng, count=200):
    """Points on the inflated surface from closed forms that do not use the kernels."""
    n = obstacle.dimension
    if isinstance(obstacle, pa.Ellipsoid):
        a = obstacle.semi_axes + obstacle.margin
        u = unit(rng, (count, n))
        local = u / np.linalg.norm(u / a, axis=-1, keepdims=True)
    elif isinstance(obstacle, pa.Cuboid):
        half = 0.5 * obstacle.axes_lengths
        radius = obstacle.margin
        p = rng.uniform(-2, 2, (count, n)) * half
        # push one coordinate outside the core box, so that p is outside it
        sign = np.where(rng.uniform(-1, 1, count) < 0, -1.0, 1.0)
        p[np.arange(count), rng.integers(n, size=count)] = 1.5 * half.max() * sign
        core = np.clip(p, -half, half)
        offset = p - core
        local = core + radius * offset / np.linalg.norm(offset, axis=-1, keepdims=True)
    else:
        theta = rng.uniform(0, 2 * np.pi, count)
        rho = (
            obstacle.radius
            + obstacle.amplitude * np.cos(obstacle.n_lobes * theta)
            + obstacle.margin
        )
        local = rho[:, None] * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    return obstacle.center + local @ obstacle.rotation.T


def shapes_in(n, rng):
    kinds = ["ellipsoid", "cuboid"] + (["star"] if n == 2 else [])
    return [random_obstacle(rng, n, kind) for kind in kinds for _ in range(3)]


def finite_difference_normal(obstacles, x, eps=1e-6):
    n = x.shape[-1]
    grad = np.empty(x.shape[:-1] + (len(obstacles), n))
    for i in range(n):
        step = np.zeros(n)
        step[i] = eps
        grad[..., i] = (obstacles.gamma(x + step) - obstacles.gamma(x - step)) / (2 * eps)
    return grad / np.linalg.norm(grad, axis=-1, keepdims=True)


@pytest.mark.parametrize("n", DIMENSIONS)
def test_gamma_is_one_on_the_surface_of_every_shape(n, rng):
    for obstacle in shapes_in(n, rng):
        if isinstance(obstacle, pa.Cuboid) and obstacle.margin == 0:
            continue
        points = surface_points(obstacle, rng)
        single = pa.ObstacleSet([obstacle])
        np.testing.assert_allclose(single.gamma(points)[:, 0], 1.0, atol=1e-9)
        np.testing.assert_allclose(single.distance(points)[:, 0], 0.0, atol=1e-9)


@pytest.mark.parametrize("n", DIMENSIONS)
def test_gamma_is_zero_at_the_reference_point(n, rng):
    for obstacle in shapes_in(n, rng):
        gamma = pa.ObstacleSet([obstacle]).gamma(obstacle.reference_point)
        assert gamma.shape == (1,)
        assert gamma[0] < 1e-12


@pytest.mark.parametrize("n", DIMENSIONS)
def test_gamma_and_normal_are_continuous_across_the_surface(n, rng):
    for obstacle in shapes_in(n, rng):
        if isinstance(obstacle, pa.Cuboid) and obstacle.margin == 0:
            continue
        single = pa.ObstacleSet([obstacle])
        surface = surface_points(obstacle, rng, 50)
        normal = single.normal(surface)[:, 0]
        for eps in (1e-4, 1e-6, 1e-8):
            outside = single.evaluate(surface + eps * normal)
            inside = single.evaluate(surface - eps * normal)
            jump = np.abs(outside.gamma - inside.gamma)
            assert np.all(jump < 100 * eps), (type(obstacle).__name__, jump.max())
            cos = np.einsum("pki,pki->pk", outside.normal, inside.normal)
            assert np.all(cos > 1 - 1e3 * eps)


def test_circle_matches_the_closed_form(rng):
    r, scaling = 0.7, 2.0
    center = np.array([1.0, -2.0])
    circle = pa.ObstacleSet([pa.Ellipsoid(center, [r, r], distance_scaling=scaling)])
    x = center + rng.uniform(-3, 3, (500, 2))
    d = np.linalg.norm(x - center, axis=-1)
    expected = np.where(d >= r, 1 + (d - r) / scaling, d / r)
    np.testing.assert_allclose(circle.gamma(x)[:, 0], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(circle.distance(x)[:, 0], d - r, atol=1e-12)
    np.testing.assert_allclose(circle.normal(x)[:, 0], (x - center) / d[:, None], atol=1e-12)


@pytest.mark.parametrize("n", DIMENSIONS)
def test_box_gamma_outside_is_one_plus_euclidean_distance(n, rng):
    rotation = random_rotation(rng, n)
    center = rng.uniform(-1, 1, n)
    lengths = rng.uniform(0.5, 2.0, n)
    box = pa.Cuboid(center, lengths, rotation=rotation, margin=0.2, distance_scaling=1.5)
    x = center + rng.uniform(-3, 3, (1000, n))
    local = (x - center) @ rotation
    sdf = box_sdf(local, lengths / 2, 0.2)
    geometry = pa.ObstacleSet([box]).evaluate(x)
    np.testing.assert_allclose(geometry.distance[:, 0], sdf, atol=1e-12)
    outside = sdf > 0
    np.testing.assert_allclose(geometry.gamma[outside, 0], 1 + sdf[outside] / 1.5, rtol=1e-12)
    assert np.all(geometry.gamma[~outside, 0] <= 1.0 + 1e-12)
    # the box normal is the direction from the nearest core-box point
    nearest = np.clip(local, -lengths / 2, lengths / 2)
    direction = (local - nearest)[outside] @ rotation.T
    direction /= np.linalg.norm(direction, axis=-1, keepdims=True)
    np.testing.assert_allclose(geometry.normal[outside, 0], direction, atol=1e-12)


@pytest.mark.parametrize("n", DIMENSIONS)
def test_normals_match_finite_differences_of_gamma(n, rng):
    for obstacle in shapes_in(n, rng):
        if isinstance(obstacle, pa.Cuboid) and obstacle.margin < 0.05:
            continue  # a sharp box has kinks inside; its rounded version is C^1
        single = pa.ObstacleSet([obstacle])
        x = obstacle.center + rng.uniform(-3, 3, (300, n))
        geometry = single.evaluate(x)
        ref_distance = np.linalg.norm(x - obstacle.reference_point, axis=-1)
        smooth = (np.abs(geometry.distance[:, 0]) > 1e-3) & (ref_distance > 1e-2)
        fd = finite_difference_normal(single, x[smooth])
        np.testing.assert_allclose(geometry.normal[smooth], fd, atol=2e-5)


def test_reference_direction_points_away_from_the_reference_point(rng):
    obstacle = pa.Cuboid([1, 1, 1], [1, 2, 1], reference_point=[0.2, 0.5, 0.0])
    x = rng.uniform(-4, 4, (100, 3))
    r = pa.ObstacleSet([obstacle]).reference_direction(x)[:, 0]
    expected = x - obstacle.reference_point
    expected /= np.linalg.norm(expected, axis=-1, keepdims=True)
    np.testing.assert_allclose(r, expected, atol=1e-12)


def test_rotation_forms_agree():
    half = np.sqrt(0.5)
    quaternion = pa.Cuboid([0, 0, 0], [1, 2, 3], rotation=[half, 0, 0, half])  # 90 deg about z
    matrix = pa.Cuboid([0, 0, 0], [1, 2, 3], rotation=[[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    x = np.array([[2.0, 0.3, 0.1], [0.1, 3.0, -1.0]])
    np.testing.assert_allclose(
        pa.ObstacleSet([quaternion]).gamma(x), pa.ObstacleSet([matrix]).gamma(x), atol=1e-12
    )
    angle = pa.Ellipsoid([0, 0], [2, 1], rotation=np.pi / 2)
    # rotated by 90 deg, the long axis points along y
    np.testing.assert_allclose(pa.ObstacleSet([angle]).gamma([[0, 2.0], [1.0, 0]])[:, 0], 1.0)


def test_reference_point_must_lie_inside():
    pa.Cuboid([0, 0], [1, 1], reference_point=[0.45, 0.45])
    with pytest.raises(InvalidGeometryError, match="reference_point"):
        pa.Cuboid([0, 0], [1, 1], reference_point=[0.6, 0.0])
    with pytest.raises(InvalidGeometryError, match="reference_point"):
        pa.Ellipsoid([0, 0], [1, 1], reference_point=[1.0, 0.0])
    # the margin enlarges the admissible region
    pa.Cuboid([0, 0], [1, 1], margin=0.2, reference_point=[0.6, 0.0])


def test_concave_corner_from_two_boxes_sharing_a_reference_point():
    corner = np.array([-0.9, -0.2])
    boxes = pa.ObstacleSet(
        [
            pa.Cuboid(corner + [-0.5, 0], [1.3, 0.3], margin=0.15, reference_point=[0.5, 0]),
            pa.Cuboid(
                corner + [0, -0.5],
                [1.3, 0.3],
                rotation=np.pi / 2,
                margin=0.15,
                reference_point=[0.5, 0],
            ),
        ]
    )
    np.testing.assert_allclose(boxes[0].reference_point, corner)
    np.testing.assert_allclose(boxes[1].reference_point, corner)
    assert np.all(boxes.gamma(corner) < 1e-12)


def test_batch_shapes_and_empty_set(rng):
    scene = pa.ObstacleSet(
        [random_obstacle(rng, 3, "cuboid"), random_obstacle(rng, 3, "ellipsoid")]
    )
    x = rng.standard_normal((4, 5, 3))
    geometry = scene.evaluate(x)
    assert geometry.gamma.shape == (4, 5, 2)
    assert geometry.normal.shape == (4, 5, 2, 3)
    assert geometry.reference_direction.shape == (4, 5, 2, 3)
    assert geometry.distance.shape == (4, 5, 2)
    single = scene.evaluate(x[1, 2])
    np.testing.assert_array_equal(single.gamma, geometry.gamma[1, 2])
    empty = pa.ObstacleSet([], dimension=3)
    assert empty.evaluate(x).gamma.shape == (4, 5, 0)
    assert np.all(empty.min_gamma(x) == np.inf)
    with pytest.raises(ShapeError, match="dimension"):
        pa.ObstacleSet([])


def test_unit_normals_and_directions(rng):
    for n in DIMENSIONS:
        scene = pa.ObstacleSet(shapes_in(n, rng))
        x = rng.uniform(-5, 5, (400, n))
        geometry = scene.evaluate(x)
        np.testing.assert_allclose(np.linalg.norm(geometry.normal, axis=-1), 1.0, atol=1e-12)
        np.testing.assert_allclose(
            np.linalg.norm(geometry.reference_direction, axis=-1), 1.0, atol=1e-12
        )
        # star shapes: the normal never points back toward the reference point
        assert np.all(np.einsum("pki,pki->pk", geometry.normal, geometry.reference_direction) > 0)


def test_moving_obstacles_step_and_velocity():
    box = pa.Cuboid([0, 0], [1, 1], linear_velocity=[1.0, 0.5], angular_velocity=2.0)
    scene = pa.ObstacleSet([box])
    assert scene.is_moving
    np.testing.assert_allclose(scene.velocity([1.0, 0.0])[0], [1.0, 0.5 + 2.0])
    before = scene.gamma([3.0, 0.0])
    scene.step(0.5)
    np.testing.assert_allclose(scene[0].center, [0.5, 0.25])
    np.testing.assert_allclose(scene[0].rotation[0, 0], np.cos(1.0))
    assert scene.gamma([3.0, 0.0])[0] != before[0]
    spinning = pa.ObstacleSet([pa.Ellipsoid([0, 0, 0], [1, 1, 1], angular_velocity=[0, 0, 1.0])])
    np.testing.assert_allclose(spinning.velocity([1.0, 0, 0])[0], [0, 1.0, 0])


def test_set_pose_updates_the_evaluation():
    scene = pa.ObstacleSet([pa.Ellipsoid([0, 0], [1, 1])])
    scene.set_pose(0, center=[2.0, 0.0])
    assert scene.gamma([2.0, 0.0])[0] == 0.0
    np.testing.assert_allclose(scene[0].center, [2.0, 0.0])


def test_star_shape_closed_form(rng):
    star = pa.StarShape([0.5, 0.5], radius=1.0, amplitude=0.3, n_lobes=4, margin=0.1)
    theta = rng.uniform(0, 2 * np.pi, 100)
    d = rng.uniform(0.1, 3.0, 100)
    x = 0.5 + d[:, None] * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    rho = 1.1 + 0.3 * np.cos(4 * theta)
    expected = np.where(d >= rho, 1 + d - rho, d / rho)
    np.testing.assert_allclose(pa.ObstacleSet([star]).gamma(x)[:, 0], expected, rtol=1e-12)


@pytest.mark.parametrize("kind", ["ellipsoid", "cuboid", "ray", "star"])
@pytest.mark.parametrize("seed", range(3))
def test_bounding_radius_contains_the_inflated_shape(kind, seed):
    from helpers import varied_obstacle

    rng = np.random.default_rng(seed)
    obstacle = varied_obstacle(rng, 2 if kind == "star" else int(rng.integers(2, 5)), kind)
    directions = rng.normal(size=(500, obstacle.dimension))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    beyond = obstacle.center + 1.001 * obstacle.bounding_radius * directions
    assert np.all(pa.ObstacleSet([obstacle]).gamma(beyond) > 1.0)
