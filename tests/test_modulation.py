"""Avoidance velocity by modulation (eq:modulated_ds, eq:eigenvalues)."""

import numpy as np
import pytest

import passive_avoid as pa
from helpers import random_obstacle, random_scene, unit


def closed_form(obstacle, x, f_b, tail_effect):
    """``E diag(lambda_r, lambda_e, ...) E^{-1} f_b`` with an explicit basis E."""
    geometry = pa.ObstacleSet([obstacle]).evaluate(x)
    out = np.empty_like(f_b)
    for p in range(x.shape[0]):
        gamma, n, r = (
            geometry.gamma[p, 0],
            geometry.normal[p, 0],
            geometry.reference_direction[p, 0],
        )
        tangents = pa.orthonormal_basis(n)[:, 1:]
        E = np.column_stack([r, tangents])
        coefficients = np.linalg.solve(E, f_b[p])
        lambda_r, lambda_e = (1 - 1 / gamma, 1 + 1 / gamma) if gamma > 1 else (0.0, 2.0)
        if coefficients[0] > 0 and not tail_effect:
            lambda_r = 1.0
        lambdas = np.full(x.shape[1], lambda_e)
        lambdas[0] = lambda_r
        out[p] = E @ (lambdas * coefficients)
    return out


@pytest.mark.parametrize("n", [2, 3, 5])
@pytest.mark.parametrize("tail_effect", [True, False])
def test_single_obstacle_equals_the_closed_form(n, tail_effect, rng):
    for kind in ["ellipsoid", "cuboid"] + (["star"] if n == 2 else []):
        obstacle = random_obstacle(rng, n, kind)
        x = obstacle.center + rng.uniform(-4, 4, (60, n))
        f_b = rng.standard_normal((60, n))
        ds = pa.ModulationAvoider(
            lambda p, f=f_b: f, pa.ObstacleSet([obstacle]), tail_effect=tail_effect
        )
        np.testing.assert_allclose(ds(x), closed_form(obstacle, x, f_b, tail_effect), atol=1e-10)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_velocity_never_points_into_an_obstacle_on_its_surface(n, rng):
    checked = 0
    for _ in range(5):
        scene = random_scene(rng, n, 4)
        ds = pa.ModulationAvoider(pa.ConstantVelocity(unit(rng, n)), scene)
        # points on the surface of obstacle 0 along random rays from its reference point
        obstacle = scene[0]
        directions = unit(rng, (200, n))
        single = pa.ObstacleSet([obstacle])
        lo, hi = np.zeros(200), np.full(200, 20.0)
        for _ in range(80):  # bisection on Gamma = 1 along each ray
            mid = 0.5 * (lo + hi)
            outside = single.gamma(obstacle.reference_point + mid[:, None] * directions)[:, 0] > 1
            hi = np.where(outside, mid, hi)
            lo = np.where(outside, lo, mid)
        x = obstacle.reference_point + hi[:, None] * directions
        geometry = scene.evaluate(x)
        on_surface = np.abs(geometry.gamma[:, 0] - 1) < 1e-9
        nearest = geometry.gamma.argmin(axis=-1) == 0
        f = ds(x)
        radial = np.einsum("pi,pi->p", f, geometry.normal[:, 0])
        assert np.all(radial[on_surface & nearest] >= -1e-9)
        checked += int(np.count_nonzero(on_surface & nearest))
    assert checked >= 250  # of the 1000 surface points, those not hidden by another obstacle


def test_far_obstacle_does_not_change_the_single_obstacle_result(rng):
    near = pa.Ellipsoid([0, 0, 0], [1, 0.5, 0.7], margin=0.1)
    base = pa.LinearAttractor([5, 0, 0], max_speed=1.0)
    x = rng.uniform(-3, 3, (100, 3))
    single = pa.ModulationAvoider(base, pa.ObstacleSet([near]))(x)
    for distance in (1e2, 1e4, 1e6):
        far = pa.Cuboid([distance, 0, 0], [1, 1, 1])
        both = pa.ModulationAvoider(base, pa.ObstacleSet([near, far]))(x)
        error = np.max(np.linalg.norm(both - single, axis=-1))
        assert error < 20 / distance


def test_duplicated_obstacle_equals_the_single_obstacle(rng):
    box = pa.Cuboid([0, 0], [1, 2], margin=0.1)
    base = pa.LinearAttractor([4, 1])
    x = rng.uniform(-3, 3, (200, 2))
    np.testing.assert_allclose(
        pa.ModulationAvoider(base, pa.ObstacleSet([box, box, box]))(x),
        pa.ModulationAvoider(base, pa.ObstacleSet([box]))(x),
        atol=1e-12,
    )


@pytest.mark.parametrize("n", [2, 3, 6])
def test_output_is_finite_and_bounded(n, rng):
    scene = random_scene(rng, n, 6)
    base = pa.ConstantVelocity(unit(rng, n))
    ds = pa.ModulationAvoider(base, scene)
    x = rng.uniform(-5, 5, (2000, n))
    x[:6] = [o.reference_point for o in scene]  # exactly at reference points
    f = ds(x)
    assert np.all(np.isfinite(f))
    geometry = scene.evaluate(x)
    rn = np.einsum("pki,pki->pk", geometry.reference_direction, geometry.normal).min(axis=-1)
    assert np.all(np.linalg.norm(f, axis=-1) <= 2.0 / rn + 1e-9)


def test_zero_base_velocity_gives_zero(rng):
    scene = random_scene(rng, 3, 3)
    ds = pa.ModulationAvoider(pa.ConstantVelocity([0.0, 0.0, 0.0]), scene)
    assert np.all(ds(rng.uniform(-3, 3, (50, 3))) == 0.0)


def test_far_from_obstacles_the_base_velocity_is_kept():
    ds = pa.ModulationAvoider(
        pa.ConstantVelocity([1.0, 0.0]), pa.ObstacleSet([pa.Ellipsoid([0, 0], [1, 1])])
    )
    f = ds([[-1e7, 3.0]])
    np.testing.assert_allclose(f, [[1.0, 0.0]], atol=1e-6)


def test_tail_effect_reading():
    circle = pa.ObstacleSet([pa.Ellipsoid([0, 0], [1, 1])])
    behind = np.array([[2.0, 0.0]])
    leaving = pa.ModulationAvoider(pa.ConstantVelocity([1.0, 0.0]), circle)
    np.testing.assert_allclose(leaving(behind), [[1.0, 0.0]])
    plain = pa.ModulationAvoider(pa.ConstantVelocity([1.0, 0.0]), circle, tail_effect=True)
    np.testing.assert_allclose(plain(behind), [[0.5, 0.0]])  # lambda_r = 1 - 1/2


def test_moving_obstacle_is_avoided_in_its_own_frame(rng):
    v = np.array([0.3, -0.2])
    moving = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1], linear_velocity=v)])
    x = rng.uniform(-2, 2, (100, 2))
    # moving with the obstacle means zero relative velocity: nothing to modulate
    np.testing.assert_allclose(
        pa.ModulationAvoider(pa.ConstantVelocity(v), moving)(x), np.tile(v, (100, 1)), atol=1e-12
    )
    static = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1])])
    f_b = np.array([1.0, 0.5])
    relative = pa.ModulationAvoider(pa.ConstantVelocity(f_b - v), static)(x)
    np.testing.assert_allclose(
        pa.ModulationAvoider(pa.ConstantVelocity(f_b), moving)(x), relative + v, atol=1e-12
    )


def test_linear_attractor_cap_and_callable_base():
    attractor = pa.LinearAttractor([1.0, 1.0], gain=2.0, max_speed=1.0)
    np.testing.assert_allclose(attractor([[1.0, 0.9]]), [[0.0, 0.2]])
    np.testing.assert_allclose(np.linalg.norm(attractor([[-5.0, 1.0]])), 1.0)
    ds = pa.ModulationAvoider(lambda x: np.ones_like(x), pa.ObstacleSet([], dimension=2))
    np.testing.assert_allclose(ds(np.zeros((3, 2))), np.ones((3, 2)))


def test_velocity_opposite_to_the_base_survives_the_direction_space_mean():
    # on the symmetry line of an oncoming obstacle f_o is antiparallel to f_b
    v = np.array([-1.0, 0.0])
    box = pa.Cuboid([2.0, 0.0], [0.5, 0.5], linear_velocity=v)
    x = np.array([[1.5, 0.0]])  # Gamma = 1.25: f = 2 (1 - 1/1.25) - 1 = -0.6
    base = pa.ConstantVelocity([1.0, 0.0])
    single = pa.ModulationAvoider(base, pa.ObstacleSet([box]))(x)
    np.testing.assert_allclose(single, [[-0.6, 0.0]], atol=1e-12)  # retreats
    doubled = pa.ModulationAvoider(base, pa.ObstacleSet([box, box]))(x)
    np.testing.assert_allclose(doubled, single, atol=1e-12)
