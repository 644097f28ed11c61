"""Point-mass plant and the batched closed-loop simulation."""

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.exceptions import InvalidParameterError, ShapeError


def qualitative_scene():
    """The authors' qualitative scene: three boxes, three starts, one impulse each."""
    obstacles = pa.ObstacleSet(
        [
            pa.Cuboid([0, 0], [0.6, 0.6], margin=0.15),
            pa.Cuboid([0, 1.5], [0.5, 0.5], margin=0.15),
            pa.Cuboid([1.0, 0.2], [0.3, 0.3], margin=0.15),
        ]
    )
    ds = pa.ModulationAvoider(pa.LinearAttractor([2.5, 0.5], gain=4, max_speed=2), obstacles)
    starts = np.array([(-2.2, 0.5), (-2.2, 1.8), (-2.2, -0.8)])
    kicks = pa.Impulse(100, np.array([[700, -700], [700, 350], [700, -700.0]]))
    return obstacles, ds, starts, kicks


def test_qualitative_scene_baseline_collides_and_ours_does_not():
    obstacles, ds, starts, kicks = qualitative_scene()
    plant = pa.PointMass(1.0, 0.01)
    baseline = pa.VelocityPreservingController(100, 20, speed_critical=0.1)
    ours = pa.ObstacleAwareController(obstacles, 200, 100, 20, 3.0, speed_critical=0.1)
    run = {
        name: pa.simulate(c, ds, plant, starts, steps=400, impulses=[kicks], obstacles=obstacles)
        for name, c in [("baseline", baseline), ("ours", ours)]
    }
    base_min = run["baseline"].distance.min(axis=0)
    ours_min = run["ours"].distance.min(axis=0)
    assert base_min[0] < 0 and base_min[1] < 0  # pushed into the lone obstacle / the gap
    assert ours_min[0] > 0 and ours_min[1] > 0
    assert abs(base_min[2] - ours_min[2]) < 0.1  # pushed away: nearly identical
    for result in run.values():
        np.testing.assert_allclose(result.final_position, np.tile([2.5, 0.5], (3, 1)), atol=0.05)


def test_integrators():
    x, v, f = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]]), np.array([[0.0, 2.0]])
    euler = pa.PointMass(2.0, 0.1).step(x, v, f)
    np.testing.assert_allclose(euler.position, [[0.1, 0.0]])
    np.testing.assert_allclose(euler.velocity, [[1.0, 0.1]])
    semi = pa.PointMass(2.0, 0.1, "semi-implicit").step(x, v, f)
    np.testing.assert_allclose(semi.position, [[0.1, 0.01]])
    trap = pa.PointMass(2.0, 0.1, "trapezoid").step(x, v, f)
    np.testing.assert_allclose(trap.position, [[0.1, 0.005]])
    matrix = pa.PointMass(np.diag([1.0, 4.0]), 0.1).step(x, v, f)
    np.testing.assert_allclose(matrix.velocity, [[1.0, 0.05]])
    with pytest.raises(InvalidParameterError, match="integrator"):
        pa.PointMass(1.0, 0.1, "rk4")


def test_seeded_runs_are_bit_for_bit_reproducible():
    obstacles, ds, starts, _ = qualitative_scene()
    controller = pa.ObstacleAwareController(obstacles, 50, 40, 5)
    plant = pa.PointMass(1.0, 0.02)
    kwargs = dict(
        steps=50,
        velocity_noise=[0.1, 0.5, 1.0],
        position_noise=0.01,
        measurement_noise=0.05,
        seed=7,
    )
    a = pa.simulate(controller, ds, plant, starts, **kwargs)
    b = pa.simulate(controller, ds, plant, starts, **kwargs)
    np.testing.assert_array_equal(a.position, b.position)
    np.testing.assert_array_equal(a.distance, b.distance)
    c = pa.simulate(controller, ds, plant, starts, **{**kwargs, "seed": 8})
    assert not np.array_equal(a.position, c.position)


def test_trajectory_shapes_and_summary_mode():
    obstacles, ds, starts, kicks = qualitative_scene()
    controller = pa.ObstacleAwareController(obstacles, 200, 100, 20)
    plant = pa.PointMass(1.0, 0.01)
    full = pa.simulate(controller, ds, plant, starts, steps=30, impulses=[kicks._replace(step=5)])
    assert full.position.shape == (31, 3, 2) and full.force.shape == (30, 3, 2)
    assert full.gamma.shape == (31, 3) and full.distance.shape == (31, 3)
    np.testing.assert_allclose(full.time[-1], 0.3)
    np.testing.assert_allclose(full.force_norm, np.linalg.norm(full.force, axis=-1))
    np.testing.assert_allclose(full.distance, obstacles.min_distance(full.position))
    lean = pa.simulate(
        controller,
        ds,
        plant,
        starts,
        steps=30,
        impulses=[kicks._replace(step=5)],
        store_states=False,
    )
    assert lean.position is None
    np.testing.assert_array_equal(lean.distance, full.distance)
    np.testing.assert_array_equal(lean.final_position, full.position[-1])


def test_impulse_changes_the_velocity_by_force_dt_over_mass():
    controller = pa.VelocityPreservingController(1e-9, 1e-9)
    plant = pa.PointMass(2.0, 0.01)
    result = pa.simulate(
        controller,
        pa.ConstantVelocity([0.0, 0.0]),
        plant,
        [0.0, 0.0],
        steps=3,
        impulses=[pa.Impulse(1, [200.0, 0.0])],
    )
    np.testing.assert_allclose(result.velocity[2, 0], [1.0, 0.0], atol=1e-9)


def test_simulation_rejects_bad_arguments():
    _, ds, starts, _ = qualitative_scene()
    controller = pa.VelocityPreservingController(10, 1)
    plant = pa.PointMass(1.0, 0.01)
    with pytest.raises(ShapeError, match="velocity_noise"):
        pa.simulate(controller, ds, plant, starts, steps=2, velocity_noise=[0.1, 0.2])
    with pytest.raises(InvalidParameterError, match="velocity_noise"):
        pa.simulate(controller, ds, plant, starts, steps=2, velocity_noise=-1.0)
    with pytest.raises(InvalidParameterError, match=r"impulses\[0\]"):
        pa.simulate(controller, ds, plant, starts, steps=2, impulses=[pa.Impulse(5, [1.0, 0])])
    with pytest.raises(ShapeError, match="x0"):
        pa.simulate(controller, ds, plant, [0.0, 0.0, 0.0], steps=2)


def test_moving_obstacles_are_advanced():
    box = pa.Cuboid([2.0, 0.0], [0.5, 0.5], linear_velocity=[-1.0, 0.0])
    obstacles = pa.ObstacleSet([box])
    ds = pa.ModulationAvoider(pa.LinearAttractor([4.0, 0.0], max_speed=1.0), obstacles)
    controller = pa.ObstacleAwareController(obstacles, 20, 10, 2)
    result = pa.simulate(controller, ds, pa.PointMass(1.0, 0.05), [0.0, 0.0], steps=40)
    np.testing.assert_allclose(obstacles[0].center, [0.0, 0.0], atol=1e-12)
    assert np.all(result.distance > -0.05)


def test_states_of_selected_agents_only():
    obstacles, ds, starts, kicks = qualitative_scene()
    controller = pa.ObstacleAwareController(obstacles, 200, 100, 20)
    plant = pa.PointMass(1.0, 0.01)
    full = pa.simulate(controller, ds, plant, starts, steps=20, impulses=[kicks._replace(step=5)])
    some = pa.simulate(
        controller,
        ds,
        plant,
        starts,
        steps=20,
        impulses=[kicks._replace(step=5)],
        store_states=[2, 0],
    )
    assert some.position.shape == (21, 2, 2)
    np.testing.assert_array_equal(some.position, full.position[:, [2, 0]])
    np.testing.assert_array_equal(some.force, full.force[:, [2, 0]])
    with pytest.raises(InvalidParameterError, match="store_states"):
        pa.simulate(controller, ds, plant, starts, steps=2, store_states=[3])


def test_fused_closed_loop_equals_the_stage_by_stage_loop():
    """The one-kernel closed loop and the general loop (separate kernels) agree."""
    obstacles, ds, starts, kicks = qualitative_scene()
    plant = pa.PointMass(1.0, 0.01)
    kwargs = dict(steps=120, impulses=[kicks], velocity_noise=[0.0, 0.3, 0.6],
                  position_noise=0.002, measurement_noise=0.05, seed=3)  # fmt: skip
    for make in (
        lambda g: pa.ObstacleAwareController(obstacles, 200, 100, 20, gravity_compensation=g),
        lambda g: pa.VelocityPreservingController(100, 20, gravity_compensation=g),
    ):
        fused = pa.simulate(make(None), ds, plant, starts, **kwargs)
        general = pa.simulate(make(lambda x: np.zeros_like(x)), ds, plant, starts, **kwargs)
        np.testing.assert_allclose(fused.position, general.position, atol=1e-12)
        np.testing.assert_allclose(fused.force, general.force, atol=1e-9)
        np.testing.assert_allclose(fused.distance, general.distance, atol=1e-12)
        np.testing.assert_allclose(fused.force_norm, general.force_norm, atol=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("agents", [5, 300])
def test_dimension_specialised_closed_loop_equals_the_general_loop(dim, agents):
    """N = 2 runs the closed-loop kernel compiled for N = 2 (constant loop lengths), N = 3
    the general one; the stage-by-stage loop runs serial kernels for 5 agents and
    multi-threaded ones for 300. All must agree."""
    rng = np.random.default_rng(dim)
    obstacles = pa.ObstacleSet(
        [
            pa.Ellipsoid(np.r_[0.0, 0.6, np.zeros(dim - 2)], np.full(dim, 0.4), margin=0.05),
            pa.Cuboid(np.r_[0.2, -0.6, np.zeros(dim - 2)], np.full(dim, 0.6)),
        ]
    )
    ds = pa.ModulationAvoider(pa.LinearAttractor(np.r_[2.0, np.zeros(dim - 1)], max_speed=1.0),
                              obstacles)  # fmt: skip
    starts = np.r_[-2.0, np.zeros(dim - 1)] + 0.4 * rng.standard_normal((agents, dim))
    plant = pa.PointMass(1.0, 0.01)
    kwargs = dict(steps=60, velocity_noise=0.3, position_noise=0.002, seed=1, store_states=True)
    fused = pa.simulate(pa.ObstacleAwareController(obstacles, 200, 100, 20), ds, plant, starts,
                        **kwargs)  # fmt: skip
    general = pa.simulate(
        pa.ObstacleAwareController(obstacles, 200, 100, 20,
                                   gravity_compensation=lambda x: np.zeros_like(x)),
        ds, plant, starts, **kwargs,
    )  # fmt: skip
    assert np.all(np.isfinite(fused.position))
    assert np.ptp(fused.position[-1], axis=0).max() > 0.1  # the agents went different ways
    np.testing.assert_allclose(fused.position, general.position, atol=1e-12)
    np.testing.assert_allclose(fused.force, general.force, atol=1e-9)
    np.testing.assert_allclose(fused.gamma, general.gamma, atol=1e-12)


class DragPlant:
    """A user's own plant: a point mass with linear drag, semi-implicit update (NumPy)."""

    dimension = None

    def __init__(self, mass: float, drag: float, dt: float):
        self.mass, self.drag, self.dt = mass, drag, dt

    def step(self, x, xdot, force):
        xdot = xdot + self.dt * (force - self.drag * xdot) / self.mass
        return x + self.dt * xdot, xdot


def _hand_written_loop(ds, ctrl, plant, x, v, steps, sigma, seed):
    rng = np.random.default_rng(seed)
    forces = []
    for _ in range(steps):
        f = ds(x)
        force = ctrl.force(x, v, f)
        forces.append(force)
        v = v + sigma * rng.standard_normal(x.shape)
        x, v = plant.step(x, v, force)
    return x, v, np.array(forces)


def test_a_users_plant_and_field_run_the_same_loop_as_written_by_hand():
    obstacles, ds, starts, _ = qualitative_scene()
    ctrl = pa.ObstacleAwareController(obstacles, 200, 100, 20)
    plant = DragPlant(mass=2.0, drag=0.5, dt=0.01)
    assert isinstance(plant, pa.plants.Plant) and getattr(plant, "compiled", None) is None
    result = pa.simulate(ctrl, ds, plant, starts, steps=60, velocity_noise=0.05, seed=3)
    x, v, forces = _hand_written_loop(ds, ctrl, plant, starts, np.zeros_like(starts), 60, 0.05, 3)
    np.testing.assert_array_equal(result.final_position, x)
    np.testing.assert_array_equal(result.final_velocity, v)
    np.testing.assert_array_equal(result.force, forces)

    def swirl(points):  # any callable is a velocity field
        return np.stack([-points[..., 1], points[..., 0]], axis=-1)

    point_mass = pa.PointMass(1.0, 0.01)
    result = pa.simulate(ctrl, swirl, point_mass, starts, steps=40, velocity_noise=0.1, seed=1)
    x, v, _ = _hand_written_loop(
        swirl, ctrl, point_mass, starts, np.zeros_like(starts), 40, 0.1, 1
    )
    np.testing.assert_array_equal(result.final_position, x)


def test_fused_and_general_loops_agree():
    obstacles, ds, starts, kicks = qualitative_scene()
    ctrl = pa.ObstacleAwareController(obstacles, 200, 100, 20)
    plant = pa.PointMass(1.0, 0.01)

    class Uncompiled:  # the same point mass, seen through its public step only
        dimension, dt = None, plant.dt
        step = staticmethod(plant.step)

    options = dict(steps=150, impulses=[kicks], velocity_noise=0.2, seed=4)
    fused = pa.simulate(ctrl, ds, plant, starts, **options)
    general = pa.simulate(ctrl, ds, Uncompiled(), starts, **options)
    np.testing.assert_allclose(general.position, fused.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(general.distance, fused.distance, rtol=0, atol=1e-12)
    np.testing.assert_allclose(general.force_norm, fused.force_norm, rtol=0, atol=1e-9)


def test_components_declare_their_compiled_form_and_parameters_are_read_only():
    obstacles, ds, _, _ = qualitative_scene()
    ctrl = pa.ObstacleAwareController(obstacles, 200, 100, 20, 3.0)
    form = ctrl.compiled
    assert form.obstacles is obstacles.compiled  # one compiled form per obstacle set
    with pytest.raises(ValueError, match="read-only"):
        form.parameters[0] = 1.0
    np.testing.assert_array_equal(form.parameters[:4], [200, 100, 20, 3.0])
    assert pa.VelocityPreservingController(100, 20).compiled.obstacles is None
    field = ds.compiled
    assert field.kind == pa.avoidance.LINEAR and field.obstacles.kinds.tolist() == [1, 1, 1]
    np.testing.assert_array_equal(field.parameters, [2.5, 0.5, 4.0, 2.0])
    assert pa.ModulationAvoider(lambda x: -x, obstacles).compiled is None
    plant = pa.PointMass(2.0, 0.01, "trapezoid")
    np.testing.assert_array_equal(plant.compiled.inverse_matrix(3), np.eye(3) / 2.0)
    with_gravity = pa.VelocityPreservingController(1, 1, gravity_compensation=lambda x: 0 * x)
    assert with_gravity.compiled is None
    for target, name in [
        (ctrl, "s_obstacle"),
        (ctrl, "gamma_critical"),
        (ctrl, "obstacles"),
        (ds, "obstacles"),
        (ds.base, "gain"),
        (ds.base, "attractor"),
        (plant, "dt"),
        (plant, "mass"),
    ]:
        with pytest.raises(AttributeError):
            setattr(target, name, 1.0)
    assert ctrl.s_obstacle == 200.0 and ds.base.gain == 4.0


def test_a_plant_must_satisfy_the_protocol():
    _, ds, starts, _ = qualitative_scene()
    ctrl = pa.VelocityPreservingController(100, 20)
    with pytest.raises(InvalidParameterError, match=r"plant: expected a Plant \(attributes dt"):
        pa.simulate(ctrl, ds, object(), starts, steps=2)

    class Broken(DragPlant):
        def step(self, x, xdot, force):
            return x[:1], xdot

    with pytest.raises(ShapeError, match=r"plant.step\(...\) position: expected shape \(3, 2\)"):
        pa.simulate(ctrl, ds, Broken(1.0, 0.0, 0.01), starts, steps=2)
    with pytest.raises(InvalidParameterError, match="controller: expected an object with force"):
        pa.simulate(object(), ds, pa.PointMass(), starts, steps=2)


def test_compiled_parts_sharing_one_obstacle_set_run_the_fused_loop(monkeypatch):
    import passive_avoid.simulation as simulation

    def no_general_loop(*args):
        raise AssertionError("the general loop ran")

    obstacles, ds, starts, _ = qualitative_scene()
    ctrl = pa.ObstacleAwareController(obstacles, 200, 100, 20)
    monkeypatch.setattr(simulation, "_general_loop", no_general_loop)
    pa.simulate(ctrl, ds, pa.PointMass(1.0, 0.01), starts, steps=3)
    other = pa.ObstacleSet(list(obstacles))  # the same shapes, another set: not shared
    with pytest.raises(AssertionError, match="general loop"):
        pa.simulate(ctrl, ds, pa.PointMass(1.0, 0.01), starts, steps=3, obstacles=other)
