"""The paper's claims (SPEC section 7) checked against our measurements.

Each check returns :class:`Claim` rows: what the paper says, what we measure (mean, CI,
epochs) and whether it holds. Nothing is tuned to make a claim pass: the scenes are the
authors' (SPEC 8) and a claim that fails is reported as failing.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np

from .point_mass.runner import LevelSummary, SceneResult


class Claim(NamedTuple):
    """One row of the claim table."""

    experiment: str
    paper: str
    measured: str
    holds: bool | None
    note: str = ""


def _level(result: SceneResult, controller: str, level: float) -> LevelSummary:
    for row in result.levels:
        if row.controller == controller and np.isclose(row.level, level):
            return row
    raise KeyError((controller, level))


def _fmt(row: LevelSummary, unit: str = "m") -> str:
    return f"{row.mean:+.3f} {unit} [{row.ci_low:+.3f}, {row.ci_high:+.3f}]"


#: Note on a claim whose 95 % interval straddles zero.
SEED_DEPENDENT = "95 % CI includes 0: at this number of epochs the verdict depends on the seed"


def _significance(row: LevelSummary, sign: int) -> str:
    inside = row.ci_high < 0 if sign < 0 else row.ci_low > 0
    return "" if inside else SEED_DEPENDENT


def _qualitative(result: SceneResult) -> list[Claim]:
    base = [_level(result, "baseline", i) for i in range(3)]
    ours = [_level(result, "obstacle_aware", i) for i in range(3)]
    rows = []
    for i, where in ((0, "toward a lone obstacle"), (1, "between two obstacles")):
        rows.append(
            Claim(
                "qualitative",
                f"Disturbance {where}: the baseline collides, the obstacle-aware "
                "controller does not.",
                f"min distance baseline {base[i].mean:+.3f} m, "
                f"obstacle-aware {ours[i].mean:+.3f} m",
                base[i].mean < 0 < ours[i].mean,
            )
        )
    a = result.trajectories["baseline/disturbed"].position[:, 2]
    b = result.trajectories["obstacle_aware/disturbed"].position[:, 2]
    gap = float(np.max(np.linalg.norm(a - b, axis=-1)))
    rows.append(
        Claim(
            "qualitative",
            "Disturbance away from the obstacle: both controllers give nearly "
            "identical trajectories.",
            f"min distance {base[2].mean:+.3f} / {ours[2].mean:+.3f} m; largest separation of the "
            f"two paths {gap:.3f} m",
            abs(base[2].mean - ours[2].mean) < 0.1,
            "criterion: minimum distances within 0.1 m (the authors' own pair differs by 0.04 m)",
        )
    )
    return rows


def _velocity_noise(result: SceneResult) -> list[Claim]:
    epochs = result.epochs
    levels = result.scene.experiment.levels
    base_05 = _level(result, "baseline", 0.5)
    ours = [_level(result, "obstacle_aware", v) for v in levels]
    worst = min(ours, key=lambda r: r.mean)
    base_0, ours_0 = _level(result, "baseline", 0.0), _level(result, "obstacle_aware", 0.0)
    first_hit = next((r.level for r in ours if r.collisions), None)
    return [
        Claim(
            "velocity noise",
            "Baseline mean minimum distance falls below 0 already at a noise std of 0.5 m/s.",
            f"{_fmt(base_05)} at 0.5 m/s ({epochs} epochs)",
            base_05.mean < 0,
            _significance(base_05, -1),
        ),
        Claim(
            "velocity noise",
            "Obstacle-aware mean minimum distance stays above 0 for every "
            "noise level up to 1.0 m/s.",
            f"lowest mean {_fmt(worst)} at {worst.level:g} m/s ({epochs} epochs)",
            all(r.mean > 0 for r in ours),
            _significance(worst, +1),
        ),
        Claim(
            "velocity noise",
            "Obstacle-aware keeps a larger distance than the baseline even without noise.",
            f"{ours_0.mean:+.3f} m vs {base_0.mean:+.3f} m at 0 m/s",
            ours_0.mean > base_0.mean,
        ),
        Claim(
            "velocity noise",
            "(authors' scripts) 80 % of baseline runs collide at 0.5 m/s.",
            f"{100 * base_05.collision_rate:.0f} % [{100 * base_05.rate_low:.0f}, "
            f"{100 * base_05.rate_high:.0f}] (Wilson 95 %)",
            base_05.rate_low <= 0.8 <= base_05.rate_high,
            "holds if 80 % lies in the Wilson interval",
        ),
        Claim(
            "velocity noise",
            "(authors' scripts) obstacle-aware runs collide only at 0.9 and 1.0 m/s.",
            "first collisions at "
            + (f"{first_hit:g} m/s" if first_hit is not None else "no level"),
            first_hit is None or first_hit >= 0.9,
        ),
    ]


def _position_noise(result: SceneResult) -> list[Claim]:
    epochs = result.epochs
    levels = result.scene.experiment.levels
    below = [v for v in levels if v < 0.023]
    ours = [_level(result, "obstacle_aware", v) for v in below]
    worst = min(ours, key=lambda r: r.mean)
    base = [_level(result, "baseline", v) for v in levels]
    highest = max(base, key=lambda r: r.mean)
    base_0, ours_0 = _level(result, "baseline", 0.0), _level(result, "obstacle_aware", 0.0)
    noisy = [v for v in levels if v > 0]
    wider = sum(
        _level(result, "baseline", v).std > _level(result, "obstacle_aware", v).std for v in noisy
    )
    return [
        Claim(
            "position noise",
            "Obstacle-aware mean distance stays above 0 for position-noise std below 0.023 m.",
            f"lowest mean below 0.023 m: {_fmt(worst)} at {worst.level:g} m ({epochs} epochs)",
            all(r.mean > 0 for r in ours),
            _significance(worst, +1),
        ),
        Claim(
            "position noise",
            "Baseline mean distance is below 0 for every noise level.",
            f"highest mean {_fmt(highest)} at {highest.level:g} m",
            all(r.mean < 0 for r in base),
            _significance(highest, -1),
        ),
        Claim(
            "position noise",
            "Without noise the obstacle-aware controller keeps a positive "
            "distance while the baseline already collides.",
            f"{ours_0.mean:+.3f} m vs {base_0.mean:+.3f} m at 0 m",
            ours_0.mean > 0 > base_0.mean,
        ),
        Claim(
            "position noise",
            "The baseline's distance varies more (higher variance).",
            f"baseline std larger at {wider} of {len(noisy)} noise levels",
            wider > len(noisy) / 2,
        ),
    ]


def _gain(result: SceneResult, integrator: str, factor: float):
    for run in result.gains:
        if run.integrator == integrator and np.isclose(run.factor, factor):
            return run
    raise KeyError((integrator, factor))


def _discrete_time_1(result: SceneResult) -> list[Claim]:
    k2 = _gain(result, "euler", 2.0)
    k2t = _gain(result, "trapezoid", 2.0)
    k1 = _gain(result, "euler", 1.0)
    unstable = [_gain(result, "euler", k) for k in (2.1, 2.5)]
    return [
        Claim(
            "discrete time 1",
            "The critical damping 2.0 m/dt gives stable behaviour with "
            "immediate correction to the desired velocity.",
            f"Euler: velocity error {k2.initial_error:.2f} -> {k2.error_after_one_step:.2f} "
            f"(one step) -> {k2.final_error:.2f} m/s (step 100): flips sign, never decays. "
            f"Trapezoid: velocity error {k2t.final_error:.2f} m/s, but the error seen in the "
            f"positions is {k2t.final_apparent_error:.1e} m/s",
            False,
            f"1 - dt s/m = -1 at 2 m/dt; m/dt is deadbeat (error {k1.error_after_one_step:.1e} "
            "after one step). The apparent stability is an artefact of the trapezoidal "
            "position update.",
        ),
        Claim(
            "discrete time 1",
            "Higher damping (2.1, 2.5 m/dt) is unstable with increasing oscillations.",
            ", ".join(f"k = {r.factor:g}: error {r.final_error:.1e} m/s" for r in unstable),
            all(r.behaviour == "diverges" for r in unstable),
        ),
    ]


def _discrete_time_2(result: SceneResult) -> list[Claim]:
    def both(k):
        e, t = _gain(result, "euler", k), _gain(result, "trapezoid", k)
        return f"k = {k:g}: Euler {e.behaviour}, trapezoid {t.behaviour}", e, t

    text_05, e05, _ = both(0.5)
    text_20, e20, _ = both(2.0)
    text_21, e21, _ = both(2.1)
    text_23, e23, _ = both(2.3)
    return [
        Claim(
            "discrete time 2",
            "Low damping (0.5 m/dt) drifts and ends in a limit cycle.",
            text_05,
            e05.behaviour.startswith("limit cycle"),
        ),
        Claim(
            "discrete time 2",
            "2.0 m/dt converges fast; 2.1 m/dt is visibly stable.",
            f"{text_20}; {text_21}",
            e20.behaviour == "converges" and e21.behaviour == "converges",
            "holds for neither integrator: with the paper's Euler update both settle on a "
            "bounded limit cycle; with the authors' trapezoid update 2.0 converges but 2.1 "
            "diverges",
        ),
        Claim(
            "discrete time 2",
            "2.3 m/dt is unstable.",
            text_23,
            e23.behaviour == "diverges",
            "with Euler the capped field keeps the motion bounded (a period-2 oscillation); "
            "with the trapezoid update it diverges",
        ),
    ]


#: Claim checks by built-in scene name.
CHECKS: dict[str, Callable[[SceneResult], list[Claim]]] = {
    "qualitative": _qualitative,
    "velocity_noise": _velocity_noise,
    "position_noise": _position_noise,
    "discrete_time_1": _discrete_time_1,
    "discrete_time_2": _discrete_time_2,
}


def check_claims(result: SceneResult) -> list[Claim]:
    """The paper's claims about ``result``'s scene ([] for scenes the paper has not)."""
    check = CHECKS.get(result.scene.name)
    if check is None:
        return []
    try:
        return check(result)
    except KeyError as missing:  # a user's edited copy of a built-in scene
        return [
            Claim(
                result.scene.name,
                "(claims of the paper)",
                f"not evaluated: the scene lacks {missing}",
                None,
            )
        ]
