"""The flat-wall collision bound in simulation (lemma:damping_collision_avoidance)."""

from __future__ import annotations

import numpy as np

from ...analysis import collision_free_impact_speed
from ...avoidance import ConstantVelocity
from ...control import ObstacleAwareController
from ...obstacles import Cuboid, ObstacleSet
from ...plants import PointMass
from ...simulation import simulate
from .result import CheckResult

#: Heights above the wall [m] and impact speeds as multiples of the lemma's bound.
HEIGHTS = (0.05, 0.1, 0.2)
RATIOS = (0.25, 0.5, 0.75, 0.95, 1.5, 2.0, 3.0)


def check_collision(
    s_obstacle: float,
    s_follow: float,
    s_compliant: float,
    gamma_critical: float = 3.0,
    mass: float = 1.0,
) -> list[CheckResult]:
    """Flat wall ``y <= 0``, constant ``f = (1, 0)`` parallel to it, impact toward it.

    The lemma bounds impacts by ``s_f delta / m``. Our controller's damping along the
    normal when pushed toward the wall is at least ``s_f`` wherever the danger weight
    ``w >= (s_f - s_c) / (s_o - s_c)``; we simulate (dt = 1 ms, explicit Euler) on a grid
    of heights and impact speeds below and above the bound.
    """
    dt = 1e-3
    wall = ObstacleSet([Cuboid([0.0, -50.0], [1000.0, 100.0])])  # top face at y = 0
    controller = ObstacleAwareController(wall, s_obstacle, s_follow, s_compliant, gamma_critical)
    field = ConstantVelocity([1.0, 0.0])
    plant = PointMass(mass, dt)
    rows = []
    for height in HEIGHTS:
        bound = collision_free_impact_speed(s_follow, height, mass)
        speeds = np.array(RATIOS) * bound
        x0 = np.tile([0.0, height], (len(speeds), 1))
        v0 = np.stack([np.ones_like(speeds), -speeds], axis=-1)
        steps = int(np.ceil(5.0 * mass / min(s_compliant, s_follow) / dt))
        result = simulate(
            controller, field, plant, x0, v0, steps=steps, obstacles=wall, store_states=False
        )
        closest = result.distance.min(axis=0)
        for ratio, speed, d in zip(RATIOS, speeds, closest, strict=True):
            rows.append((height, ratio, float(speed), float(d)))
    below = [r for r in rows if r[1] < 1.0]
    above = [r for r in rows if r[1] > 1.0]
    penetrations_below = sum(d < 0 for *_, d in below)
    penetrations_above = sum(d < 0 for *_, d in above)
    details = {
        "rows": [
            dict(zip(("height", "ratio", "impact_speed", "closest"), r, strict=True)) for r in rows
        ],
        "gains": [s_obstacle, s_follow, s_compliant],
    }
    tightest = min(below, key=lambda r: r[3])
    return [
        CheckResult(
            "collision lemma",
            f"flat wall, s = ({s_obstacle:g}, {s_follow:g}, {s_compliant:g})",
            "lemma:damping_collision_avoidance: impacts below s_f delta / m never reach the wall",
            "holds",
            "holds" if penetrations_below == 0 else "fails",
            f"{penetrations_below} of {len(below)} runs below the bound penetrate (closest "
            f"approach {tightest[3] * 1e3:.1f} mm, at {tightest[1]:.2f} x the bound from "
            f"{tightest[0] * 1e3:.0f} mm); above the bound {penetrations_above} of {len(above)} "
            "penetrate (the damping grows toward s_o near the wall: the bound is conservative)",
            details,
        ),
    ]
