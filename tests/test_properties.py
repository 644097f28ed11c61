"""Property tests over random scenes.

Scenes: 1-12 obstacles of every shape (Ellipsoid, Cuboid with the Euclidean and the ray
distance, StarShape in 2-D), random margins (also negative), rotations, reference points
and distance scalings R0, in N = 2..6. States include the degenerate ones: exactly on a
surface (Gamma = 1), inside, at a reference point, at the attractor, zero velocity, zero
desired velocity and symmetric passages (|n| = 0). Gains are drawn inside the
discrete-time bound ``s <= 2 min eig(M) / dt``.

Run with ``HYPOTHESIS_PROFILE=thorough`` for 1000 examples per property.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import passive_avoid as pa
from helpers import (
    edge_point,
    new_shape,
    random_rotation,
    surface_point,
    unit,
    varied_obstacle,
    with_velocity,
)

STATE_KINDS = ("random", "far", "surface", "inside", "reference", "center", "attractor")


# --------------------------------------------------------------------------------------
# strategies


@st.composite
def scenes(draw, max_obstacles: int = 12, moving: bool = False):
    """``(obstacle set, rng)``: 1-12 obstacles of random shapes in N = 2..6."""
    n = draw(st.integers(2, 6))
    kinds = ["ellipsoid", "cuboid", "ray"] + (["star"] if n == 2 else [])
    chosen = draw(st.lists(st.sampled_from(kinds), min_size=1, max_size=max_obstacles))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    obstacles = [varied_obstacle(rng, n, kind) for kind in chosen]
    if moving and draw(st.booleans()):
        velocities = rng.standard_normal((len(obstacles), n)) * 0.5
        obstacles = [with_velocity(o, v, rng) for o, v in zip(obstacles, velocities, strict=True)]
    return pa.ObstacleSet(obstacles, dimension=n), rng


def state(kind: str, obstacles: pa.ObstacleSet, attractor: np.ndarray, rng) -> np.ndarray:
    n = obstacles.dimension
    obstacle = obstacles[int(rng.integers(len(obstacles)))]
    if kind == "random":
        return rng.uniform(-4.0, 4.0, n)
    if kind == "far":
        return 1e4 * unit(rng, n)
    if kind == "surface":
        return surface_point(obstacle, unit(rng, n))
    if kind == "inside":
        origin = obstacle.reference_point
        return origin + rng.uniform(0.0, 1.0) * (surface_point(obstacle, unit(rng, n)) - origin)
    if kind == "reference":
        return obstacle.reference_point
    if kind == "center":
        return obstacle.center
    return attractor.copy()


@st.composite
def situations(draw, moving: bool = False):
    """A scene, a base field, a batch of states (one of each kind) and measured velocities."""
    obstacles, rng = draw(scenes(moving=moving))
    n = obstacles.dimension
    attractor = rng.uniform(-3.0, 3.0, n)
    base_kind = draw(st.sampled_from(["linear", "capped", "constant", "zero", "rotated"]))
    if base_kind == "linear":
        base = pa.LinearAttractor(attractor, gain=float(rng.uniform(0.2, 4.0)))
    elif base_kind == "capped":
        base = pa.LinearAttractor(attractor, gain=4.0, max_speed=float(rng.uniform(0.1, 2.0)))
    elif base_kind == "constant":
        base = pa.ConstantVelocity(unit(rng, n) * rng.uniform(0.01, 2.0))
    elif base_kind == "zero" or n != 2:
        base = pa.ConstantVelocity(np.zeros(n))
    else:
        base = pa.RotatedLinear(attractor, float(rng.uniform(-1.0, 1.0)), speed=5.0)
    x = np.array([state(kind, obstacles, attractor, rng) for kind in STATE_KINDS])
    speed = draw(st.sampled_from([0.0, 1e-9, 1.0, 50.0]))
    xdot = speed * rng.standard_normal(x.shape)
    xdot[0] = 0.0  # always one state at rest
    return obstacles, base, x, xdot, rng


@st.composite
def stable_gains(draw):
    """``(mass, dt, s_obstacle, s_follow, s_compliant)`` with every gain in
    ``(0, 2 m / dt]`` (the discrete bound, inclusive), in any order."""
    mass = draw(st.floats(0.1, 10.0))
    dt = draw(st.sampled_from([0.001, 0.002, 0.01, 0.02, 0.1]))
    bound = 2.0 * mass / dt
    fractions = draw(st.lists(st.floats(1e-3, 1.0), min_size=3, max_size=3))
    return (mass, dt, *(f * bound for f in fractions))


# --------------------------------------------------------------------------------------
# properties


def _reference_normal(obstacles: pa.ObstacleSet, x: np.ndarray) -> np.ndarray:
    geometry = obstacles.evaluate(x)
    return np.einsum("...kn,...kn->...k", geometry.reference_direction, geometry.normal)


@given(situations())
def test_desired_velocity_is_finite_bounded_and_never_enters_an_obstacle(situation):
    obstacles, base, x, _, _ = situation
    ds = pa.ModulationAvoider(base, obstacles)
    f = ds(x)
    f_b = base(x)
    assert f.shape == x.shape
    assert np.all(np.isfinite(f))
    # the bound of docs/paper-mapping.md: |f| <= 2 |f_b| / min(r . n).
    # Per obstacle f_o = (lambda_r P + lambda_e (I - P))
    # f_b with the oblique projection P = r n^T / (r . n); the norm of that operator is
    # convex in (lambda_r, lambda_e) in [0, 2]^2, so at most its value at a corner,
    # 2 / (r . n); |f| is a weighted mean of the |f_o| (static obstacles)
    rn = np.maximum(_reference_normal(obstacles, x).min(axis=-1), 1e-12)
    speed_b = np.linalg.norm(f_b, axis=-1)
    assert np.all(np.linalg.norm(f, axis=-1) <= 2 / rn * speed_b * (1 + 1e-9) + 1e-12)
    # on or inside exactly one obstacle: no velocity component into it
    geometry = obstacles.evaluate(x)
    touching = geometry.gamma <= 1.0
    for p in np.flatnonzero(touching.sum(axis=-1) == 1):
        o = int(np.flatnonzero(touching[p])[0])
        inward = f[p] @ geometry.normal[p, o]
        assert inward >= -1e-9 * (1 + 1 / rn[p]) * max(speed_b[p], 1.0)
    # a zero base velocity (at the attractor, or a zero field) gives exactly zero
    np.testing.assert_array_equal(f[speed_b == 0.0], 0.0)


@given(situations(moving=True))
def test_desired_velocity_around_moving_obstacles_is_finite(situation):
    obstacles, base, x, _, _ = situation
    f = pa.ModulationAvoider(base, obstacles)(x)
    assert np.all(np.isfinite(f))
    # the same numbers from the precomputed-geometry path
    np.testing.assert_allclose(
        pa.ModulationAvoider(base, obstacles)(x, obstacles.evaluate(x)), f, rtol=1e-12, atol=1e-12
    )


@given(situations(), stable_gains())
def test_damping_is_symmetric_positive_definite_within_the_gains(situation, gains):
    obstacles, base, x, xdot, rng = situation
    _, _, s_o, s_f, s_c = gains
    f = pa.ModulationAvoider(base, obstacles)(x)
    controllers = [
        (pa.ObstacleAwareController(obstacles, s_o, s_f, s_c, float(rng.uniform(1.1, 5.0))),
         (s_o, s_f, s_c)),
        (pa.VelocityPreservingController(s_f, s_c), (s_f, s_c)),
    ]  # fmt: skip
    for controller, values in controllers:
        D = controller.damping(x, xdot, f)
        assert D.shape == (*x.shape, x.shape[-1])
        assert np.all(np.isfinite(D))
        np.testing.assert_allclose(D, np.swapaxes(D, -1, -2), rtol=0, atol=1e-12 * max(values))
        eigenvalues = np.linalg.eigvalsh(D)
        assert eigenvalues.min() >= min(values) * (1 - 1e-9)
        assert eigenvalues.max() <= max(values) * (1 + 1e-9)
        force = controller.force(x, xdot, f)
        assert np.all(np.isfinite(force))
        np.testing.assert_allclose(
            force, np.einsum("pij,pj->pi", D, f - xdot), rtol=1e-9, atol=1e-9 * max(values)
        )


@given(situations(), stable_gains())
def test_at_rest_at_the_attractor_the_force_vanishes(situation, gains):
    obstacles, _, x, _, rng = situation
    _, _, s_o, s_f, s_c = gains
    attractor = x[STATE_KINDS.index("attractor")]
    ds = pa.ModulationAvoider(pa.LinearAttractor(attractor, max_speed=1.0), obstacles)
    controller = pa.ObstacleAwareController(obstacles, s_o, s_f, s_c)
    f = ds(attractor)
    np.testing.assert_array_equal(f, 0.0)
    np.testing.assert_array_equal(controller.force(attractor, np.zeros_like(f), f), 0.0)
    xdot = rng.standard_normal(f.shape)
    # f = 0: D is isotropic s_follow (zero-speed reading) wherever no obstacle is near
    d = controller.diagnostics(attractor, xdot, f)
    if d.danger_weight == 0.0 and d.passage_weight == 0.0:
        np.testing.assert_allclose(d.force, -s_f * xdot, rtol=1e-12)


@st.composite
def passages(draw):
    """Two mirror-image obstacles (random shape, size and orientation) and the midpoint
    between them, where the averaged normal vanishes: exactly for axis-aligned dyadic
    scenes (also touching, gap 0), up to round-off for rotated ones."""
    n = draw(st.integers(2, 6))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["ellipsoid", "cuboid", "ray"]))
    exact = draw(st.booleans())
    if exact:
        dyadic = st.sampled_from([0.25, 0.5, 1.0, 2.0])
        sizes = np.array(draw(st.lists(dyadic, min_size=n, max_size=n)))
        middle = np.array(
            draw(st.lists(st.sampled_from([-1.0, 0.0, 0.5]), min_size=n, max_size=n))
        )
        gap = draw(st.sampled_from([0.0, 2.0**-20, 0.25]))
        frame = np.eye(n)
    else:
        sizes = rng.uniform(0.3, 1.5, n)
        middle = rng.uniform(-2.0, 2.0, n)
        gap = draw(st.sampled_from([1e-3, 1e-2, 0.3]))
        frame = random_rotation(rng, n)
    offset = 0.5 * sizes[0] + 0.5 * gap
    pair = []
    for side in (-1.0, 1.0):
        center = middle + side * offset * frame[:, 0]
        if kind == "ellipsoid":
            pair.append(pa.Ellipsoid(center, 0.5 * sizes, rotation=frame))
        else:
            distance = "ray" if kind == "ray" else "euclidean"
            pair.append(pa.Cuboid(center, sizes, rotation=frame, distance=distance))
    return pa.ObstacleSet(pair), middle, frame, 0.0 if exact else 1e-6, rng


@given(passages(), stable_gains())
def test_symmetric_passage_with_zero_averaged_normal_is_finite(passage, gains):
    obstacles, middle, frame, tolerance, rng = passage
    _, _, s_o, s_f, s_c = gains
    n = obstacles.dimension
    controller = pa.ObstacleAwareController(obstacles, s_o, s_f, s_c)
    along = frame[:, 1]
    for f in (np.zeros(n), along, -along):
        for xdot in (np.zeros(n), rng.standard_normal(n)):
            d = controller.diagnostics(middle, xdot, f)
            assert np.linalg.norm(d.averaged_normal) <= tolerance
            assert np.all(np.isfinite(d.damping)) and np.all(np.isfinite(d.force))
            eigenvalues = np.linalg.eigvalsh(d.damping)
            assert min(s_o, s_f, s_c) * (1 - 1e-9) <= eigenvalues.min()
            assert eigenvalues.max() <= max(s_o, s_f, s_c) * (1 + 1e-9)
    f = pa.ModulationAvoider(pa.ConstantVelocity(along), obstacles)(middle)
    assert np.all(np.isfinite(f))


@st.composite
def exact_surfaces(draw):
    """An axis-aligned obstacle whose inflated half sizes are powers of two, and a point on
    its surface at which Gamma is exactly 1.0 in floating point."""
    n = draw(st.integers(2, 6))
    kind = draw(st.sampled_from(["ellipsoid", "cuboid", "ray"]))
    powers = st.sampled_from([0.25, 0.5, 1.0, 2.0])
    reach = np.array(draw(st.lists(powers, min_size=n, max_size=n)))  # inflated half sizes
    margin = draw(st.sampled_from([0.0, 0.125]))
    center = draw(st.lists(st.sampled_from([-2.0, -0.5, 0.0, 1.0]), min_size=n, max_size=n))
    center = np.array(center)
    axis = draw(st.integers(0, n - 1))
    side = draw(st.sampled_from([-1.0, 1.0]))
    if kind == "ellipsoid":
        obstacle = pa.Ellipsoid(center, reach - margin, margin=margin)
    else:
        distance = "ray" if kind == "ray" else "euclidean"
        obstacle = pa.Cuboid(center, 2 * (reach - margin), margin=margin, distance=distance)
    point = center.copy()
    point[axis] += side * reach[axis]
    return pa.ObstacleSet([obstacle]), point, side * np.eye(n)[axis]


@given(exact_surfaces(), stable_gains(), st.sampled_from([0.0, 1.0]))
def test_exactly_on_the_surface(surface, gains, speed):
    obstacles, x, outward = surface
    _, _, s_o, s_f, s_c = gains
    geometry = obstacles.evaluate(x)
    assert geometry.gamma[0] == 1.0
    np.testing.assert_allclose(geometry.normal[0], outward, atol=1e-15)
    n = x.shape[0]
    for velocity in (-outward, outward, np.roll(outward, 1), np.zeros(n)):
        f = pa.ModulationAvoider(pa.ConstantVelocity(velocity), obstacles)(x)
        assert np.all(np.isfinite(f))
        assert f @ outward >= -1e-15  # never into the obstacle
        controller = pa.ObstacleAwareController(obstacles, s_o, s_f, s_c)
        xdot = -speed * outward
        D = controller.damping(x, xdot, f)
        assert np.all(np.isfinite(D)) and np.all(np.isfinite(controller.force(x, xdot, f)))
        eigenvalues = np.linalg.eigvalsh(D)
        assert min(s_o, s_f, s_c) * (1 - 1e-9) <= eigenvalues.min()
        assert eigenvalues.max() <= max(s_o, s_f, s_c) * (1 + 1e-9)


@given(situations(moving=True), stable_gains(), st.sampled_from(sorted(pa.plants.INTEGRATORS)))
def test_short_simulations_with_stable_gains_stay_finite(situation, gains, integrator):
    obstacles, base, x, xdot, rng = situation
    mass, dt, s_o, s_f, s_c = gains
    n = obstacles.dimension
    if rng.uniform() < 0.5:  # an SPD mass matrix with smallest eigenvalue ~ mass
        q = random_rotation(rng, n)
        mass = q @ np.diag(mass * rng.uniform(1.0, 3.0, n)) @ q.T
        mass = 0.5 * (mass + mass.T)
    plant = pa.PointMass(mass, dt, integrator)
    bound = pa.analysis.discrete_stability_bound(mass, dt)
    s_o, s_f, s_c = (min(s, bound) for s in (s_o, s_f, s_c))
    ds = pa.ModulationAvoider(base, obstacles)
    for controller in (
        pa.ObstacleAwareController(obstacles, s_o, s_f, s_c),
        pa.VelocityPreservingController(s_f, s_c),
    ):
        run = pa.simulate(
            controller,
            ds,
            plant,
            x,
            xdot,
            steps=25,
            velocity_noise=float(rng.uniform(0.0, 0.5)),
            impulses=[pa.Impulse(3, rng.standard_normal((len(x), n)) * 10.0)],
            seed=int(rng.integers(2**31)),
        )
        for values in (run.position, run.velocity, run.force, run.desired_velocity, run.gamma):
            assert np.all(np.isfinite(values))
        assert np.all(np.isfinite(run.distance))


# --------------------------------------------------------------------------------------
# the shapes of real scenes: capsules, cylinders, half-spaces, boundaries


@st.composite
def real_scenes(draw):
    """1-5 capsules, cylinders (3-D), half-spaces and boundaries in N = 2..4, and states on
    their surfaces, edges, inside them and at their reference points."""
    n = draw(st.integers(2, 4))
    kinds = draw(st.lists(st.sampled_from(["capsule", "cylinder", "half_space", "boundary"]),
                          min_size=1, max_size=5))  # fmt: skip
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    shapes = [new_shape(rng, n, kind) for kind in kinds]
    obstacles = pa.ObstacleSet(shapes, dimension=n)
    x = []
    for shape in shapes:
        x += [edge_point(shape, rng), shape.reference_point, shape.center]
        origin = shape.reference_point
        x.append(origin + rng.uniform(0, 1) * (surface_point(shape, unit(rng, n)) - origin))
    x.append(rng.uniform(-4, 4, n))
    radii = draw(st.sampled_from([None, 0.0, 0.05, 0.3]))
    return obstacles, np.array(x), radii, rng


@given(real_scenes(), stable_gains())
def test_outputs_near_new_shapes_are_finite_bounded_and_continuous(scene, gains):
    obstacles, x, radii, rng = scene
    _, _, s_o, s_f, s_c = gains
    n = obstacles.dimension
    base = pa.LinearAttractor(rng.uniform(-3, 3, n), max_speed=1.0)
    ds = pa.ModulationAvoider(base, obstacles)
    controller = pa.ObstacleAwareController(obstacles, s_o, s_f, s_c)
    inflation = None if radii is None else np.full(len(x), radii)
    geometry = obstacles.evaluate(x, inflation=inflation)
    assert np.all(np.isfinite(geometry.gamma)) and np.all(geometry.gamma >= 0)
    assert np.all(np.isfinite(geometry.normal)) and np.all(np.isfinite(geometry.distance))
    f = ds(x, inflation=inflation)
    assert np.all(np.isfinite(f))
    rn = np.einsum("pkn,pkn->pk", geometry.reference_direction, geometry.normal).min(axis=-1)
    assert np.all(rn[geometry.gamma.min(axis=-1) > 0] > 0)
    bound = 2 / np.maximum(rn, 1e-12) * np.linalg.norm(base(x), axis=-1)
    assert np.all(np.linalg.norm(f, axis=-1) <= bound * (1 + 1e-9) + 1e-12)
    xdot = rng.standard_normal(x.shape)
    force = controller.force(x, xdot, f, inflation=inflation)
    assert np.all(np.isfinite(force))
    D = controller.damping(x, xdot, f, geometry)
    eigenvalues = np.linalg.eigvalsh(D)
    assert eigenvalues.min() >= min(s_o, s_f, s_c) * (1 - 1e-9)
    assert eigenvalues.max() <= max(s_o, s_f, s_c) * (1 + 1e-9)
    # continuity: a step of 1e-7 m changes the desired velocity by little, away from the
    # reference points (where the reference direction of every star shape is undefined)
    step = 1e-7 * unit(rng, x.shape)
    f_near = ds(x + step, inflation=inflation)
    change = np.linalg.norm(f_near - f, axis=-1)
    references = np.array([o.reference_point for o in obstacles])
    away = np.linalg.norm(x[:, None] - references[None], axis=-1).min(axis=1) > 1e-3
    # ... and outside overlaps: inside several obstacles the weights are equal shares,
    # which switch when a point enters one more (the combination's reading, not a shape's)
    near = np.maximum(geometry.gamma, obstacles.gamma(x + step)) <= 1.0 + 1e-6
    away &= near.sum(axis=-1) <= 1
    assert np.all(change[away] <= 1e-3 * (1.0 + np.linalg.norm(f[away], axis=-1)))
