"""The energy-tank controller (control/energy_tank.py)."""

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.control.energy_tank import EnergyTankController
from passive_avoid.exceptions import InvalidParameterError, ShapeError, UnstableGainsError
from passive_avoid.experiments.scenes import load_scene

DT = 0.02
BOX = pa.ObstacleSet([pa.Cuboid([0.0, 0.0], [0.6, 0.6], margin=0.15)])


def aware():
    return pa.ObstacleAwareController(BOX, 50.0, 40.0, 5.0, 3.0)


def tank(level=1.0, **kwargs):
    options = dict(dt=DT, initial_level=level, upper=2.0, stiffness_radius=1.0)
    options.update(kwargs)
    return EnergyTankController(aware(), [2.5, 0.0], 400.0, **options)


def test_far_from_the_attractor_with_a_full_tank_it_is_the_damping_controller(rng):
    controller = tank(2.0)
    x = rng.uniform(-2.5, -1.0, (50, 2))
    v, f = 0.3 * rng.standard_normal((50, 2)), 0.3 * rng.standard_normal((50, 2))
    diagnostics = controller.diagnostics(x, v, f)
    np.testing.assert_allclose(diagnostics.force, aware().force(x, v, f), atol=1e-12)
    assert np.all(diagnostics.switch == 1.0) and np.all(diagnostics.handover == 0.0)


def test_at_the_attractor_it_is_a_spring_damper():
    controller = tank(2.0)
    x = np.array([[2.4, 0.1]])
    d = controller.diagnostics(x, np.zeros((1, 2)), np.zeros((1, 2)))
    phi = (1 - 0.02) ** 2
    np.testing.assert_allclose(d.handover, [phi])
    np.testing.assert_allclose(d.stiffness_force, phi * 400.0 * np.array([[0.1, -0.1]]))


def _exact_energy(v, force, dt=DT, mass=1.0):
    return (
        dt * np.einsum("...i,...i->...", v, force)
        + 0.5 * dt**2 * np.einsum("...i,...i->...", force, force) / mass
    )


def test_injected_energy_never_exceeds_the_initial_tank_under_pushes(rng):
    """Net energy the controller puts into the plant <= initial level - lower, at every
    step, computed from the recorded forces and velocities (not from the tank)."""
    scene = load_scene("velocity_noise")
    obstacles = scene.build_obstacles()
    damping = pa.ObstacleAwareController(obstacles, 50.0, 40.0, 5.0, 3.0)
    controller = EnergyTankController(
        damping, [2.5, -1.0], 400.0, dt=DT, initial_level=0.5, upper=1.0, stiffness_radius=1.0
    )
    field = scene.dynamics.build(obstacles)
    kicks = [pa.Impulse(int(t), rng.normal(0, 60.0, (16, 2))) for t in range(0, 400, 7)]
    run = pa.simulate(controller, field, scene.build_plant(), np.tile([-2.5, 1.0], (16, 1)),
                      steps=400, impulses=kicks, velocity_noise=0.3, seed=3)  # fmt: skip
    energy = _exact_energy(run.velocity[:-1], run.force)
    cumulative = np.cumsum(energy, axis=0)
    assert cumulative.max() <= 0.5 + 1e-9
    assert np.all(controller.level >= 0.0) and np.all(controller.level <= 1.0)
    # the same run without a tank injects more than that (the non-passive region)
    plain = pa.simulate(damping, field, scene.build_plant(), np.tile([-2.5, 1.0], (16, 1)),
                        steps=400, impulses=kicks, velocity_noise=0.3, seed=3)  # fmt: skip
    assert np.cumsum(_exact_energy(plain.velocity[:-1], plain.force), axis=0).max() > 0.5


def test_tank_empty_switches_the_active_part_off():
    controller = tank()
    x, v, f = np.array([[-2.0, 0.5]]), np.array([[0.3, 0.0]]), np.array([[1.0, 0.0]])
    d = controller.diagnostics(x, v, f, level=0.0)
    assert d.switch[0] == 0.0
    np.testing.assert_allclose(d.force, d.damping_force)
    assert d.injected[0] <= 0.0 and d.next_level[0] >= 0.0


def test_zero_velocity_with_an_empty_tank_gives_no_force():
    controller = tank()
    d = controller.diagnostics([[-2.0, 0.5]], [[0.0, 0.0]], [[1.0, 0.0]], level=0.0)
    np.testing.assert_allclose(d.force, 0.0)
    assert np.all(np.isfinite(d.force))
    full = controller.diagnostics([[-2.0, 0.5]], [[0.0, 0.0]], [[1.0, 0.0]], level=2.0)
    np.testing.assert_allclose(full.force, aware().force([[-2.0, 0.5]], [[0, 0]], [[1, 0]]))


def test_the_step_never_overdraws_the_tank(rng):
    controller = tank()
    x = rng.uniform(-2.5, 2.5, (400, 2))
    v, f = 2 * rng.standard_normal((400, 2)), rng.standard_normal((400, 2))
    level = rng.uniform(0.0, 2.0, 400)
    d = controller.diagnostics(x, v, f, level=level)
    np.testing.assert_allclose(d.injected, _exact_energy(v, d.force), rtol=1e-12, atol=1e-15)
    assert np.all(d.level - d.injected >= -1e-12)
    assert np.all((d.switch >= 0) & (d.switch <= 1))


def test_tank_full_dissipates_the_overflow():
    controller = tank()
    # braking: the force takes energy out of the plant; the full tank cannot store it
    d = controller.diagnostics([[-2.0, 0.5]], [[2.0, 0.0]], [[0.5, 0.0]], level=2.0)
    assert d.injected[0] < 0
    assert d.next_level[0] == 2.0
    assert d.overflow[0] == pytest.approx(-d.injected[0])


def test_the_switch_off_is_smooth_in_the_tank_level():
    controller = tank(switch_level=0.5)
    levels = np.linspace(0.0, 1.0, 2001)
    states = np.tile([[-2.0, 0.5]], (levels.size, 1))
    v = np.tile([[0.0, 0.0]], (levels.size, 1))
    f = np.tile([[1e-3, 0.0]], (levels.size, 1))  # tiny injection: the quadratic cap is loose
    beta = controller.diagnostics(states, v + [1e-3, 0], f, level=levels).switch
    assert beta[0] == 0.0 and np.all(beta[levels >= 0.5] == 1.0)
    assert np.max(np.abs(np.diff(beta))) < 3.1 * (levels[1] - levels[0]) / 0.5  # C1 ramp


def test_state_is_per_agent_and_reset_refills():
    controller = tank(1.0)
    x, v, f = np.tile([[-2.0, 0.5]], (3, 1)), np.zeros((3, 2)), np.tile([[1.0, 0.0]], (3, 1))
    assert controller.level is None
    controller.force(x, v, f)
    assert controller.level.shape == (3,) and np.all(controller.level < 1.0)
    with pytest.raises(ShapeError, match="reset"):
        controller.force(x[:2], v[:2], f[:2])
    controller.reset()
    controller.force(x[:2], v[:2], f[:2])
    assert controller.level.shape == (2,)
    controller.reset([0.0, 2.0])
    np.testing.assert_allclose(controller.level, [0.0, 2.0])
    with pytest.raises(InvalidParameterError, match="level"):
        controller.reset(5.0)


def test_bad_arguments_are_named():
    with pytest.raises(InvalidParameterError, match="damping"):
        EnergyTankController(
            pa.ObstacleAwareController(BOX, 50.0, 40.0, 5.0, max_force=3.0), [0, 0], 1.0,
            dt=DT, initial_level=1.0, stiffness_radius=1.0,
        )  # fmt: skip
    with pytest.raises(UnstableGainsError):
        EnergyTankController(aware(), [0, 0], 1.0, dt=0.1, initial_level=1.0,
                             stiffness_radius=1.0)  # fmt: skip
    with pytest.raises(ShapeError, match="stiffness"):
        EnergyTankController(aware(), [0, 0], np.ones(3), dt=DT, initial_level=1.0,
                             stiffness_radius=1.0)  # fmt: skip
    with pytest.raises(InvalidParameterError, match="initial_level"):
        tank(3.0)
    with pytest.raises(InvalidParameterError, match="stiffness_radius"):
        tank(stiffness_radius=0.0)


@pytest.mark.parametrize("integrator", ["euler", "trapezoid"])
def test_converges_where_the_plain_controller_ends_in_a_limit_cycle(integrator):
    """Discrete-time scene 2 at k = 0.5: the plain controller orbits ~1.9 m from the
    attractor; with the tank controller (spring handing over within 3 m) it converges."""
    scene = load_scene("discrete_time_2")
    field = scene.dynamics.build(scene.build_obstacles())
    plant = pa.PointMass(1.0, 0.2, integrator)
    plain = pa.VelocityPreservingController(2.5, 2.5)
    controller = EnergyTankController(plain, [3.0, 0.0], 2.5**2 / 4, dt=0.2,
                                      initial_level=25.0, stiffness_radius=3.0)  # fmt: skip
    cycle = pa.simulate(plain, field, plant, np.zeros(2), steps=100)
    converged = pa.simulate(controller, field, plant, np.zeros(2), steps=100)
    orbit = np.linalg.norm(cycle.position[-20:, 0] - [3.0, 0.0], axis=-1)
    assert orbit.min() > 1.0
    assert np.linalg.norm(converged.final_position[0] - [3.0, 0.0]) < 1e-6
