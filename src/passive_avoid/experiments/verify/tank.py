"""The energy tank's guarantee along simulated trajectories: the net energy the
controller puts into the plant never exceeds the tank's initial level (beyond the paper,
``docs/comparison.md``)."""

from __future__ import annotations

import numpy as np

from ...control import EnergyTankController, ObstacleAwareController
from ...simulation import Impulse, simulate
from .result import CheckResult

#: Steps and agents of the run.
STEPS, AGENTS = 400, 32


def check_tank(
    subject: str, controller, field, plant, starts, attractor, rng
) -> list[CheckResult]:
    """The scene's obstacle-aware damping in an energy tank (tank of ``m v^2`` with the
    field's initial speed ``v``), pushed by random one-step forces and velocity noise; the
    injected energy is recomputed from the recorded forces and velocities
    (``dt xdot^T tau + dt^2 tau^T M^-1 tau / 2`` per step)."""
    if not isinstance(controller, ObstacleAwareController) or attractor is None:
        return []
    mass = float(plant.mass)
    dim = starts.shape[1]
    x0 = starts[rng.integers(len(starts), size=AGENTS)]
    speed = max(float(np.max(np.linalg.norm(field(x0), axis=-1))), 0.1)
    level = mass * speed**2
    tank = EnergyTankController(
        controller, attractor, controller.s_follow**2 / (4 * mass), dt=plant.dt, mass=mass,
        initial_level=level, stiffness_radius=1.0,
    )  # fmt: skip
    scale = 0.5 * max(controller.damping_values) * speed
    kicks = [
        Impulse(int(t), scale * rng.standard_normal((AGENTS, dim))) for t in range(0, STEPS, 5)
    ]
    run = simulate(tank, field, plant, x0, steps=STEPS, impulses=kicks,
                   velocity_noise=0.1 * speed, seed=int(rng.integers(2**31)))  # fmt: skip
    v, tau = run.velocity[:-1], run.force
    energy = (
        plant.dt * np.einsum("tbi,tbi->tb", v, tau)
        + 0.5 * plant.dt**2 * np.einsum("tbi,tbi->tb", tau, tau) / mass
    )
    worst = float(np.max(np.cumsum(energy, axis=0)))
    holds = worst <= level * (1 + 1e-9) + 1e-12
    return [
        CheckResult(
            "energy tank",
            subject,
            "(beyond the paper) the net energy the tank controller injects never exceeds "
            "its initial tank level",
            "holds",
            "holds" if holds else "fails",
            f"largest cumulative injection {worst:.4g} J <= tank {level:.4g} J "
            f"({AGENTS} agents, {STEPS} steps, pushes and velocity noise)",
            {"largest_injection": worst, "initial_level": level, "agents": AGENTS},
        )
    ]
