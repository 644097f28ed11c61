"""Energy, passivity, discrete-time bound and collision bound (sec. III-V, appendix)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import passive_avoid as pa
from passive_avoid.analysis import (
    collision_free_impact_speed,
    discrete_stability,
    discrete_stability_bound,
    energy_rate,
    kinetic_energy,
    non_passive_region,
    passivity_margin,
    stopping_distance,
    velocity_error_eigenvalues,
)


def test_kinetic_energy():
    assert kinetic_energy([3.0, 4.0], 2.0) == pytest.approx(25.0)
    np.testing.assert_allclose(kinetic_energy([[1.0, 0.0]], np.diag([4.0, 1.0])), [2.0])


def test_identity_damping_region_is_the_thales_circle(rng):
    f = np.array([1.2, -0.4])
    region = non_passive_region(np.eye(2), f)
    np.testing.assert_allclose(region.center, f / 2)
    np.testing.assert_allclose(region.semi_axes, np.linalg.norm(f) / 2)
    boundary = region.boundary(64)
    np.testing.assert_allclose(np.linalg.norm(boundary - f / 2, axis=-1), np.linalg.norm(f) / 2)
    np.testing.assert_allclose(passivity_margin(boundary, np.eye(2), f), 0.0, atol=1e-12)


@given(st.integers(0, 10**6), st.integers(2, 5))
def test_non_passive_region_is_where_the_margin_is_negative(seed, n):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    damping = a @ a.T + 0.1 * np.eye(n)
    f = rng.standard_normal(n)
    region = non_passive_region(damping, f)
    velocities = rng.standard_normal((200, n)) * 2
    margin = passivity_margin(velocities, damping, f)
    clear = np.abs(margin) > 1e-9
    np.testing.assert_array_equal(region.contains(velocities)[clear], margin[clear] < 0)
    # lemma:passivity: faster than f along every direction means passive for D = I
    fast = np.linalg.norm(velocities, axis=-1) >= np.linalg.norm(f)
    assert np.all(passivity_margin(velocities[fast], np.eye(n), f) >= -1e-12)


def test_energy_rate_matches_the_simulated_energy_change():
    controller = pa.ObstacleAwareController(
        pa.ObstacleSet([pa.Ellipsoid([0, 0], [1, 1])]), 20, 10, 2
    )
    x, v, f = np.array([1.5, 0.2]), np.array([-0.5, 0.4]), np.array([0.1, 1.0])
    D = controller.damping(x, v, f)
    dt = 1e-7
    v_next = v + dt * D @ (f - v)
    measured = (kinetic_energy(v_next) - kinetic_energy(v)) / dt
    assert measured == pytest.approx(float(energy_rate(v, D, f)), rel=1e-5)


def test_recommended_gains_and_the_bound():
    gains = pa.recommended_gains(mass=2.0, dt=0.01)
    assert gains == pytest.approx((400.0, 200.0, 20.0))
    assert discrete_stability_bound(2.0, 0.01) == pytest.approx(400.0)
    assert pa.check_discrete_stability(gains, 2.0, 0.01).stable  # inclusive bound
    with pytest.raises(pa.UnstableGainsError, match=r"400"):
        pa.check_discrete_stability([401.0, 10.0], 2.0, 0.01)
    controller = pa.ObstacleAwareController(pa.ObstacleSet([], dimension=2), 250, 100, 10)
    with pytest.raises(pa.UnstableGainsError, match="bound"):
        pa.check_discrete_stability(controller, np.diag([1.0, 3.0]), 0.01)
    verdict = discrete_stability([1.0 / 0.01], 1.0, 0.01)
    assert verdict.spectral_radius == pytest.approx(0.0)  # deadbeat


def test_velocity_error_eigenvalues():
    eig = velocity_error_eigenvalues(np.diag([200.0, 100.0]), 1.0, 0.01)
    np.testing.assert_allclose(sorted(eig.real), [-1.0, 0.0])


def test_collision_bound_functions():
    assert collision_free_impact_speed(40.0, 0.5, 2.0) == pytest.approx(10.0)
    assert stopping_distance(10.0, 40.0, 2.0) == pytest.approx(0.5)


@pytest.mark.parametrize("k", [0.5, 1.0, 2.0, 2.1, 2.5])
def test_discrete_time_scene_one(k):
    """The authors' "discrete time 1" scene: f = (1, 0), dt 0.4, xdot0 = (1, -1)."""
    dt = 0.4
    plant = pa.PointMass(1.0, dt)
    controller = pa.VelocityPreservingController(0.9 * k / dt, 1.0 * k / dt)
    result = pa.simulate(
        controller,
        pa.ConstantVelocity([1.0, 0.0]),
        plant,
        [0.0, 0.0],
        [1.0, -1.0],
        steps=100,
        allow_unstable=True,
    )
    error = result.velocity[:, 0] - [1.0, 0.0]
    if k == 1.0:
        # s = m / dt across the motion: deadbeat, corrected in one step
        assert abs(error[1, 1]) < 1e-12
    if k == 2.0:
        # eigenvalue -1 across: the error flips sign every step without decaying
        np.testing.assert_allclose(error[1:6, 1], [1, -1, 1, -1, 1], atol=1e-12)
    if k > 2.0:
        assert np.abs(error[-1]).max() > 1e3
    if k < 2.0:
        assert np.abs(error[-1]).max() < 1e-6


def test_unstable_gains_raise_in_simulation_unless_allowed():
    dt = 0.01
    controller = pa.VelocityPreservingController(2.5 / dt, 2.5 / dt)
    plant = pa.PointMass(1.0, dt)
    with pytest.raises(pa.UnstableGainsError, match="200"):
        pa.simulate(controller, pa.ConstantVelocity([1.0, 0.0]), plant, [0.0, 0.0], steps=10)
    diverged = pa.simulate(
        controller,
        pa.ConstantVelocity([1.0, 0.0]),
        plant,
        [0.0, 0.0],
        [1.0, 1.0],
        steps=60,
        allow_unstable=True,
    )
    assert np.abs(diverged.final_velocity).max() > 1e9
    deadbeat = pa.VelocityPreservingController(1.0 / dt, 1.0 / dt)
    corrected = pa.simulate(
        deadbeat, pa.ConstantVelocity([1.0, 0.0]), plant, [0.0, 0.0], [1.0, 1.0], steps=1
    )
    np.testing.assert_allclose(corrected.final_velocity, [[1.0, 0.0]], atol=1e-12)
