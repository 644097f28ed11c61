"""The compiled fast path against straightforward NumPy evaluation of the equations.

Everything here is written from the paper / SPEC directly, point by point, with explicit
bases and no shared code with the kernels. Relative error must stay below 1e-9.
"""

import numpy as np
import pytest

import passive_avoid as pa
from helpers import box_sdf, random_rotation


def reference_geometry(obstacle, x):
    """Gamma and unit normal of one box (Euclidean) or centred ellipsoid at x."""
    local = obstacle.rotation.T @ (x - obstacle.center)
    if isinstance(obstacle, pa.Cuboid):
        half = obstacle.axes_lengths / 2
        sdf = box_sdf(local, half, obstacle.margin)
        assert sdf > 0  # the tests sample outside points only
        nearest = np.clip(local, -half, half)
        normal = (local - nearest) / np.linalg.norm(local - nearest)
        return 1 + sdf / obstacle.distance_scaling, obstacle.rotation @ normal, x - obstacle.center
    a = obstacle.semi_axes + obstacle.margin
    d = np.linalg.norm(local)
    u = local / d
    rho = 1 / np.linalg.norm(u / a)
    gamma = 1 + (d - rho) / obstacle.distance_scaling if d >= rho else d / rho
    # numerical gradient of Gamma in the local frame (the reference for the closed form)
    eps = 1e-6
    grad = np.zeros_like(local)
    for i in range(len(local)):
        step = np.zeros_like(local)
        step[i] = eps
        plus, minus = local + step, local - step
        values = []
        for q in (plus, minus):
            dq = np.linalg.norm(q)
            rq = 1 / np.linalg.norm(q / dq / a)
            values.append(1 + (dq - rq) / obstacle.distance_scaling if dq >= rq else dq / rq)
        grad[i] = (values[0] - values[1]) / (2 * eps)
    return gamma, obstacle.rotation @ (grad / np.linalg.norm(grad)), x - obstacle.center


def reference_velocity(obstacles, x, f_b):
    """Multi-obstacle modulation (SPEC 2) with explicit E bases and the direction space."""
    parts = [reference_geometry(o, x) for o in obstacles]
    gammas = np.array([g for g, _, _ in parts])
    velocities = []
    for gamma, normal, r in parts:
        r = r / np.linalg.norm(r)
        E = np.column_stack([r, pa.orthonormal_basis(normal)[:, 1:]])
        c = np.linalg.solve(E, f_b)
        lambdas = np.full(len(x), 1 + 1 / gamma)
        lambdas[0] = 1.0 if c[0] > 0 else 1 - 1 / gamma  # tail-effect reading
        velocities.append(E @ (lambdas * c))
    w = 1 / (gammas - 1)
    w /= w.sum()
    b = f_b / np.linalg.norm(f_b)
    tangent = np.zeros(len(x))
    for weight, f_o in zip(w, velocities, strict=True):
        k = f_o / np.linalg.norm(f_o)
        perp = k - (k @ b) * b
        angle = np.arctan2(np.linalg.norm(perp), k @ b)
        tangent += weight * angle * perp / np.linalg.norm(perp)
    angle = np.linalg.norm(tangent)
    direction = np.cos(angle) * b + np.sin(angle) * tangent / angle
    return (
        sum(weight * np.linalg.norm(f_o) for weight, f_o in zip(w, velocities, strict=True))
        * direction
    )


def scene(rng, n):
    obstacles = []
    for index in range(4):
        center = rng.uniform(-4, 4, n)
        rotation = random_rotation(rng, n)
        if index % 2:
            obstacles.append(pa.Cuboid(center, rng.uniform(0.4, 1.5, n), rotation=rotation,
                                       margin=float(rng.uniform(0, 0.2)),
                                       distance_scaling=float(rng.uniform(0.5, 2))))  # fmt: skip
        else:
            obstacles.append(pa.Ellipsoid(center, rng.uniform(0.3, 1.0, n), rotation=rotation,
                                          margin=float(rng.uniform(0, 0.2))))  # fmt: skip
    return pa.ObstacleSet(obstacles)


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_fast_avoidance_and_force_match_the_reference(n, rng):
    obstacles = scene(rng, n)
    f_b = rng.standard_normal(n)
    ds = pa.ModulationAvoider(pa.ConstantVelocity(f_b), obstacles)
    controller = pa.ObstacleAwareController(obstacles, 200, 100, 20, speed_critical=0.05)
    checked = 0
    for _ in range(400):
        x = rng.uniform(-6, 6, n)
        geometry = obstacles.evaluate(x)
        if np.any(geometry.distance <= 0.05):
            continue  # outside every obstacle, away from the surfaces
        expected_f = reference_velocity(obstacles, x, f_b)
        f = ds(x)
        np.testing.assert_allclose(
            f, expected_f, rtol=1e-9, atol=1e-9 * np.linalg.norm(expected_f)
        )
        xdot = rng.standard_normal(n)
        expected_force = reference_damping_force(controller, x, xdot, f)
        np.testing.assert_allclose(controller.force(x, xdot, f), expected_force, rtol=1e-9,
                                   atol=1e-9 * np.linalg.norm(expected_force))  # fmt: skip
        checked += 1
    assert checked > 50


def reference_damping_force(controller, x, xdot, f):
    from test_controllers import reference_damping

    return reference_damping(controller, x, xdot, f) @ (f - xdot)


def test_fast_geometry_matches_the_reference(rng):
    for n in (2, 3, 5):
        obstacles = scene(rng, n)
        for _ in range(200):
            x = rng.uniform(-6, 6, n)
            geometry = obstacles.evaluate(x)
            for k, obstacle in enumerate(obstacles):
                if geometry.distance[k] <= 0.01:
                    continue
                gamma, normal, _ = reference_geometry(obstacle, x)
                assert geometry.gamma[k] == pytest.approx(gamma, rel=1e-12)
                np.testing.assert_allclose(geometry.normal[k], normal, atol=2e-6)
