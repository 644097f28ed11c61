"""Soak test: 1e7 random agent-steps over random scenes, zero NaN/inf.

Not part of the default run (marked ``slow``; ``tests/conftest.py`` skips it). Run it with
one command from the repository root::

    python -m pytest -m slow -s tests/test_soak.py

(``-s`` shows the summary it prints.) ``PASSIVE_AVOID_SOAK_STEPS`` changes the number of
agent-steps (default 10_000_000), ``PASSIVE_AVOID_SOAK_SEED`` the seed (default 0).

Every scene is random: 1-12 obstacles of every shape (random margins, rotations,
reference points, R0), some moving, N = 2..6, one of the base fields, either controller
with random gains inside the discrete-time bound ``s <= 2 min eig(M) / dt`` (sometimes
exactly on it), a scalar or matrix mass, any integrator, and velocity / position /
measurement noise and impulses. Starts include states inside obstacles, on their
surfaces, at reference points and at the attractor. A few scenes use a Python callable
as base field or gravity compensation (the general, non-fused loop).
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

import passive_avoid as pa
from helpers import random_rotation, surface_point, unit, varied_obstacle, with_velocity

AGENT_STEPS = int(os.environ.get("PASSIVE_AVOID_SOAK_STEPS", 10_000_000))
SEED = int(os.environ.get("PASSIVE_AVOID_SOAK_SEED", 0))
AGENTS, STEPS = 2_000, 250  # per scene: 5e5 agent-steps


def random_case(rng: np.random.Generator, agents: int):
    """``(controller, dynamics, plant, x0, v0, simulate keyword arguments)``."""
    n = int(rng.integers(2, 7))
    kinds = ["ellipsoid", "cuboid", "ray"] + (["star"] if n == 2 else [])
    obstacles = [
        varied_obstacle(rng, n, kinds[int(rng.integers(len(kinds)))])
        for _ in range(int(rng.integers(1, 13)))
    ]
    if rng.uniform() < 0.25:
        obstacles = [with_velocity(o, 0.3 * rng.standard_normal(n), rng) for o in obstacles]
    scene = pa.ObstacleSet(obstacles)
    attractor = rng.uniform(-3.0, 3.0, n)
    choice = int(rng.integers(6))
    if choice == 0:
        base = pa.LinearAttractor(attractor, gain=float(rng.uniform(0.2, 4.0)))
    elif choice == 1:
        base = pa.LinearAttractor(attractor, gain=4.0, max_speed=float(rng.uniform(0.1, 2.0)))
    elif choice == 2:
        base = pa.ConstantVelocity(unit(rng, n) * rng.uniform(0.0, 2.0))
    elif choice == 3 and n == 2:
        base = pa.RotatedLinear(attractor, float(rng.uniform(-1.0, 1.0)), speed=5.0)
    elif choice == 4:
        gain = float(rng.uniform(0.2, 2.0))
        base = lambda x: gain * (attractor - x)  # noqa: E731 - a Python callable field
    else:
        base = pa.LinearAttractor(attractor, max_speed=1.0)
    dynamics = pa.ModulationAvoider(base, scene, tail_effect=bool(rng.uniform() < 0.2))

    mass: float | np.ndarray = float(rng.uniform(0.1, 10.0))
    if rng.uniform() < 0.3:
        q = random_rotation(rng, n)
        mass = q @ np.diag(mass * rng.uniform(1.0, 3.0, n)) @ q.T
        mass = 0.5 * (mass + mass.T)
    dt = float(rng.choice([0.001, 0.002, 0.01, 0.02, 0.05]))
    bound = pa.analysis.discrete_stability_bound(mass, dt)
    fractions = rng.uniform(0.01, 1.0, 3)
    if rng.uniform() < 0.2:
        fractions[int(rng.integers(3))] = 1.0  # exactly on the (inclusive) bound
    s_o, s_f, s_c = fractions * bound
    gravity = None
    if rng.uniform() < 0.05:
        gravity = lambda x: np.zeros_like(x) + 0.1  # noqa: E731 - exercises the general loop
    if rng.uniform() < 0.6:
        controller = pa.ObstacleAwareController(
            scene,
            s_o,
            s_f,
            s_c,
            float(rng.uniform(1.1, 5.0)),
            speed_critical=float(rng.uniform(0.01, 0.5)),
            max_force=None if rng.uniform() < 0.7 else float(rng.uniform(1.0, 100.0)),
            gravity_compensation=gravity,
        )
    else:
        controller = pa.VelocityPreservingController(s_f, s_c, gravity_compensation=gravity)
    plant = pa.PointMass(mass, dt, str(rng.choice(sorted(pa.plants.INTEGRATORS))))

    x0 = rng.uniform(-4.0, 4.0, (agents, n))
    special = min(agents, 40)
    for p in range(special):
        obstacle = obstacles[p % len(obstacles)]
        kind = p % 4
        if kind == 0:
            x0[p] = obstacle.reference_point
        elif kind == 1:
            x0[p] = surface_point(obstacle, unit(rng, n))
        elif kind == 2:
            origin = obstacle.reference_point
            x0[p] = origin + 0.5 * (surface_point(obstacle, unit(rng, n)) - origin)
        else:
            x0[p] = attractor
    v0 = rng.standard_normal((agents, n)) * rng.choice([0.0, 0.5, 5.0])
    kick = 50.0 * float(np.min(mass))
    impulses = [
        pa.Impulse(int(rng.integers(STEPS)), kick * rng.standard_normal((agents, n)))
        for _ in range(int(rng.integers(0, 3)))
    ]
    options = dict(
        velocity_noise=float(rng.choice([0.0, 0.1, 1.0])),
        position_noise=float(rng.choice([0.0, 0.003, 0.03])),
        measurement_noise=float(rng.choice([0.0, 0.05])),
        impulses=impulses,
        seed=int(rng.integers(2**31)),
    )
    return controller, dynamics, plant, x0, v0, options


@pytest.mark.slow
def test_soak_ten_million_random_agent_steps_have_no_nan_or_inf():
    rng = np.random.default_rng(SEED)
    done = bad = scenes = 0
    per_field = dict.fromkeys(("position", "velocity", "desired_velocity", "force"), 0)
    start = time.perf_counter()
    while done < AGENT_STEPS:
        agents = min(AGENTS, max(1, (AGENT_STEPS - done) // STEPS))
        controller, dynamics, plant, x0, v0, options = random_case(rng, agents)
        run = pa.simulate(controller, dynamics, plant, x0, v0, steps=STEPS, **options)
        for name in per_field:
            count = int(np.count_nonzero(~np.isfinite(getattr(run, name))))
            per_field[name] += count
            bad += count
        # recorded norms, Gamma and distances too (the scenes always have obstacles)
        for values in (run.force_norm, run.gamma, run.distance):
            bad += int(np.count_nonzero(~np.isfinite(values)))
        done += agents * STEPS
        scenes += 1
    elapsed = time.perf_counter() - start
    print(
        f"\nsoak: {done:,} agent-steps in {scenes} random scenes, {elapsed:.1f} s "
        f"({done / elapsed:.3g} agent-steps/s); non-finite values: {bad} "
        f"({', '.join(f'{k} {v}' for k, v in per_field.items())})"
    )
    assert done >= AGENT_STEPS
    assert bad == 0
