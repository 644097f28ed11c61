"""Both passive controllers (eq:control_command .. eq:velocity_damping)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import passive_avoid as pa
from helpers import random_scene, unit

S_O, S_F, S_C = 200.0, 100.0, 20.0


def aware(obstacles, **kwargs):
    return pa.ObstacleAwareController(obstacles, S_O, S_F, S_C, 3.0, **kwargs)


def reference_damping(controller, x, xdot, f):
    """Straightforward evaluation of the equations with explicit bases Q (slow, clear)."""
    n = x.shape[0]
    s_o, s_f, s_c = controller.s_obstacle, controller.s_follow, controller.s_compliant
    speed = np.linalg.norm(f)
    s_c = s_c + max(0.0, 1 - speed / controller.speed_critical) * (s_f - s_c)
    q_f = f / speed if speed > 0 else np.zeros(n)
    if isinstance(controller, pa.ObstacleAwareController) and len(controller.obstacles):
        geometry = controller.obstacles.evaluate(x)
        gammas, normals = geometry.gamma, geometry.normal
        inside = gammas <= 1
        weights = inside.astype(float) if inside.any() else 1 / (gammas - 1)
        normal = (weights / weights.sum()) @ normals
        gamma = gammas.min()
    else:
        normal, gamma = np.zeros(n), np.inf
    d_gamma = np.clip((controller.gamma_critical - gamma) / (controller.gamma_critical - 1), 0, 1)
    w = d_gamma * np.linalg.norm(normal)
    w_p = d_gamma**2 * (1 - np.linalg.norm(normal) ** 2)
    Q_f = pa.orthonormal_basis(q_f if speed > 0 else np.eye(n)[0])
    S_f = w_p * s_o + (1 - w_p) * np.array([s_f] + [s_c] * (n - 1))
    D_f = Q_f @ np.diag(S_f) @ Q_f.T
    if w == 0:
        return D_f
    q_1 = normal / np.linalg.norm(normal)
    p = q_1 @ q_f
    Q_o = pa.orthonormal_basis(q_1, q_f)
    s_1 = s_o if (f - xdot) @ normal > 0 else s_c
    S_o = np.array([s_1, abs(p) * s_c + (1 - abs(p)) * s_f] + [s_c] * (n - 2))
    D_o = Q_o @ np.diag(S_o) @ Q_o.T
    return (1 - w) * D_f + w * D_o


@pytest.mark.parametrize("n", [2, 3, 4, 6])
def test_damping_matches_the_equations_with_explicit_bases(n, rng):
    scene = random_scene(rng, n, 5)
    controller = aware(scene, speed_critical=0.3)
    baseline = pa.VelocityPreservingController(S_F, S_C, speed_critical=0.3)
    x = rng.uniform(-4, 4, (80, n))
    xdot = rng.standard_normal((80, n))
    f = rng.standard_normal((80, n)) * rng.uniform(0, 1, (80, 1))
    D = controller.damping(x, xdot, f)
    D_base = baseline.damping(x, xdot, f)
    for p in range(80):
        np.testing.assert_allclose(
            D[p], reference_damping(controller, x[p], xdot[p], f[p]), rtol=1e-10, atol=1e-9
        )
        np.testing.assert_allclose(
            D_base[p], reference_damping(baseline, x[p], xdot[p], f[p]), rtol=1e-10, atol=1e-9
        )
    np.testing.assert_allclose(
        controller.force(x, xdot, f), np.einsum("pij,pj->pi", D, f - xdot), rtol=1e-10, atol=1e-9
    )


def test_far_away_the_damping_equals_the_baseline(rng):
    scene = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1], margin=0.2)])
    controller, baseline = aware(scene), pa.VelocityPreservingController(S_F, S_C)
    x = rng.uniform(-10, 10, (500, 2))
    far = scene.min_gamma(x) >= 3.0
    assert far.sum() > 100
    xdot, f = rng.standard_normal((500, 2)), rng.standard_normal((500, 2))
    np.testing.assert_allclose(
        controller.damping(x, xdot, f)[far], baseline.damping(x, xdot, f)[far], rtol=1e-13
    )


def test_pushed_toward_a_single_surface_gives_s_obstacle_along_the_normal():
    scene = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1])])
    x = np.array([0.5, 0.1])  # on the right face, Gamma = 1
    n = scene.normal(x)[0]
    D = aware(scene).damping(x, xdot=-n, f=[0.0, 1.0])  # (f - xdot) . n > 0: pushed inward
    np.testing.assert_allclose(D @ n, S_O * n, rtol=1e-12)
    leaving = aware(scene).damping(x, xdot=2 * n, f=[0.0, 1.0])
    np.testing.assert_allclose(leaving @ n, S_C * n, rtol=1e-12)


@pytest.mark.parametrize("n", [2, 3, 5])
def test_symmetric_narrow_passage_gives_isotropic_s_obstacle(n):
    errors = []
    for gap in (0.2, 0.02, 0.002, 0.0002):
        half = 0.5 + gap / 2
        left = pa.Cuboid(np.eye(n)[0] * -half, np.ones(n))
        right = pa.Cuboid(np.eye(n)[0] * half, np.ones(n))
        scene = pa.ObstacleSet([left, right])
        controller = aware(scene)
        x = np.zeros(n)
        diag = controller.diagnostics(x, np.zeros(n), np.eye(n)[1])
        assert diag.averaged_normal @ diag.averaged_normal < 1e-24  # |n| = 0
        errors.append(np.max(np.abs(diag.damping - S_O * np.eye(n))))
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-3 * S_O


@pytest.mark.parametrize("n", [2, 3, 6])
def test_force_is_continuous_across_the_leaving_compliance_switch(n, rng):
    scene = random_scene(rng, n, 3)
    controller = aware(scene)
    x = scene[0].reference_point + 1.3 * unit(rng, n)
    normal = controller.diagnostics(x, np.zeros(n), np.ones(n)).averaged_normal
    f = rng.standard_normal(n)
    tangent = unit(rng, n)
    tangent -= (tangent @ normal) / (normal @ normal) * normal
    on_switch = f - tangent  # (f - xdot) . n = 0
    for eps in (1e-2, 1e-4, 1e-6):
        inward = controller.force(x, on_switch - eps * normal, f)
        outward = controller.force(x, on_switch + eps * normal, f)
        # D jumps by w (s_o - s_c) q_1 q_1^T, which annihilates f - xdot on the switch,
        # so the force jumps only by O(|D| eps)
        assert np.linalg.norm(inward - outward) <= 2 * S_O * eps * np.linalg.norm(normal)
        assert not np.allclose(
            controller.damping(x, on_switch - eps * normal, f),
            controller.damping(x, on_switch + eps * normal, f),
        )


def test_force_is_continuous_as_the_desired_speed_vanishes(rng):
    scene = pa.ObstacleSet([pa.Ellipsoid([0, 0, 0], [1, 1, 1])])
    x, xdot = np.array([1.5, 0.2, 0.0]), np.array([0.3, -0.2, 0.1])
    direction = unit(rng, 3)
    at_zero = aware(scene).force(x, xdot, np.zeros(3))
    for speed in (1e-3, 1e-6, 1e-9):
        assert (
            np.linalg.norm(aware(scene).force(x, xdot, speed * direction) - at_zero) < 1e3 * speed
        )
    # zero desired velocity: isotropic damping s_follow for the baseline
    baseline = pa.VelocityPreservingController(S_F, S_C)
    np.testing.assert_allclose(baseline.damping(x, xdot, np.zeros(3)), S_F * np.eye(3))


def test_without_obstacles_the_aware_controller_is_the_baseline(rng):
    empty = pa.ObstacleSet([], dimension=4)
    x, xdot, f = (rng.standard_normal((50, 4)) for _ in range(3))
    np.testing.assert_array_equal(
        aware(empty).force(x, xdot, f), pa.VelocityPreservingController(S_F, S_C).force(x, xdot, f)
    )


def test_diagnostics_are_consistent(rng):
    scene = random_scene(rng, 3, 4)
    controller = aware(scene)
    x, xdot, f = (
        rng.uniform(-3, 3, (30, 3)),
        rng.standard_normal((30, 3)),
        rng.standard_normal((30, 3)),
    )
    d = controller.diagnostics(x, xdot, f)
    w = d.danger_weight[:, None, None]
    np.testing.assert_allclose(
        d.damping, (1 - w) * d.velocity_damping + w * d.obstacle_damping, atol=1e-10
    )
    np.testing.assert_allclose(d.damping, controller.damping(x, xdot, f))
    np.testing.assert_allclose(d.force, controller.force(x, xdot, f))
    np.testing.assert_allclose(d.min_gamma, scene.min_gamma(x))
    assert not hasattr(controller, "last_diagnostics")  # nothing stored on the object


def test_max_force_caps_the_norm(rng):
    scene = random_scene(rng, 2, 2)
    capped = aware(scene, max_force=5.0)
    x, xdot, f = (
        rng.uniform(-3, 3, (100, 2)),
        3 * rng.standard_normal((100, 2)),
        rng.standard_normal((100, 2)),
    )
    free = aware(scene).force(x, xdot, f)
    force = capped.force(x, xdot, f)
    np.testing.assert_array_less(np.linalg.norm(force, axis=-1), 5.0 + 1e-12)
    small = np.linalg.norm(free, axis=-1) <= 5.0
    np.testing.assert_allclose(force[small], free[small])


def test_gravity_compensation_is_added():
    controller = pa.VelocityPreservingController(
        10, 1, gravity_compensation=lambda x: np.ones_like(x) * [0, 9.81]
    )
    np.testing.assert_allclose(controller.force([0, 0], [0, 0], [1.0, 0]), [10.0, 9.81])


@st.composite
def states(draw):
    n = draw(st.integers(2, 6))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    scene = random_scene(rng, n, draw(st.integers(1, 6)))
    kind = draw(st.sampled_from(["random", "surface", "inside", "reference", "passage"]))
    x = rng.uniform(-4, 4, n)
    obstacle = scene[0]
    if kind == "reference":
        x = obstacle.reference_point
    elif kind in ("surface", "inside"):
        direction = unit(rng, n)
        single = pa.ObstacleSet([obstacle])
        lo, hi = 0.0, 20.0
        for _ in range(70):
            mid = 0.5 * (lo + hi)
            if single.gamma(obstacle.reference_point + mid * direction)[0] > 1:
                hi = mid
            else:
                lo = mid
        x = obstacle.reference_point + (lo if kind == "surface" else 0.5 * lo) * direction
    elif kind == "passage":
        scene = pa.ObstacleSet(
            [pa.Cuboid(-0.6 * np.eye(n)[0], np.ones(n)), pa.Cuboid(0.6 * np.eye(n)[0], np.ones(n))]
        )
        x = np.zeros(n)
    f = draw(st.sampled_from([0.0, 1e-12, 1e-3, 1.0, 10.0])) * unit(rng, n)
    xdot = draw(st.sampled_from([0.0, 1.0, 100.0])) * unit(rng, n)
    gains = sorted(rng.uniform(0.1, 500, 3), reverse=True)
    return scene, x, xdot, f, gains


@given(states())
def test_damping_is_symmetric_positive_definite_and_finite(state):
    scene, x, xdot, f, (s_o, s_f, s_c) = state
    for controller in (
        pa.ObstacleAwareController(scene, s_o, s_f, s_c, 3.0),
        pa.VelocityPreservingController(s_f, s_c),
    ):
        D = controller.damping(x, xdot, f)
        assert np.all(np.isfinite(D))
        np.testing.assert_allclose(D, D.T, atol=1e-9 * s_o)
        eigenvalues = np.linalg.eigvalsh(D)
        assert eigenvalues.min() >= 0.999 * min(s_c, s_f) - 1e-9
        assert eigenvalues.max() <= 1.001 * max(s_o, s_f) + 1e-9
        assert np.all(np.isfinite(controller.force(x, xdot, f)))
