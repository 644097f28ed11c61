"""The moving-obstacle study's own claims (beyond the paper), decided from its runs.

Three groups, one :class:`~..reporting.verdicts.ClaimSection` of origin ``BEYOND``:

* **collisions**: hypotheses about the two controllers against crossing obstacles
  (collision-free without noise; the obstacle-aware controller better with noise at every
  speed; faster obstacles harder);
* **guarantees**: what the paper's passivity and BIBO arguments need, measured (the bound
  of ``|f|`` with the obstacles' speed, the static bound exceeded, the discrete energy
  balance, the energy the controller injects in the world frame);
* **analysis**: what ``Gamma_crit`` and ``R0`` do at the highest speed.

Rates are decided by Wilson intervals, paired differences (runs that share their start
and noise sequence) by the expanded paired bootstrap, deterministic checks by their exact
value; a verdict is firm only when the interval lies on one side of the threshold.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..reporting.statistics import Interval, mean_difference, wilson_interval
from ..reporting.verdicts import (
    BEYOND,
    Claim,
    ClaimSection,
    Verdict,
    above,
    all_above,
    all_of,
    below,
    share_below,
)
from .study import GAMMA, MAIN, SCALING, MovingResult

#: A rate below this counts as collision-free (its Wilson interval must lie below it).
COLLISION_FREE = 0.01
#: Rounding allowance of the exact bound of ``|f|`` (the bound is attained inside an
#: obstacle, where the modulation's eigenvalue is exactly 2).
BOUND_TOLERANCE = 1e-9
#: Largest relative error of the discrete energy balance that counts as exact.
BALANCE_TOLERANCE = 1e-9

EXPERIMENT = "moving obstacles"
HYPOTHESIS = "our hypothesis"
GUARANTEE = "guarantee, docs/moving_obstacles.md"
INTRO = (
    "Claims of our own about obstacles that move (the paper covers static ones), decided "
    "from this run like the paper's: **holds** or **fails** only when the 95 % interval "
    "of the deciding quantity lies on one side of the threshold (Wilson intervals of "
    "rates, expanded paired bootstrap of differences between runs that share their start "
    "and noise, exact values of deterministic checks), *inconclusive* otherwise. They are "
    "counted apart from the paper's claims. docs/moving_obstacles.md explains the scene, "
    "the criteria and what passivity means in the world frame."
)


#: How the claims name the scene's controllers (others: their table name).
NAMES = {"baseline": "velocity-preserving baseline", "obstacle_aware": "obstacle-aware"}


def _name(controller: str) -> str:
    return NAMES.get(controller, controller.replace("_", "-") + " controller")


def _pct(value: float) -> str:
    return f"{100 * value:.1f} %"


def _rate_text(hits: int, n: int) -> str:
    ci = wilson_interval(hits, n)
    return f"{hits}/{n} = {_pct(hits / max(n, 1))} [{_pct(ci.low)}, {_pct(ci.high)}]"


def _collided(
    result: MovingResult, controller: str, level: float, speed: float, part=MAIN, **extra
) -> np.ndarray:
    rows = result.batch(part=part, controller=controller, level=level, speed=speed, **extra)
    return rows["collided"].astype(float)


def _column(result: MovingResult, name: str, **conditions) -> np.ndarray:
    return result.batch(**conditions)[name].astype(float)


def _collision_free(result: MovingResult, controller: str) -> Claim:
    rates = []
    for speed in result.spec.speeds:
        hits = _collided(result, controller, 0.0, speed)
        rates.append((int(hits.sum()), hits.size, speed))
    verdict = all_of(share_below(h, n, COLLISION_FREE) for h, n, _ in rates)
    worst = max(rates, key=lambda r: (r[0] / max(r[1], 1), r[2]))
    ci = wilson_interval(worst[0], worst[1])
    speeds = f"{result.spec.speeds[0]:g}-{result.spec.speeds[-1]:g} m/s"
    return Claim(
        f"moving.no_noise.{controller}",
        f"{EXPERIMENT}, no noise",
        HYPOTHESIS,
        f"Without noise the {_name(controller)} does not collide with "
        f"obstacles crossing its path at {speeds}.",
        f"at every speed the Wilson 95 % interval of the collision rate lies below "
        f"{_pct(COLLISION_FREE)}",
        f"highest rate {_rate_text(worst[0], worst[1])} at {worst[2]:g} m/s",
        verdict,
        worst[0] / max(worst[1], 1),
        ci,
        COLLISION_FREE,
    )


def _paired_at_every_speed(
    result: MovingResult,
    key: str,
    quote: str,
    criterion: str,
    column: str,
    first: str,
    second: str,
    levels: Sequence[float],
    unit: str,
    scale: float = 1.0,
) -> Claim:
    """``mean(first) - mean(second)`` of ``column`` above 0 at every (level, speed)."""
    found = []
    for level in levels:
        for speed in result.spec.speeds:
            a = _column(result, column, part=MAIN, controller=first, level=level, speed=speed)
            b = _column(result, column, part=MAIN, controller=second, level=level, speed=speed)
            estimate = mean_difference(a, b, seed=result.seed)
            found.append((estimate, level, speed))
    verdict, weakest = all_above([e.ci for e, _, _ in found])
    e, level, speed = found[weakest]
    noise = f", noise {level:g} m/s" if len(levels) > 1 else ""
    measured = (
        f"smallest difference {scale * e.value:+.3g} {unit} [{scale * e.ci.low:+.3g}, "
        f"{scale * e.ci.high:+.3g}] at {speed:g} m/s{noise}"
    )
    return Claim(
        key, EXPERIMENT, HYPOTHESIS, quote, criterion, measured, verdict, e.value, e.ci, 0.0
    )


def _harder_when_faster(result: MovingResult, controller: str) -> Claim:
    level, speeds = result.noisy_level, result.spec.speeds
    fast = _collided(result, controller, level, speeds[-1])
    rest = _collided(result, controller, level, speeds[0])
    e = mean_difference(fast, rest, seed=result.seed)
    return Claim(
        f"moving.faster_harder.{controller}",
        f"{EXPERIMENT}, noise {level:g} m/s",
        HYPOTHESIS,
        f"Faster obstacles are harder: with velocity noise the {_name(controller)} "
        f"collides more often with obstacles "
        f"crossing at {speeds[-1]:g} m/s than with obstacles at rest.",
        f"paired bootstrap interval of the collision rate at {speeds[-1]:g} m/s minus that "
        f"at {speeds[0]:g} m/s (same starts and noise) above 0",
        f"{_pct(fast.mean())} vs {_pct(rest.mean())}, difference {100 * e.value:+.2f} "
        f"points [{100 * e.ci.low:+.2f}, {100 * e.ci.high:+.2f}]",
        above(e.ci, 0.0),
        e.value,
        e.ci,
        0.0,
    )


def _bound_holds(result: MovingResult) -> Claim:
    ratio = _column(result, "bound_ratio", part=MAIN)
    worst = float(np.nanmax(ratio)) if ratio.size else math.nan
    return Claim(
        "moving.desired_speed_bound",
        f"{EXPERIMENT}, guarantees",
        GUARANTEE,
        "Around obstacles moving at up to V the desired velocity stays bounded, |f| <= "
        "2 (|f_b| + V) / min(r . n) + V, so bounded obstacle speeds keep the premise of "
        "the BIBO argument.",
        f"largest ratio of |f| to the bound over every state of every run, below 1 "
        f"(+{BOUND_TOLERANCE:g} for rounding)",
        f"largest ratio {worst:.6f} over {ratio.size} runs",
        below(worst, 1.0 + BOUND_TOLERANCE),
        worst,
        Interval(worst, worst),
        1.0 + BOUND_TOLERANCE,
    )


def _static_bound_exceeded(result: MovingResult) -> Claim:
    top = result.spec.speeds[-1]
    rows = result.batch(part=MAIN, level=0.0, speed=top)
    ratio = rows["static_bound_ratio"].astype(float)
    speed = rows["max_desired_speed"].astype(float)
    worst = float(np.nanmax(ratio)) if ratio.size else math.nan
    return Claim(
        "moving.static_bound_exceeded",
        f"{EXPERIMENT}, guarantees",
        GUARANTEE,
        f"The paper's bound |f| <= 2 |f_b| / min(r . n) does not hold around moving "
        f"obstacles: at {top:g} m/s the avoidance asks for more.",
        f"largest ratio of |f| to 2 |f_b| / min(r . n) over the runs without noise at "
        f"{top:g} m/s above 1",
        f"largest ratio {worst:.3f}; largest |f| {np.nanmax(speed):.2f} m/s (the base "
        "field's cap is 1 m/s)",
        above(worst, 1.0),
        worst,
        Interval(worst, worst),
        1.0,
    )


def _energy_balance(result: MovingResult) -> Claim:
    error = _column(result, "energy_balance_error", part=MAIN, level=0.0)
    worst = float(np.nanmax(error)) if np.any(np.isfinite(error)) else math.nan
    return Claim(
        "moving.energy_balance",
        f"{EXPERIMENT}, guarantees",
        GUARANTEE,
        "The discrete energy balance W_{t+1} - W_t = dt v.F + dt^2 |F|^2 / 2m "
        "(eq:energy_system) still holds along every run with moving obstacles: they change "
        "f, not the energy bookkeeping.",
        f"largest relative error over every step of the runs without noise below "
        f"{BALANCE_TOLERANCE:g}",
        f"largest relative error {worst:.2e} over {error.size} runs",
        below(worst, BALANCE_TOLERANCE),
        worst,
        Interval(worst, worst),
        BALANCE_TOLERANCE,
    )


def _more_energy_when_faster(result: MovingResult) -> Claim:
    speeds = result.spec.speeds
    found = []
    for controller in result.controllers:
        fast = _column(
            result,
            "injected_energy",
            part=MAIN,
            controller=controller,
            level=0.0,
            speed=speeds[-1],
        )
        rest = _column(
            result, "injected_energy", part=MAIN, controller=controller, level=0.0, speed=speeds[0]
        )
        found.append((controller, mean_difference(fast, rest, seed=result.seed), fast, rest))
    verdict, weakest = all_above([e.ci for _, e, _, _ in found])
    measured = "; ".join(
        f"{c.replace('_', '-')} {rest.mean():.2f} -> {fast.mean():.2f} J "
        f"({e.value:+.2f} [{e.ci.low:+.2f}, {e.ci.high:+.2f}])"
        for c, e, fast, rest in found
    )
    low = found[weakest][1]
    return Claim(
        "moving.injected_energy",
        f"{EXPERIMENT}, guarantees",
        GUARANTEE,
        "In the world frame the controller injects more energy the faster the obstacles: "
        "to flee, the agent must be accelerated to their speed.",
        f"for every controller, paired bootstrap interval of the energy injected per run "
        f"(sum of dt max(0, xdot . F)) at {speeds[-1]:g} m/s minus at {speeds[0]:g} m/s, "
        "runs without noise, above 0",
        measured,
        verdict,
        low.value,
        low.ci,
        0.0,
    )


def _lower_rate(
    result: MovingResult,
    key: str,
    quote: str,
    criterion: str,
    pairs: list[tuple[str, np.ndarray, np.ndarray]],
) -> Claim:
    found = [(name, mean_difference(a, b, seed=result.seed), a, b) for name, a, b in pairs]
    if not found:
        return Claim(
            key,
            f"{EXPERIMENT}, analysis",
            HYPOTHESIS,
            quote,
            criterion,
            "not evaluated: the sweep lacks the values",
            Verdict.INCONCLUSIVE,
        )
    verdict, weakest = all_above([e.ci for _, e, _, _ in found])
    measured = "; ".join(
        f"{name}: {_pct(a.mean())} vs {_pct(b.mean())} ({100 * e.value:+.2f} points "
        f"[{100 * e.ci.low:+.2f}, {100 * e.ci.high:+.2f}])"
        for name, e, a, b in found
    )
    low = found[weakest][1]
    return Claim(
        key,
        f"{EXPERIMENT}, analysis",
        HYPOTHESIS,
        quote,
        criterion,
        measured,
        verdict,
        low.value,
        low.ci,
        0.0,
    )


def _gamma_helps(result: MovingResult) -> Claim:
    top, level = result.spec.speeds[-1], result.noisy_level
    values = sorted(result.spec.gamma_criticals)
    pairs = []
    for controller in result.obstacle_aware:
        own = float(result.batch(part=MAIN, controller=controller)["gamma_critical"][0])
        rates = {}
        for value in values:
            part = MAIN if math.isclose(value, own) else GAMMA
            extra = {} if part == MAIN else {"gamma_critical": value}
            rates[value] = _collided(result, controller, level, top, part, **extra)
        if len(values) > 1:
            low, high = values[0], values[-1]
            pairs.append((f"Gamma_crit {low:g} vs {high:g}", rates[low], rates[high]))
    return _lower_rate(
        result,
        "moving.gamma_critical",
        f"A larger Gamma_crit lowers the obstacle-aware collision rate against "
        f"obstacles crossing at {top:g} m/s.",
        f"paired bootstrap interval of the collision rate with the smallest minus the "
        f"largest Gamma_crit of the sweep, velocity noise {level:g} m/s, above 0",
        pairs,
    )


def _scaling_helps(result: MovingResult) -> Claim:
    top, level = result.spec.speeds[-1], result.noisy_level
    values = sorted(result.spec.distance_scalings)
    pairs = []
    if len(values) > 1:
        own = float(result.batch(part=MAIN)["distance_scaling"][0])
        for controller in result.controllers:
            rates = {}
            for value in (values[0], values[-1]):
                part = MAIN if math.isclose(value, own) else SCALING
                extra = {} if part == MAIN else {"distance_scaling": value}
                rates[value] = _collided(result, controller, level, top, part, **extra)
            pairs.append(
                (
                    f"{controller.replace('_', '-')} R0 {values[0]:g} vs {values[-1]:g} m",
                    rates[values[0]],
                    rates[values[-1]],
                )
            )
    return _lower_rate(
        result,
        "moving.distance_scaling",
        f"A larger R0 lowers the collision rate of both controllers against obstacles "
        f"crossing at {top:g} m/s.",
        f"for every controller, paired bootstrap interval of the collision rate with the "
        f"smallest minus the largest R0 of the sweep, velocity noise {level:g} m/s, above 0",
        pairs,
    )


def moving_claims(result: MovingResult) -> ClaimSection:
    """The study's claims (module docstring), as their own report section."""
    baseline = [c for c in result.controllers if c not in result.obstacle_aware]
    claims = [_collision_free(result, c) for c in (*result.obstacle_aware, *baseline)]
    level = result.noisy_level
    for ours in result.obstacle_aware:
        for other in baseline:
            claims.append(
                _paired_at_every_speed(
                    result,
                    f"moving.fewer_collisions.{ours}.{other}",
                    f"With velocity noise ({level:g} m/s) the {_name(ours)} collides less "
                    f"often than the {_name(other)} at every obstacle speed.",
                    "at every speed, paired bootstrap interval of the collision-rate "
                    "difference (runs that share start and noise) above 0",
                    "collided",
                    other,
                    ours,
                    [level],
                    "points",
                    100.0,
                )
            )
            claims.append(
                _paired_at_every_speed(
                    result,
                    f"moving.larger_distance.{ours}.{other}",
                    f"The {_name(ours)} keeps a larger mean minimum distance than the "
                    f"{_name(other)} at every obstacle speed, with and without noise.",
                    "at every speed and noise level, paired bootstrap interval of the mean "
                    "minimum-distance difference above 0",
                    "min_distance",
                    ours,
                    other,
                    list(result.levels),
                    "m",
                )
            )
    claims += [_harder_when_faster(result, c) for c in (*result.obstacle_aware, *baseline)]
    claims += [
        _bound_holds(result),
        _static_bound_exceeded(result),
        _energy_balance(result),
        _more_energy_when_faster(result),
        _gamma_helps(result),
        _scaling_helps(result),
    ]
    return ClaimSection("moving_obstacles", "moving obstacles", BEYOND, tuple(claims), INTRO)


__all__ = ["COLLISION_FREE", "moving_claims"]
