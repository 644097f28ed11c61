"""Energy balance and BIBO stability along simulated trajectories (theorem:passivity,
eq:energy_system, the appendix lemma)."""

from __future__ import annotations

import numpy as np

from ...analysis import kinetic_energy
from ...avoidance import ConstantVelocity
from ...control import VelocityPreservingController
from ...plants import PointMass
from .result import CheckResult

#: Steps of each energy run.
STEPS = 800


def energy_balance_error(velocity, force, next_velocity, mass: float, dt: float) -> np.ndarray:
    """Relative error of the discrete energy balance of one explicit Euler step,
    ``W_{t+1} - W_t = dt v.F + dt^2 |F|^2 / (2 m)`` (eq:energy_system; exact for the Euler
    velocity update ``v_{t+1} = v_t + dt F / m``), for arrays ``(..., N)`` of the velocities
    [m/s] and total forces [N] of a point of mass ``mass`` [kg]; shape ``(...)``."""
    with np.errstate(all="ignore"):
        energy, energy_next = kinetic_energy(velocity, mass), kinetic_energy(next_velocity, mass)
        predicted = dt * np.einsum("...i,...i->...", velocity, force) + dt**2 * np.einsum(
            "...i,...i->...", force, force
        ) / (2 * mass)
        scale = np.maximum(np.abs(predicted) + energy + energy_next, 1e-300)
        return np.abs(energy_next - energy - predicted) / scale


def _run(controller, field, plant, x0, v0, disturbance):
    """Closed loop with an external force ``disturbance(t, x, v)``; returns the history."""
    x, v = x0.copy(), v0.copy()
    speeds, balance_errors = [], []
    for t in range(STEPS):
        f = field(x)
        force = controller.force(x, v, f)
        external = disturbance(t, x, v)
        total = force + external
        mass = float(plant.mass)
        with np.errstate(all="ignore"):
            x_next, v_next = plant.step(x, v, total, check=False)
        balance_errors.append(np.max(energy_balance_error(v, total, v_next, mass, plant.dt)))
        x, v = x_next, v_next
        speeds.append(np.linalg.norm(v, axis=-1))
        if not np.all(np.isfinite(v)) or np.max(np.abs(v)) > 1e12:
            break
    return np.array(speeds), float(np.max(balance_errors))


def check_energy(
    subject: str, controller, field, plant: PointMass, starts: np.ndarray, rng: np.random.Generator
) -> list[CheckResult]:
    """Bounded speed under bounded random disturbances (gains inside the bound), the exact
    discrete energy balance, divergence above the bound, and the marginal case."""
    agents = 64
    dim = starts.shape[1]
    x0 = starts[rng.integers(len(starts), size=agents)]
    f0 = field(x0)
    v_max = max(float(np.max(np.linalg.norm(f0, axis=-1))), 0.1)
    v0 = f0 + 0.5 * v_max * rng.standard_normal((agents, dim))
    largest = max(controller.damping_values)
    force_bound = 0.5 * largest * v_max
    kicks = rng.uniform(-1.0, 1.0, (STEPS, agents, dim))
    kicks *= force_bound / np.maximum(np.linalg.norm(kicks, axis=-1, keepdims=True), 1.0)

    speeds, balance = _run(controller, field, plant, x0, v0, lambda t, x, v: kicks[t])
    half = len(speeds) // 2
    first, second = float(np.max(speeds[:half])), float(np.max(speeds[half:]))
    bounded = np.all(np.isfinite(speeds)) and second <= 1.5 * first
    results = [
        CheckResult(
            "energy",
            subject,
            "theorem:passivity: bounded disturbances give bounded velocities (BIBO), gains "
            "inside the discrete bound",
            "holds",
            "holds" if bounded else "fails",
            f"max speed {first:.3g} m/s in the first half, {second:.3g} m/s in the second "
            f"({agents} agents, {STEPS} steps, |tau_e| <= {force_bound:.3g} N)",
            {
                "max_speed_first_half": first,
                "max_speed_second_half": second,
                "force_bound": force_bound,
                "agents": agents,
                "steps": STEPS,
            },
        ),
        CheckResult(
            "energy",
            subject,
            "eq:energy_system: the discrete energy balance W_{t+1} - W_t = dt v.F + dt^2 "
            "|F|^2 / 2m holds along the trajectories",
            "holds",
            "holds" if balance < 1e-9 else "fails",
            f"largest relative error {balance:.2e}",
            {"max_relative_error": balance},
        ),
    ]

    # beyond the bound: the same scene with isotropic damping 2.2 m / dt diverges
    m, dt = plant.smallest_mass, plant.dt
    unstable = VelocityPreservingController(2.2 * m / dt, 2.2 * m / dt)
    speeds_u, _ = _run(unstable, field, plant, x0, v0, lambda t, x, v: np.zeros_like(x))
    growth = float(speeds_u[-1].max() / max(speeds_u[0].max(), 1e-12))
    results.append(
        CheckResult(
            "energy",
            subject,
            "appendix lemma: damping above 2 m/dt (here 2.2 m/dt) is unstable",
            "fails",
            "holds" if growth < 10 else "fails",
            f"speed grew by a factor {growth:.3g} in {len(speeds_u)} steps",
            {"growth": growth},
        )
    )

    # on the bound: eigenvalue -1. In the lemma's setting (the velocity loop, constant f)
    # an alternating bounded push makes the velocity error grow linearly.
    marginal = VelocityPreservingController(2.0 * m / dt, 2.0 * m / dt)
    constant = ConstantVelocity(np.mean(f0, axis=0))
    direction = np.zeros(dim)
    direction[-1] = 1.0
    push = 0.1 * (m / dt) * v_max
    speeds_m, _ = _run(
        marginal, constant, plant, x0, v0, lambda t, x, v: (-1.0) ** t * push * direction
    )
    growth_m = float(
        np.median(speeds_m[-1]) / max(np.median(speeds_m[len(speeds_m) // 10]), 1e-12)
    )
    results.append(
        CheckResult(
            "energy",
            subject,
            "appendix lemma (inclusive bound): at exactly 2 m/dt the velocity loop (constant f) "
            "stays BIBO",
            "fails",
            "holds" if growth_m < 2 else "fails",
            f"an alternating push of {push:.3g} N grew the median speed {growth_m:.3g}x from step "
            f"{len(speeds_m) // 10} to {len(speeds_m)}: the bound must be strict for BIBO",
            {"growth": growth_m, "push": push},
        )
    )
    return results
