"""The compiled core's contract (``passive_avoid._core``), called directly.

Empty batches and empty obstacle sets, the status codes of the in-kernel NaN/inf scan,
bit-identical results of the serial (< PARALLEL_THRESHOLD points) and the multi-threaded
path, and the 2-D closed-loop kernel (literal N = 2) against the general one.
"""

from __future__ import annotations

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid import _core

LARGE = 1000  # above PARALLEL_THRESHOLD: the OpenMP path (when built with OpenMP)


def _obstacles(n: int, moving: bool = False) -> pa.ObstacleSet:
    rng = np.random.default_rng(n)
    kw = {"linear_velocity": np.full(n, 0.2)} if moving else {}
    if moving and n in (2, 3):
        kw["angular_velocity"] = 0.3 if n == 2 else [0.1, -0.2, 0.3]
    shapes = [
        pa.Ellipsoid(rng.uniform(-2, 2, n), rng.uniform(0.3, 1.0, n), margin=0.1, **kw),
        pa.Cuboid(rng.uniform(-2, 2, n), rng.uniform(0.4, 1.2, n), margin=0.1, **kw),
        pa.Cuboid(rng.uniform(-2, 2, n), rng.uniform(0.4, 1.2, n), distance="ray"),
    ]
    if n == 2:
        shapes.append(pa.StarShape([2.5, 2.5], 0.6, 0.2, 4, margin=0.05))
    return pa.ObstacleSet(shapes)


def _geometry(points, kinds, params):
    m, n = points.shape
    k = kinds.shape[0]
    arrays = (np.empty((m, k)), np.empty((m, k, n)), np.empty((m, k, n)), np.empty((m, k)))
    status = _core.evaluate_obstacles(m, points, kinds, params, *arrays)
    return status, arrays


def _controller_params():
    return pa.ObstacleAwareController(
        _obstacles(2), 200.0, 100.0, 20.0, max_force=80.0
    ).compiled.parameters


# --------------------------------------------------------------------------------------
# batch kernels, each as a function of the points ``x (M, N)`` returning its outputs


def _run_geometry(x, obstacles):
    kinds, params = obstacles.compiled[:2]
    status, arrays = _geometry(x, kinds, params)
    assert status == -1
    return arrays


def _run_velocities(x, obstacles):
    out = np.empty((x.shape[0], len(obstacles), x.shape[1]))
    _core.obstacle_velocities(x.shape[0], x, obstacles.compiled.parameters, out)
    return (out,)


def _run_base(x, obstacles):
    field = pa.LinearAttractor(np.ones(x.shape[1]), max_speed=0.7)
    out = np.empty_like(x)
    assert (
        _core.base_velocities(len(x), field.compiled.kind, field.compiled.parameters, x, True, out)
        == -1
    )
    return (out,)


def _run_avoid(x, obstacles):
    kinds, params = obstacles.compiled[:2]
    field = pa.LinearAttractor(np.ones(x.shape[1]), max_speed=1.0)
    out = np.empty_like(x)
    status = _core.avoid(len(x), x, kinds, params, obstacles.is_moving, field.compiled.kind,
                         field.compiled.parameters, x, False, True, out)  # fmt: skip
    assert status == -1
    return (out,)


def _run_modulate(x, obstacles):
    gamma, normal, ref_dir, _ = _run_geometry(x, obstacles)
    (velocity,) = _run_velocities(x, obstacles)
    base = np.cos(x)
    out = np.empty_like(x)
    _core.modulate(len(x), gamma, normal, ref_dir, base, velocity, True, out)
    return (out,)


def _states(x):
    return np.sin(3 * x), np.cos(2 * x) - 0.5


def _run_forces(x, obstacles):
    kinds, params = obstacles.compiled[:2]
    xdot, f = _states(x)
    out = np.empty_like(x)
    assert _core.forces(len(x), x, xdot, f, kinds, params, _controller_params(), True, out) == -1
    return (out,)


def _run_damping(x, obstacles):
    gamma, normal, _, _ = _run_geometry(x, obstacles)
    xdot, f = _states(x)
    m, n = x.shape
    force = np.empty_like(x)
    matrix = np.empty((m, 1, n, n))
    matrices, vectors, scalars = np.empty((m, 3, n, n)), np.empty((m, 3, n)), np.empty((m, 6))
    params = _controller_params()
    _core.forces_from_geometry(m, gamma, normal, f, xdot, params, force)
    _core.damping_matrices(m, gamma, normal, f, xdot, params, matrix)
    _core.diagnostics(m, gamma, normal, f, xdot, params, matrices, vectors, scalars)
    return force, matrix, matrices, vectors, scalars


def _run_integrate(x, obstacles):
    xdot, force = _states(x)
    n = x.shape[1]
    inverse = np.linalg.inv(np.diag(np.arange(1.0, n + 1)) + 0.1)
    outs = []
    for scheme in (_core.EULER, _core.SEMI_IMPLICIT, _core.TRAPEZOID):
        x_out, v_out = np.empty_like(x), np.empty_like(x)
        assert _core.integrate(len(x), x, xdot, force, inverse, 0.01, scheme, True, x_out,
                               v_out) == -1  # fmt: skip
        outs += [x_out, v_out]
    return tuple(outs)


def _closed_loop(x, obstacles, dimension, *, aware=True, modulate=True, noise=True):
    m, n = x.shape
    kinds, params = obstacles.compiled[:2]
    xdot = 0.3 * np.sin(x)
    field = pa.LinearAttractor(np.ones(n), max_speed=1.0)
    empty = np.zeros((0, n))
    noise_v = np.sin(7 * x) if noise else empty  # inputs are functions of x: a point gets
    noise_x = np.cos(5 * x) if noise else empty  # the same ones alone or in a batch
    sigma = 0.1 + 0.1 * np.sin(x[:, 0])
    impulse = np.full((m, n), 3.0) if noise else empty
    outs = [np.empty((m, n)) for _ in range(3)] + [np.empty(m) for _ in range(3)]
    outs += [np.empty((m, n)), np.empty((m, n))]
    _core.closed_loop_step(
        m, x, xdot, xdot + 0.01, kinds, params, modulate, aware, obstacles.is_moving,
        *field.compiled[:2], empty, False, _controller_params(), impulse,
        noise_v, sigma, noise_x, sigma, np.eye(n) * 0.5, 0.01, _core.EULER, *outs,
        dimension=dimension,
    )  # fmt: skip
    return tuple(outs)


def _run_closed_loop(x, obstacles):
    return _closed_loop(x, obstacles, x.shape[1])


KERNELS = {
    "evaluate_obstacles": _run_geometry,
    "obstacle_velocities": _run_velocities,
    "base_velocities": _run_base,
    "avoid": _run_avoid,
    "modulate": _run_modulate,
    "forces": _run_forces,
    "damping (forces_from_geometry, damping_matrices, diagnostics)": _run_damping,
    "integrate": _run_integrate,
    "closed_loop_step": _run_closed_loop,
}


def test_constants_are_the_documented_ones():
    assert _core.MAX_MAGNITUDE == 1e150
    assert _core.CHUNK == 128
    assert _core.PARALLEL_THRESHOLD == 256
    assert _core.SPECIALISED_DIMENSIONS == (2,)
    assert _core.layout(2) == (2, 6, 8, 12, 13, 15, 18)
    assert isinstance(_core.OPENMP, bool)


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("name", KERNELS)
def test_empty_batches_return_empty_results(name, n):
    for obstacles in (_obstacles(n, moving=True), pa.ObstacleSet(dimension=n)):
        for array in KERNELS[name](np.zeros((0, n)), obstacles):
            assert array.shape[0] == 0


@pytest.mark.parametrize("name", KERNELS)
def test_no_obstacles_gives_no_nan(name):
    x = np.random.default_rng(1).uniform(-3, 3, (40, 2))
    for array in KERNELS[name](x, pa.ObstacleSet(dimension=2)):
        assert not np.any(np.isnan(array))  # min Gamma and distance are +inf


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 1.5e150, -1e300])
def test_scans_return_the_first_bad_index_or_input(bad):
    obstacles = _obstacles(2)
    kinds, params = obstacles.compiled[:2]
    x = np.ones((5, 2))
    x[2, 1] = bad
    x[4, 0] = bad
    assert _core.first_bad(x) == 5
    assert _core.first_bad(np.ones((3, 2))) == -1
    assert _core.first_bad(np.zeros((0, 2))) == -1
    assert _geometry(x, kinds, params)[0] == 5
    field = pa.LinearAttractor([1.0, 1.0])
    out = np.empty_like(x)
    assert (
        _core.base_velocities(5, field.compiled.kind, field.compiled.parameters, x, True, out) == 5
    )
    assert (
        _core.base_velocities(5, field.compiled.kind, field.compiled.parameters, x, False, out)
        == -1
    )
    for check, expected in ((True, 5), (False, -1)):
        status = _core.avoid(5, x, kinds, params, False, *field.compiled[:2], x, False, check,
                             out)  # fmt: skip
        assert status == expected
    good = np.ones((5, 2))
    controller = _controller_params()
    inverse = np.eye(2)
    for index in range(3):
        states = [good, good, good]
        states[index] = x
        assert _core.forces(5, *states, kinds, params, controller, True, out) == index
        assert _core.forces(5, *states, kinds, params, controller, False, out) == -1
        status = _core.integrate(5, *states, inverse, 0.01, 0, True, out, np.empty_like(out))
        assert status == index
    # exactly the limit is accepted
    assert _core.first_bad(np.array([[1e150, -1e150]])) == -1


@pytest.mark.parametrize("n", [2, 3, 4])
@pytest.mark.parametrize("name", KERNELS)
def test_parallel_path_is_bit_identical_to_single_calls(name, n):
    obstacles = _obstacles(n, moving=name != "evaluate_obstacles")
    x = np.random.default_rng(n).uniform(-4, 4, (LARGE, n))
    together = KERNELS[name](x, obstacles)
    singles = [KERNELS[name](x[p : p + 1].copy(), obstacles) for p in range(LARGE)]
    for index, array in enumerate(together):
        np.testing.assert_array_equal(array, np.concatenate([s[index] for s in singles]))


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("agents", [1, 37, LARGE])
def test_2d_closed_loop_equals_the_general_kernel(agents, moving):
    obstacles = _obstacles(2, moving)
    x = np.random.default_rng(agents).uniform(-4, 4, (agents, 2))
    for options in ({}, {"aware": False}, {"modulate": False}, {"noise": False}):
        fast = _closed_loop(x, obstacles, 2, **options)
        general = _closed_loop(x, obstacles, 0, **options)
        for a, b in zip(fast, general, strict=True):
            np.testing.assert_array_equal(a, b)
    empty = pa.ObstacleSet(dimension=2)
    for a, b in zip(_closed_loop(x, empty, 2), _closed_loop(x, empty, 0), strict=True):
        np.testing.assert_array_equal(a, b)


def test_2d_closed_loop_rejects_other_dimensions():
    with pytest.raises(ValueError, match="another dimension"):
        _closed_loop(np.zeros((3, 3)), _obstacles(3), 2)
    _closed_loop(np.zeros((3, 3)), _obstacles(3), 3)  # no copy for N = 3: the general one


def test_inconsistent_shapes_raise_instead_of_reading_out_of_bounds():
    obstacles = _obstacles(2)
    kinds, params = obstacles.compiled[:2]
    x = np.zeros((4, 2))
    with pytest.raises(ValueError, match="inconsistent shapes"):
        _core.evaluate_obstacles(4, x, kinds, params, np.empty((4, 1)), np.empty((4, 1, 2)),
                                 np.empty((4, 1, 2)), np.empty((4, 1)))  # fmt: skip
    with pytest.raises(ValueError, match="inconsistent shapes"):
        _geometry(x, kinds[:2], params)
    with pytest.raises(ValueError, match="inconsistent shapes"):
        _core.forces(4, x, x, np.zeros((3, 2)), kinds, params, _controller_params(), True, x)


def test_read_only_inputs_are_accepted():
    obstacles = _obstacles(2)
    kinds, params = (a.copy() for a in obstacles.compiled[:2])
    x = np.random.default_rng(0).uniform(-3, 3, (10, 2))
    expected = _run_geometry(x, obstacles)
    for array in (x, kinds, params):
        array.flags.writeable = False
    status, arrays = _geometry(x, kinds, params)
    assert status == -1
    for a, b in zip(arrays, expected, strict=True):
        np.testing.assert_array_equal(a, b)


def test_box_signed_distance():
    half = np.array([1.0, 0.5])
    assert _core.box_signed_distance(np.array([3.0, 0.0]), half, 0.25) == pytest.approx(1.75)
    assert _core.box_signed_distance(np.array([0.0, 0.0]), half, 0.25) == pytest.approx(-0.75)
    assert _core.box_signed_distance(np.array([2.0, 1.5]), half, 0.0) == pytest.approx(2**0.5)


@pytest.mark.parametrize("angle", [0.0, 1e-9, 1e-4, 0.5, 2.0, np.pi - 2e-3, np.pi - 1e-5])
def test_rotation_vector_is_the_logarithm_of_the_turn(angle):
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(7)
    axes = rng.normal(size=(64, 3))
    vectors = angle * axes / np.linalg.norm(axes, axis=1, keepdims=True)
    before = Rotation.random(64, random_state=3).as_matrix()
    now = np.ascontiguousarray(Rotation.from_rotvec(vectors).as_matrix() @ before)
    out = np.empty((64, 3))
    _core.rotation_vector(now, np.ascontiguousarray(before), out)
    np.testing.assert_allclose(out, vectors, rtol=0, atol=1e-10)


def test_rotation_vector_at_a_half_turn_has_angle_pi_and_the_axis():
    from scipy.spatial.transform import Rotation

    axes = np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -2, 3]])
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    now = np.ascontiguousarray(Rotation.from_rotvec(np.pi * axes).as_matrix())
    out = np.empty((5, 3))
    _core.rotation_vector(now, np.ascontiguousarray(np.tile(np.eye(3), (5, 1, 1))), out)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), np.pi, atol=1e-12)
    np.testing.assert_allclose(np.abs(np.sum(out * axes, axis=1)), np.pi, atol=1e-7)


def test_mocap_rows_differences_the_poses():
    rows = np.array([1], dtype=np.int64)
    params = np.zeros((2, _core.layout(3)[-1]))
    rotation, _, _, _, linear, angular, _ = _core.layout(3)
    centers, rotations, velocities = np.zeros((1, 3)), np.zeros((1, 9)), np.zeros((1, 6))
    params[1, :3], params[1, rotation : rotation + 9] = [1.0, 2.0, 3.0], np.eye(3).ravel()
    _core.mocap_rows(params, rows, centers, rotations, velocities, 0.0, 0)  # first: 0
    assert not params[1, linear : angular + 3].any()
    turn = 0.01  # about z, in 0.002 s
    params[1, :3] += [0.002, 0.0, -0.004]
    c, s = np.cos(turn), np.sin(turn)
    params[1, rotation : rotation + 9] = [c, -s, 0, s, c, 0, 0, 0, 1]
    _core.mocap_rows(params, rows, centers, rotations, velocities, 0.002, 1)
    np.testing.assert_allclose(params[1, linear : linear + 3], [1.0, 0.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(params[1, angular : angular + 3], [0, 0, 5.0], atol=1e-9)
    params[1, linear : angular + 3] = 0.0  # overwritten by a pose copy: the estimate again
    _core.mocap_rows(params, rows, centers, rotations, velocities, 0.0, 2)
    np.testing.assert_allclose(params[1, angular : angular + 3], [0, 0, 5.0], atol=1e-9)
    with pytest.raises(ValueError):
        _core.mocap_rows(params, rows, centers, rotations, velocities, 0.0, 1)
