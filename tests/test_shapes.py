"""Capsules, cylinders, half-spaces, boundaries and the per-point inflation: closed forms,
finite-difference normals, continuity and bad input."""

from __future__ import annotations

import numpy as np
import pytest

import passive_avoid as pa
from helpers import cylinder_sdf, random_rotation, segment_distance, unit
from passive_avoid.exceptions import InvalidGeometryError, InvalidParameterError


def fd_normal(obstacles, x, index=0, h=1e-6):
    grad = np.empty_like(x)
    for i in range(x.shape[0]):
        step = np.zeros_like(x)
        step[i] = h
        grad[i] = (obstacles.gamma(x + step)[index] - obstacles.gamma(x - step)[index]) / (2 * h)
    return grad / np.linalg.norm(grad)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_capsule_distance_is_the_distance_to_the_segment_minus_the_radius(rng, n):
    start, end = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    capsule = pa.Capsule(start, end, 0.3, margin=0.1, distance_scaling=0.5)
    obstacles = pa.ObstacleSet([capsule])
    x = rng.uniform(-3, 3, (500, n))
    expected = segment_distance(x, start, end) - 0.4
    geometry = obstacles.evaluate(x)
    np.testing.assert_allclose(geometry.distance[:, 0], expected, atol=1e-12)
    outside = expected > 0
    np.testing.assert_allclose(geometry.gamma[outside, 0], 1 + expected[outside] / 0.5, atol=1e-12)
    assert np.all(geometry.gamma[~outside, 0] <= 1.0)
    np.testing.assert_allclose(capsule.start, start, atol=1e-12)
    np.testing.assert_allclose(capsule.end, end, atol=1e-12)


def test_cylinder_distance_is_the_exact_distance_to_the_rounded_cylinder(rng):
    for _ in range(5):
        axis = unit(rng, 3)
        center = rng.uniform(-1, 1, 3)
        margin = float(rng.uniform(-0.05, 0.2))
        cylinder = pa.Cylinder(center, axis, 0.4, 0.6, margin=margin)
        x = rng.uniform(-3, 3, (400, 3))
        local = (x - center) @ cylinder.rotation
        expected = cylinder_sdf(local, 0.4 + min(margin, 0), 0.6 + min(margin, 0)) - max(margin, 0)
        distance = pa.ObstacleSet([cylinder]).distance(x)[:, 0]
        np.testing.assert_allclose(distance, expected, atol=1e-12)
        np.testing.assert_allclose(cylinder.axis, axis, atol=1e-12)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_half_space_gamma_distance_and_directions(rng, n):
    point, normal = rng.uniform(-1, 1, n), unit(rng, n)
    plane = pa.HalfSpace(point, normal * 3.0, margin=0.2, distance_scaling=0.5)
    x = rng.uniform(-4, 4, (300, n))
    d = (x - point) @ normal - 0.2
    geometry = pa.ObstacleSet([plane]).evaluate(x)
    np.testing.assert_allclose(geometry.distance[:, 0], d, atol=1e-12)
    expected = np.where(d >= 0, 1 + d / 0.5, 1 / (1 - d / 0.5))
    np.testing.assert_allclose(geometry.gamma[:, 0], expected, rtol=1e-12)
    np.testing.assert_allclose(geometry.normal[:, 0], np.broadcast_to(normal, x.shape), atol=1e-12)
    np.testing.assert_allclose(geometry.reference_direction[:, 0], geometry.normal[:, 0])
    assert np.all(geometry.gamma > 0)


def test_gamma_is_one_on_sampled_inflated_surfaces(rng):
    shapes = [
        pa.Capsule([0, 0, 0], [1, 0.5, 0], 0.2, margin=0.1),
        pa.Cylinder([0, 0, 0], [0, 1, 1], 0.3, 0.5, margin=0.1),
        pa.Cylinder([0, 0, 0], [1, 0, 0], 0.3, 0.5, margin=-0.05),
    ]
    for shape in shapes:
        obstacles = pa.ObstacleSet([shape])
        for direction in unit(rng, (40, 3)):
            lo, hi = 0.0, 10.0
            for _ in range(100):
                mid = 0.5 * (lo + hi)
                lo, hi = (
                    (mid, hi)
                    if obstacles.distance(shape.reference_point + mid * direction)[0] < 0
                    else (lo, mid)
                )
            surface = shape.reference_point + lo * direction
            assert abs(obstacles.gamma(surface)[0] - 1.0) < 1e-9
            inside = shape.reference_point + 0.5 * lo * direction
            np.testing.assert_allclose(obstacles.gamma(inside)[0], 0.5, rtol=1e-9)


def test_normals_match_finite_differences_of_gamma(rng):
    room = pa.Boundary(pa.Cuboid([0, 0, 1.5], [4, 3, 3], margin=0.2), margin=0.1)
    shapes = [
        pa.Capsule([0, 0, 0], [1, 0.5, 0.2], 0.2, margin=0.1, distance_scaling=0.7),
        pa.Cylinder([0, 0, 0], [0.2, 1, 1], 0.3, 0.5, margin=0.1),
        pa.HalfSpace([0, 0, 0], [0.3, 0.1, 1.0]),
        room,
        pa.Boundary(pa.Ellipsoid([0, 0, 0], [2, 1.5, 1]), margin=0.05),
    ]
    for shape in shapes:
        obstacles = pa.ObstacleSet([shape])
        points = shape.reference_point + rng.uniform(-2.5, 2.5, (60, 3))
        for x in points:
            gamma = obstacles.gamma(x)[0]
            if abs(gamma - 1.0) < 1e-3 or gamma > 1e6:
                continue
            np.testing.assert_allclose(obstacles.normal(x)[0], fd_normal(obstacles, x), atol=2e-5)


def test_boundary_gamma_free_space_wall_and_continuity(rng):
    box = pa.Cuboid([0, 0, 1.5], [4, 3, 3], distance_scaling=0.5)
    room = pa.ObstacleSet([pa.Boundary(box)])
    center = np.array([0, 0, 1.5])
    geometry = room.evaluate(
        center + np.array([[1.0, 0, 0], [1.9, 0, 0], [2.0, 0, 0], [2.5, 0, 0]])
    )
    gamma = geometry.gamma[:, 0]
    assert gamma[0] > gamma[1] > 1.0  # free space: Gamma > 1, growing away from the wall
    assert gamma[2] == pytest.approx(1.0, abs=1e-12)  # on the wall
    assert 0 < gamma[3] < 1.0  # in the wall
    np.testing.assert_allclose(
        geometry.normal[:, 0], np.broadcast_to([-1.0, 0, 0], (4, 3)), atol=1e-12
    )
    np.testing.assert_allclose(geometry.distance[:, 0], [1.0, 0.1, 0.0, -0.5], atol=1e-12)
    # near the wall ~ 1 + distance / R0 (ray distance; here along the x axis)
    assert gamma[1] == pytest.approx(1 + 0.1 / 0.5 * 2.0 / 1.9, rel=1e-12)
    # at the reference point the influence vanishes: Gamma is huge but finite
    assert 1e299 < room.gamma(center)[0] < np.inf
    # continuity across the wall and along a random path
    path = center + np.linspace(0, 3.0, 20001)[:, None] * unit(rng, 3)
    g = room.gamma(path)[:, 0]
    steps = np.abs(np.diff(g))
    assert np.max((steps / g[1:])[1000:]) < 2e-3  # no jump (relative: Gamma ~ 1 / t)
    normals = room.normal(path)[:, 0]
    turn = np.linalg.norm(np.diff(normals, axis=0), axis=1)
    assert np.max(turn[100:]) < 1e-2


def test_boundary_keeps_agents_inside_a_room():
    room = pa.ObstacleSet([pa.Boundary(pa.Cuboid([0, 0], [4, 4], distance_scaling=0.3))])
    ds = pa.ModulationAvoider(pa.LinearAttractor([5.0, 0.5]), room)  # attractor outside
    controller = pa.ObstacleAwareController(room, 90, 80, 10)
    run = pa.simulate(controller, ds, pa.PointMass(1.0, 0.01), [0.0, 0.0], steps=1500)
    assert np.all(np.isfinite(run.position))
    assert run.distance.min() > 0  # never reaches the wall
    assert run.final_position[0, 0] > 1.5  # but goes toward it


@pytest.mark.parametrize("n", [2, 3])
def test_inflation_equals_distance_minus_radius_for_euclidean_shapes(rng, n):
    shapes = [
        pa.Cuboid(
            rng.uniform(-1, 1, n),
            rng.uniform(0.3, 1, n),
            rotation=random_rotation(rng, n),
            margin=0.1,
        ),
        pa.Cuboid(rng.uniform(-1, 1, n), rng.uniform(0.5, 1, n), margin=-0.1),
        pa.Capsule(rng.uniform(-1, 1, n), rng.uniform(-1, 1, n), 0.2, margin=0.05),
        pa.HalfSpace(rng.uniform(-1, 1, n), unit(rng, n)),
    ]
    if n == 3:
        shapes.append(pa.Cylinder(rng.uniform(-1, 1, 3), unit(rng, 3), 0.3, 0.4, margin=0.05))
    obstacles = pa.ObstacleSet(shapes)
    x = rng.uniform(-3, 3, (400, n))
    radii = rng.uniform(0, 0.3, 400)
    plain = obstacles.evaluate(x)
    grown = obstacles.evaluate(x, inflation=radii)
    np.testing.assert_allclose(grown.distance, plain.distance - radii[:, None], atol=1e-12)
    far = plain.distance - radii[:, None] > 0
    scaling = np.array([s.distance_scaling for s in shapes])
    expected = 1 + (plain.distance - radii[:, None]) / scaling
    np.testing.assert_allclose(grown.gamma[far], expected[far], rtol=1e-12)
    np.testing.assert_allclose(grown.normal[far], plain.normal[far], atol=1e-9)
    # a scalar is the same radius for every point
    np.testing.assert_array_equal(
        obstacles.evaluate(x, inflation=0.2).gamma,
        obstacles.evaluate(x, inflation=np.full(400, 0.2)).gamma,
    )


def test_inflation_of_ray_shapes_and_boundaries_reads_as_a_larger_margin(rng):
    n = 3
    ellipsoid = pa.Ellipsoid([0, 0, 0], [1.0, 0.5, 0.8], margin=0.1)
    grown = pa.Ellipsoid([0, 0, 0], [1.0, 0.5, 0.8], margin=0.3)
    x = rng.uniform(-3, 3, (300, n))
    np.testing.assert_allclose(
        pa.ObstacleSet([ellipsoid]).evaluate(x, inflation=0.2).gamma,
        pa.ObstacleSet([grown]).gamma(x),
        rtol=1e-12,
    )
    sphere = pa.ObstacleSet([pa.Ellipsoid([0, 0, 0], [0.5, 0.5, 0.5])])
    np.testing.assert_allclose(
        sphere.distance(
            x,
        )
        - 0.2,
        sphere.evaluate(x, inflation=0.2).distance,
        atol=1e-12,
    )
    # a boundary shrinks: the same as a boundary with that margin, while it fits
    box = pa.Cuboid([0, 0, 0], [4, 3, 2], margin=0.1)
    room = pa.ObstacleSet([pa.Boundary(box)])
    smaller = pa.ObstacleSet([pa.Boundary(box, margin=0.25)])
    inside = rng.uniform(-1.5, 1.5, (200, 3)) * [1, 0.7, 0.5]
    np.testing.assert_allclose(
        room.evaluate(inside, inflation=0.25).gamma, smaller.gamma(inside), rtol=1e-12
    )
    np.testing.assert_allclose(
        room.evaluate(inside, inflation=0.25).distance, room.distance(inside) - 0.25, atol=1e-12
    )
    # a sphere larger than the room: finite, continuous in the radius
    big = room.evaluate(inside, inflation=np.full(200, 5.0))
    assert np.all(np.isfinite(big.gamma)) and np.all(big.gamma > 0)


def test_inflation_in_the_fused_avoidance_and_force_kernels(rng):
    obstacles = pa.ObstacleSet(
        [
            pa.Cuboid([1, 0, 0], [0.4, 0.4, 0.4], margin=0.05, distance_scaling=0.3),
            pa.Capsule([0, 1, 0], [0, 1, 1], 0.1, distance_scaling=0.3),
            pa.HalfSpace([0, 0, -0.5], [0, 0, 1]),
        ]
    )
    ds = pa.ModulationAvoider(pa.LinearAttractor([3, 0, 0]), obstacles)
    controller = pa.ObstacleAwareController(obstacles, 160, 64, 16)
    x = rng.uniform(-1, 1, (20, 3))
    xdot = rng.standard_normal((20, 3))
    radii = rng.uniform(0.0, 0.15, 20)
    geometry = obstacles.evaluate(x, inflation=radii)
    f = ds(x, inflation=radii)
    np.testing.assert_allclose(f, ds(x, geometry), rtol=1e-12, atol=1e-12)
    force = controller.force(x, xdot, f, inflation=radii)
    np.testing.assert_allclose(
        force, controller.force(x, xdot, f, geometry), rtol=1e-12, atol=1e-12
    )
    assert not np.allclose(f, ds(x))
    np.testing.assert_array_equal(ds(x, inflation=np.zeros(20)), ds(x))
    with pytest.raises(InvalidParameterError, match="inflation"):
        ds(x, inflation=-radii)
    with pytest.raises(pa.exceptions.ShapeError, match="inflation"):
        controller.force(x, xdot, f, inflation=np.ones(3))
    with pytest.raises(pa.exceptions.NonFiniteError, match="inflation"):
        obstacles.evaluate(x, inflation=np.full(20, np.nan))


@pytest.mark.parametrize(
    ("build", "argument"),
    [
        (lambda: pa.Capsule([0, 0], [0, 0], 0.1), "end"),
        (lambda: pa.Capsule([0, 0], [1, 0], 0.0), "radius"),
        (lambda: pa.Capsule([0, 0], [1, 0], 0.1, margin=-0.2), "margin"),
        (lambda: pa.Capsule([0, 0], [1, 0], 0.1, reference_point=[0.0, 0.9]), "reference_point"),
        (lambda: pa.Cylinder([0, 0, 0], [0, 0, 0], 0.1, 0.2), "axis"),
        (lambda: pa.Cylinder([0, 0, 0], [0, 0, 1], 0.0, 0.2), "radius"),
        (lambda: pa.Cylinder([0, 0, 0], [0, 0, 1], 0.1, 0.0), "half_length"),
        (lambda: pa.HalfSpace([0, 0], [0, 0]), "normal"),
        (lambda: pa.Boundary(pa.HalfSpace([0, 0], [0, 1])), "shape"),
        (lambda: pa.Boundary(pa.Boundary(pa.Cuboid([0, 0], [1, 1]))), "shape"),
        (lambda: pa.Boundary(pa.Cuboid([0, 0], [1, 1]), margin=0.4), "margin"),
    ],
)
def test_degenerate_shapes_raise_naming_the_argument(build, argument):
    with pytest.raises(InvalidGeometryError, match=f"^{argument}"):
        build()


def test_set_poses_moves_obstacles_without_revalidation(rng):
    capsule = pa.Capsule([0, 0, 0], [1, 0, 0], 0.1)
    obstacles = pa.ObstacleSet([pa.Cuboid([3, 0, 0], [1, 1, 1]), capsule], moving=True)
    rotation = random_rotation(rng, 3)
    obstacles.set_poses([1], [[0.0, 2.0, 0.0]], [rotation], [[0.0, 1.0, 0.0]], [[0, 0, 0.5]])
    np.testing.assert_allclose(capsule.center, [0, 2, 0])
    np.testing.assert_allclose(capsule.rotation, rotation)
    moved = pa.ObstacleSet([pa.Capsule(capsule.start, capsule.end, 0.1)])
    x = rng.uniform(-2, 2, (50, 3))
    np.testing.assert_allclose(obstacles.distance(x)[:, 1], moved.distance(x)[:, 0], atol=1e-12)
    np.testing.assert_allclose(obstacles.velocity(np.array([0, 2.0, 0]))[1], [0, 1, 0])
    with pytest.raises(pa.exceptions.ShapeError, match="centers"):
        obstacles.set_poses([0, 1], [[0.0, 0, 0]])
