"""Prescribed obstacle motion (obstacles/motion.py): the paths, obstacles on them,
ObstacleSet.step, the simulation, the scene reader and the bound of |f|."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import passive_avoid as pa
from helpers import random_scene, unit
from passive_avoid.analysis import desired_speed_bound
from passive_avoid.exceptions import (
    InvalidInputError,
    InvalidParameterError,
    SceneError,
    ShapeError,
)
from passive_avoid.experiments.scenes import load_scene, with_values
from passive_avoid.obstacles import LinearMotion, SinusoidalMotion, WaypointMotion

finite = st.floats(-3.0, 3.0, allow_nan=False)


def _derivative(motion, t, h=1e-6):
    return (motion.offset(t + h) - motion.offset(t - h)) / (2 * h)


# -- the paths -------------------------------------------------------------------------


def test_linear_motion_closed_form():
    motion = LinearMotion([0.5, -2.0], time=1.5)
    np.testing.assert_allclose(motion.offset(1.5), [0.0, 0.0])
    np.testing.assert_allclose(motion.offset([0.0, 2.5]), [[-0.75, 3.0], [0.5, -2.0]])
    np.testing.assert_allclose(motion.velocity(np.zeros((2, 3))), np.tile([0.5, -2.0], (2, 3, 1)))
    assert motion.max_speed == pytest.approx(np.hypot(0.5, 2.0))
    assert motion.dimension == 2


def test_waypoints_interpolate_hold_and_repeat():
    motion = WaypointMotion([1.0, 2.0, 4.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    t = np.array([0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 9.0])
    np.testing.assert_allclose(
        motion.offset(t),
        [[0, 0], [0, 0], [0.5, 0], [1, 0], [1, 1], [1, 2], [1, 2]],
    )
    # waits before the first and after the last waypoint; at a waypoint, the next segment
    np.testing.assert_allclose(
        motion.velocity(t), [[0, 0], [1, 0], [1, 0], [0, 1], [0, 1], [0, 0], [0, 0]]
    )
    assert motion.max_speed == pytest.approx(1.0)
    loop = WaypointMotion([0.0, 1.0, 3.0], [[0.0, 0.0], [2.0, 0.0], [0.0, 0.0]], cyclic=True)
    np.testing.assert_allclose(loop.offset([0.5, 3.5, 6.5, -2.5]), np.tile([1.0, 0.0], (4, 1)))
    np.testing.assert_allclose(loop.velocity([0.5, 3.5, 2.0]), [[2, 0], [2, 0], [-1, 0]])


def test_sinusoid_closed_form():
    motion = SinusoidalMotion([0.0, 0.4], period=2.0, phase=0.5)
    t = np.linspace(0.0, 4.0, 9)
    angle = np.pi * t + 0.5
    np.testing.assert_allclose(motion.offset(t)[:, 1], 0.4 * np.sin(angle))
    np.testing.assert_allclose(motion.velocity(t)[:, 1], 0.4 * np.pi * np.cos(angle))
    np.testing.assert_allclose(motion.offset(t)[:, 0], 0.0)
    assert motion.max_speed == pytest.approx(0.4 * np.pi)


@given(
    st.sampled_from(["linear", "waypoints", "sinusoid"]),
    st.lists(finite, min_size=6, max_size=6),
    st.floats(0.3, 3.0),
    st.floats(-5.0, 5.0),
)
def test_velocity_is_the_derivative_of_the_offset(kind, numbers, period, t):
    a = np.array(numbers)
    if kind == "linear":
        motion = LinearMotion(a[:3], time=float(a[3]))
    elif kind == "sinusoid":
        motion = SinusoidalMotion(a[:3], period, float(a[3]))
    else:
        motion = WaypointMotion([-1.0, 0.5, 2.0], a.reshape(2, 3)[[0, 1, 0]])
        if np.min(np.abs(t - np.array([-1.0, 0.5, 2.0]))) < 1e-3:
            t += 2e-3  # away from the corners
    np.testing.assert_allclose(motion.velocity(t), _derivative(motion, t), atol=1e-5)
    speeds = np.linalg.norm(motion.velocity(np.linspace(-6, 6, 2001)), axis=-1)
    assert np.all(speeds <= motion.max_speed + 1e-12)
    assert speeds.max() >= 0.99 * motion.max_speed  # the bound is attained (sampled)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: LinearMotion([0.0, np.nan]), "velocity"),
        (lambda: LinearMotion([1.0, 0.0], time=np.inf), "time"),
        (lambda: WaypointMotion([0.0], [[0.0, 0.0]]), "times"),
        (lambda: WaypointMotion([0.0, 0.0], [[0.0, 0.0], [1.0, 0.0]]), "times"),
        (lambda: WaypointMotion([0.0, 1.0], [[0.0, 0.0]]), "points"),
        (lambda: WaypointMotion([0.0, 1.0], [[0.0, 0.0], [1.0, 0.0]], cyclic=True), "points"),
        (lambda: WaypointMotion([0.0, 1.0], [[0.0, 0.0], [1.0, 0.0]], cyclic=1), "cyclic"),
        (lambda: SinusoidalMotion([1.0, 0.0], period=0.0), "period"),
        (lambda: SinusoidalMotion([1.0, 0.0], period=1.0).offset(np.nan), "t"),
    ],
)
def test_bad_paths_name_their_argument(make, message):
    with pytest.raises(InvalidInputError, match=f"^{message}"):
        make()


# -- obstacles on a path ---------------------------------------------------------------


def test_an_obstacle_starts_on_its_path():
    motion = LinearMotion([0.0, 1.0], time=2.0)
    disc = pa.Ellipsoid([1.0, 0.0], [0.3, 0.3], motion=motion)
    np.testing.assert_allclose(disc.center, [1.0, -2.0])
    np.testing.assert_allclose(disc.anchor, [1.0, 0.0])
    np.testing.assert_allclose(disc.linear_velocity, [0.0, 1.0])
    np.testing.assert_allclose(disc.center_at([2.0, 3.0]), [[1.0, 0.0], [1.0, 1.0]])
    assert disc.motion is motion and disc.is_moving
    still = pa.Ellipsoid([1.0, 0.0], [0.3, 0.3], motion=LinearMotion([0.0, 0.0]))
    assert still.is_moving  # a path makes the set treat it as moving, even at rest
    with pytest.raises(InvalidParameterError, match=r"^t: the obstacle has no motion"):
        pa.Ellipsoid([0, 0], [1, 1]).center_at(0.0)


def test_motion_errors_name_the_argument():
    with pytest.raises(InvalidParameterError, match=r"^linear_velocity: conflicts with motion"):
        pa.Cuboid([0, 0], [1, 1], linear_velocity=[1, 0], motion=LinearMotion([1.0, 0.0]))
    with pytest.raises(ShapeError, match=r"^motion: the path is 3-D"):
        pa.Cuboid([0, 0], [1, 1], motion=LinearMotion([1.0, 0.0, 0.0]))
    with pytest.raises(InvalidParameterError, match=r"^motion: expected a Motion"):
        pa.Cuboid([0, 0], [1, 1], motion=[1.0, 0.0])


@pytest.mark.parametrize(
    "motion",
    [
        LinearMotion([0.4, -0.3], time=0.7),
        WaypointMotion([0.0, 0.3, 0.9], [[0, 0], [0.5, 0.2], [0.1, -0.4]], cyclic=False),
        SinusoidalMotion([0.2, 0.5], period=0.8, phase=1.0),
    ],
)
def test_step_puts_obstacles_on_their_paths(motion):
    box = pa.Cuboid([0.5, -0.2], [0.4, 0.6], motion=motion, rotation=0.3)
    static = pa.Ellipsoid([3.0, 3.0], [0.5, 0.5])
    obstacles = pa.ObstacleSet([box, static])
    dt, x = 0.01, np.array([[1.5, 0.5], [-1.0, 0.2]])
    for k in range(1, 121):
        obstacles.step(dt)
        t = obstacles.time
        assert t == pytest.approx(k * dt, abs=1e-12)
        np.testing.assert_allclose(box.center, [0.5, -0.2] + motion.offset(t), atol=1e-12)
        np.testing.assert_allclose(box.linear_velocity, motion.velocity(t), atol=1e-12)
    np.testing.assert_allclose(static.center, [3.0, 3.0])
    np.testing.assert_allclose(box.rotation, pa.obstacles.rotation_matrix(0.3, 2))
    # the kernels read the new pose and velocity: the same numbers as a fresh obstacle there
    twin = pa.ObstacleSet(
        [pa.Cuboid(box.center, [0.4, 0.6], rotation=0.3, linear_velocity=box.linear_velocity),
         static]
    )  # fmt: skip
    np.testing.assert_allclose(obstacles.gamma(x), twin.gamma(x), atol=1e-12)
    np.testing.assert_allclose(obstacles.velocity(x), twin.velocity(x), atol=1e-12)
    field = pa.LinearAttractor([3.0, 0.0])
    np.testing.assert_allclose(
        pa.ModulationAvoider(field, obstacles)(x), pa.ModulationAvoider(field, twin)(x), atol=1e-12
    )


def test_a_new_set_starts_its_obstacles_at_time_zero():
    disc = pa.Ellipsoid([0.0, 0.0], [0.3, 0.3], motion=LinearMotion([1.0, 0.0]))
    first = pa.ObstacleSet([disc])
    first.step(0.5)
    np.testing.assert_allclose(disc.center, [0.5, 0.0])
    second = pa.ObstacleSet([disc])
    assert second.time == 0.0
    np.testing.assert_allclose(disc.center, [0.0, 0.0])


def test_set_pose_in_between_is_overridden_by_the_path():
    disc = pa.Ellipsoid([0.0, 0.0], [0.3, 0.3], motion=LinearMotion([1.0, 0.0]))
    obstacles = pa.ObstacleSet([disc])
    obstacles.set_pose(0, [5.0, 5.0])
    obstacles.step(0.25)
    np.testing.assert_allclose(disc.center, [0.25, 0.0])


def test_a_boundary_follows_its_shapes_path():
    motion = SinusoidalMotion([0.5, 0.0], period=2.0)
    room = pa.Boundary(pa.Cuboid([0.0, 0.0], [4.0, 3.0], margin=0.1, motion=motion))
    obstacles = pa.ObstacleSet([room])
    obstacles.step(0.5)  # a quarter period: the room is 0.5 m to the right
    np.testing.assert_allclose(room.center, [0.5, 0.0], atol=1e-12)
    # walls at x = 0.5 +- 2.1, y = +-1.6 (the shape's margin included): (2.5, 0) is inside
    np.testing.assert_allclose(obstacles.distance([[0.5, 0.0], [2.5, 0.0]]), [[1.6], [0.1]],
                               atol=1e-12)  # fmt: skip


# -- the simulation ---------------------------------------------------------------------


class _Public:
    """A controller without a compiled form (``simulate`` then loops over public calls)."""

    def __init__(self, controller):
        self.controller = controller

    def force(self, x, xdot, f):
        return self.controller.force(x, xdot, f)


def _crossing(speed):
    return pa.ObstacleSet(
        [pa.Ellipsoid([0.0, 0.0], [0.3, 0.3], margin=0.1,
                      motion=LinearMotion([0.0, speed], time=1.2))]
    )  # fmt: skip


def test_simulate_moves_obstacles_along_their_paths_fused_and_general():
    x0 = np.array([[-1.5, 0.02], [-1.6, -0.1], [-1.2, 0.3]])
    runs = []
    for wrap in (lambda c: c, _Public):
        obstacles = _crossing(1.0)
        field = pa.ModulationAvoider(pa.LinearAttractor([2.0, 0.0], max_speed=1.0), obstacles)
        controller = pa.ObstacleAwareController(obstacles, 50.0, 40.0, 5.0)
        plant = pa.PointMass(1.0, 0.02)
        runs.append(simulated := pa.simulate(wrap(controller), field, plant, x0, steps=150))
        assert obstacles.time == pytest.approx(150 * 0.02)
        np.testing.assert_allclose(obstacles[0].center, [0.0, 1.8], atol=1e-12)
        assert np.all(np.isfinite(simulated.position))
    np.testing.assert_allclose(runs[0].position, runs[1].position, atol=1e-10)
    np.testing.assert_allclose(runs[0].distance, runs[1].distance, atol=1e-10)
    # the recorded distance is the distance to the disc where it was at that step
    disc = _crossing(1.0)[0]
    t = 60
    centre = disc.center_at(t * 0.02)
    expected = np.linalg.norm(runs[0].position[t] - centre, axis=-1) - 0.4
    np.testing.assert_allclose(runs[0].distance[t], expected, atol=1e-9)


def test_the_avoidance_flees_a_disc_that_comes_at_the_agent():
    # an agent at rest in the disc's path: the desired velocity carries it away at the
    # disc's speed near the surface (relative normal velocity -> 0)
    obstacles = pa.ObstacleSet(
        [pa.Ellipsoid([0.0, 0.0], [0.3, 0.3], motion=LinearMotion([0.0, 1.0]))]
    )
    field = pa.ModulationAvoider(pa.ConstantVelocity([0.0, 0.0]), obstacles)
    f = field([[0.0, 0.3001], [0.0, 1.0]])
    assert f[0, 1] == pytest.approx(1.0, abs=1e-3)  # on the surface: the disc's speed
    assert 0.0 < f[1, 1] < 1.0  # further away: less
    np.testing.assert_allclose(f[:, 0], 0.0, atol=1e-12)


# -- scene files -------------------------------------------------------------------------


def test_scene_motion_tables_map_onto_the_paths():
    scene = load_scene("moving_obstacles")
    obstacles = scene.build_obstacles()
    assert isinstance(obstacles[0].motion, LinearMotion) and obstacles.is_moving
    np.testing.assert_allclose(obstacles[0].center_at(1.75), [-0.75, 0.0])
    variant = with_values(
        load_scene("velocity_noise"),
        {
            "obstacles[0].motion": {"type": "sinusoid", "amplitude": [0.0, 0.5], "period": 4.0},
            "obstacles[1].motion": {
                "type": "waypoints",
                "times": [0.0, 2.0],
                "points": [[0.0, 0.0], [0.0, 1.0]],
            },
        },
    )
    built = variant.build_obstacles()
    assert isinstance(built[0].motion, SinusoidalMotion)
    assert isinstance(built[1].motion, WaypointMotion)
    np.testing.assert_allclose(built[1].center_at(1.0), [1.0, -1.5])


@pytest.mark.parametrize(
    ("motion", "message"),
    [
        ({"type": "spiral"}, r"'obstacles\[0\].motion.type' must be one of"),
        ({"type": "linear", "velocity": [1.0, 0.0, 0.0]}, r"motion.velocity' is 3-D"),
        ({"type": "linear", "speed": 1.0}, r"'obstacles\[0\].motion.speed' is not a parameter"),
        ({"type": "sinusoid", "amplitude": [1, 0], "period": -1}, r"motion.period' must be > 0"),
        ({"type": "waypoints", "times": [1, 0], "points": [[0, 0], [1, 1]]}, r"motion.times'"),
        ([1, 2], r"'obstacles\[0\].motion' must be a table"),
    ],
)
def test_scene_motion_errors_name_the_key(motion, message):
    with pytest.raises(SceneError, match=message):
        with_values(load_scene("velocity_noise"), {"obstacles[0].motion": motion})


def test_scene_motion_conflicts():
    with pytest.raises(SceneError, match=r"'obstacles\[0\].linear_velocity' conflicts"):
        with_values(
            load_scene("velocity_noise"),
            {
                "obstacles[0].motion": {"type": "linear", "velocity": [0.0, 1.0]},
                "obstacles[0].linear_velocity": [1.0, 0.0],
            },
        )


# -- the bound of |f| (analysis/desired_velocity.py) -------------------------------------


def test_desired_speed_bound_closed_form_and_errors():
    assert desired_speed_bound(1.0) == 2.0  # the paper's static bound, r . n = 1
    assert desired_speed_bound(1.0, 1.5) == pytest.approx(6.5)
    np.testing.assert_allclose(desired_speed_bound([1.0, 0.5], 0.5, 0.5), [6.5, 4.5])
    for kwargs, name in (
        ({"base_speed": -1.0}, "base_speed"),
        ({"base_speed": 1.0, "obstacle_speed": -0.1}, "obstacle_speed"),
        ({"base_speed": 1.0, "alignment": 0.0}, "alignment"),
        ({"base_speed": 1.0, "alignment": 1.5}, "alignment"),
    ):
        with pytest.raises(InvalidParameterError, match=f"^{name}"):
            desired_speed_bound(**kwargs)


@pytest.mark.parametrize("n", [2, 3])
def test_the_bound_holds_around_moving_obstacles(n, rng):
    scene = random_scene(rng, n, 5)
    obstacles = pa.ObstacleSet(list(scene), moving=True)  # velocities set below
    speeds = rng.uniform(0.0, 2.0, len(obstacles))
    directions = unit(rng, (len(obstacles), n))
    obstacles.set_poses(
        np.arange(len(obstacles)), [o.center for o in obstacles],
        linear_velocities=speeds[:, None] * directions,
    )  # fmt: skip
    base = pa.ConstantVelocity(unit(rng, n))
    x = rng.uniform(-5, 5, (3000, n))
    f = pa.ModulationAvoider(base, obstacles)(x)
    geometry = obstacles.evaluate(x)
    rn = np.einsum("pki,pki->pk", geometry.reference_direction, geometry.normal).min(axis=-1)
    body = np.linalg.norm(obstacles.velocity(x), axis=-1).max(axis=-1)
    bound = desired_speed_bound(1.0, body, np.clip(rn, 1e-12, 1.0))
    speed = np.linalg.norm(f, axis=-1)
    assert np.all(speed <= bound + 1e-9)
    # and the static bound is exceeded somewhere: the obstacles' speed enters
    assert np.any(speed > desired_speed_bound(1.0, 0.0, np.clip(rn, 1e-12, 1.0)) + 1e-6)
