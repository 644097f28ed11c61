"""The paper's claims about its experiments, each with a criterion and a computed verdict.

Every claim quotes its sentence (from the paper, or a number from the authors' published
scripts), states the criterion we read it by, and gets a three-valued verdict from the
measurements (:mod:`.reporting.verdicts`): a statistical claim is firm only when the 95 %
interval of its quantity lies on one side of the threshold, and inconclusive otherwise.
Nothing here is tuned to make a claim pass; docs/results.md explains each criterion.

:func:`check_claims` evaluates the claims of a built-in point-mass scene on a
:class:`~.point_mass.runner.SceneResult` (also on a modified copy, for the sensitivity
tables); :func:`robot_claims` those of the robot experiment on per-trial arrays.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from itertools import pairwise
from typing import NamedTuple

import numpy as np

from .point_mass.metrics import OPEN_ORBIT, PERIOD_TOLERANCE, SETTLE_TOLERANCE, TAIL
from .point_mass.runner import GainRun, LevelSummary, SceneResult
from .reporting.statistics import (
    NAN_INTERVAL,
    Interval,
    mean_difference,
    std_difference,
    wilson_interval,
)
from .reporting.verdicts import (
    Claim,
    Verdict,
    above,
    all_of,
    below,
    negate,
    not_evaluated,
    share_above,
    share_below,
    within,
)

#: "Many" / "numerous" collisions: at least this share of the runs or trials.
NUMEROUS = 0.3
#: "Nearly identical" paths separate by less than this share of the push-induced
#: deviation; "different" ones by more than :data:`DIFFERENT` (in between: the paper's
#: wording does not decide).
NEARLY_IDENTICAL, DIFFERENT = 0.25, 0.75
#: A collision rate below this share counts as "no collisions" at a noise level (a
#: 10-epoch run then sees none with probability above 60 %).
RARE = 0.05
#: Equivalence margin of the authors' 80 % collision rate (+- 10 points).
RATE_MARGIN = 0.1
#: "Immediate correction": the velocity error after one step below this share of the
#: initial one; "stable": the error decays below this share by the end of the run.
IMMEDIATE = 1e-6

PAPER_QUALITATIVE = "paper, fig:obstacle_aware_damping_comparison"
PAPER_VELOCITY = "paper, fig:velocity_noise"
PAPER_POSITION = "paper, fig:position_noise"
PAPER_DISCRETE_1 = "paper, fig:discrete_controller_parameters_comparison"
PAPER_DISCRETE_2 = "paper, fig:discrete_controller_parameters_comparison_stable"
PAPER_ROBOT = "paper, tab:evaluation_on_robot_arm"
AUTHORS_SCRIPTS = "the authors' published scripts (10 epochs, seed 0)"


def _pct(share: float) -> str:
    return f"{100 * share:.0f} %"


def _fmt(value: float, ci: Interval, unit: str = "m", digits: int = 3) -> str:
    return f"{value:+.{digits}f} {unit} [{ci.low:+.{digits}f}, {ci.high:+.{digits}f}]"


def _rate(hits: int, n: int) -> str:
    low, high = wilson_interval(hits, n)
    return f"{hits}/{n} = {100 * hits / max(n, 1):.1f} % [{100 * low:.1f}, {100 * high:.1f}]"


def _level(result: SceneResult, controller: str, level: float) -> LevelSummary:
    for row in result.levels:
        if row.controller == controller and np.isclose(row.level, level):
            return row
    raise KeyError(f"controller {controller!r} at level {level:g}")


def _runs(result: SceneResult, controller: str, level: float) -> np.ndarray:
    """Minimum distances of one controller at one level, in epoch order (the epochs of
    both controllers share their noise sequence: paired samples)."""
    runs = result.runs
    mask = runs.where(controller=controller) & np.isclose(
        np.asarray(runs["level"], dtype=float), level
    )
    if not mask.any():
        raise KeyError(f"runs of {controller!r} at level {level:g}")
    order = np.argsort(np.asarray(runs["epoch"])[mask], kind="stable")
    return np.asarray(runs["min_distance"], dtype=float)[mask][order]


def _ci(row: LevelSummary) -> Interval:
    return Interval(row.ci_low, row.ci_high)


def _epochs(result: SceneResult) -> str:
    return f"{result.epochs} epochs"


# -- qualitative -----------------------------------------------------------------------


def _disturbed(result: SceneResult, controller: str, start: int) -> float:
    return _level(result, controller, start).mean


def _path(result: SceneResult, label: str, start: int) -> np.ndarray:
    if label not in result.trajectories:
        raise KeyError(f"trajectory {label}")
    return result.trajectories[label].position[:, start]


def _separation(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.linalg.norm(a - b, axis=-1)))


def _qualitative(result: SceneResult) -> list[Claim]:
    claims = []
    quotes = (
        (
            "toward_lone_obstacle",
            "toward a lone obstacle",
            "With the obstacle-aware controller, the robot avoids collision [...] the "
            "baseline controller [...] is pushed into the obstacle, resulting in a "
            "colliding trajectory.",
        ),
        (
            "between_two_obstacles",
            "between two obstacles",
            "the agent successfully avoids the disturbance using the obstacle-aware "
            "controller while the baseline controller follows a colliding trajectory.",
        ),
    )
    for start, (key, where, quote) in enumerate(quotes):
        base = _disturbed(result, "baseline", start)
        ours = _disturbed(result, "obstacle_aware", start)
        claims.append(
            Claim(
                f"qualitative.{key}",
                "qualitative",
                PAPER_QUALITATIVE,
                quote,
                f"disturbance {where}: minimum distance of the baseline below 0 and of "
                "the obstacle-aware controller above 0 (one deterministic run each)",
                f"baseline {base:+.3f} m, obstacle-aware {ours:+.3f} m",
                all_of([below(base, 0.0), above(ours, 0.0)]),
                estimate=ours - base,
                ci=Interval(ours - base, ours - base),
                threshold=0.0,
            )
        )
    away = 2
    base_d = _path(result, "baseline/disturbed", away)
    ours_d = _path(result, "obstacle_aware/disturbed", away)
    base_u = _path(result, "baseline/undisturbed", away)
    ours_u = _path(result, "obstacle_aware/undisturbed", away)
    gap, deviation = _separation(base_d, ours_d), _separation(base_d, base_u)
    ratio = gap / deviation if deviation > 0 else float("inf")
    toward = []
    for start in range(away):
        push = _separation(
            _path(result, "baseline/disturbed", start),
            _path(result, "baseline/undisturbed", start),
        )
        between = _separation(
            _path(result, "baseline/disturbed", start),
            _path(result, "obstacle_aware/disturbed", start),
        )
        toward.append(between / push if push > 0 else float("inf"))
    identical = below(ratio, NEARLY_IDENTICAL)
    different = above(ratio, DIFFERENT)
    verdict = (
        Verdict.HOLDS
        if identical is Verdict.HOLDS
        else Verdict.FAILS
        if different is Verdict.HOLDS
        else Verdict.INCONCLUSIVE
    )
    claims.append(
        Claim(
            "qualitative.away_nearly_identical",
            "qualitative",
            PAPER_QUALITATIVE,
            "The obstacle-aware and the velocity-preserving controllers produce nearly "
            "identical trajectories [disturbance away from the obstacle].",
            "largest separation of the two disturbed paths relative to the largest "
            "push-induced deviation of the baseline's path (from its undisturbed path): "
            f"nearly identical below {_pct(NEARLY_IDENTICAL)}, different above "
            f"{_pct(DIFFERENT)}, inconclusive in between",
            f"separation {gap:.3f} m = {_pct(ratio)} of the deviation {deviation:.3f} m "
            f"(toward-obstacle starts: {', '.join(_pct(r) for r in toward)}; "
            f"undisturbed paths {_separation(base_u, ours_u):.3f} m apart)",
            verdict,
            estimate=ratio,
            ci=Interval(ratio, ratio),
            threshold=NEARLY_IDENTICAL,
            note="'nearly identical' is not quantified in the paper; the number decides "
            "only outside the stated band",
        )
    )
    return claims


# -- velocity noise --------------------------------------------------------------------


def _velocity_noise(result: SceneResult) -> list[Claim]:
    levels = [float(v) for v in result.scene.experiment.levels]
    epochs = _epochs(result)
    base_05 = _level(result, "baseline", 0.5)
    ours = [_level(result, "obstacle_aware", v) for v in levels]
    worst = min(ours, key=lambda r: r.ci_low)
    at_zero = mean_difference(_runs(result, "obstacle_aware", 0.0), _runs(result, "baseline", 0.0))
    below_09 = [r for r in ours if r.level < 0.9 - 1e-9]
    rarest = max(below_09, key=lambda r: r.collision_rate) if below_09 else None
    high = [r for r in ours if r.level >= 0.9 - 1e-9]
    return [
        Claim(
            "velocity_noise.baseline_below_zero_at_0.5",
            "velocity noise",
            PAPER_VELOCITY,
            "the velocity-following controller's mean distance falls below zero already "
            "at a velocity noise variance of 0.5 m/s",
            "baseline mean minimum distance at a noise std of 0.5 m/s below 0 (95 % "
            "bootstrap CI of the mean)",
            f"{_fmt(base_05.mean, _ci(base_05))} ({epochs})",
            below(_ci(base_05), 0.0),
            base_05.mean,
            _ci(base_05),
            0.0,
        ),
        Claim(
            "velocity_noise.many_baseline_collisions_at_0.5",
            "velocity noise",
            PAPER_VELOCITY,
            "indicating that many trajectories collide with at least one obstacle",
            f"'many' read as at least {_pct(NUMEROUS)} of the baseline runs at 0.5 m/s "
            "(Wilson 95 % interval)",
            _rate(base_05.collisions, base_05.n),
            share_above(base_05.collisions, base_05.n, NUMEROUS),
            base_05.collision_rate,
            Interval(base_05.rate_low, base_05.rate_high),
            NUMEROUS,
            note="'many' is not quantified in the paper",
        ),
        Claim(
            "velocity_noise.obstacle_aware_rejects_noise",
            "velocity noise",
            PAPER_VELOCITY,
            "The obstacle-aware controller effectively rejects the noise impacting the "
            "velocity, even as the noise variance increases.",
            "read as: the obstacle-aware mean minimum distance stays above 0 at every "
            f"noise level up to {max(levels):g} m/s (every CI above 0)",
            f"lowest: {_fmt(worst.mean, _ci(worst))} at {worst.level:g} m/s ({epochs})",
            all_of(above(_ci(r), 0.0) for r in ours),
            worst.mean,
            _ci(worst),
            0.0,
            note="the sentence names no number; the figure shows the mean above 0",
        ),
        Claim(
            "velocity_noise.larger_distance_without_noise",
            "velocity noise",
            PAPER_VELOCITY,
            "the obstacle-aware controller maintains a higher minimal distance along the "
            "trajectory without noise.",
            "obstacle-aware minus baseline minimum distance at 0 m/s above 0 (deterministic)",
            f"{_level(result, 'obstacle_aware', 0.0).mean:+.3f} m vs "
            f"{_level(result, 'baseline', 0.0).mean:+.3f} m",
            above(at_zero.ci, 0.0),
            at_zero.value,
            at_zero.ci,
            0.0,
        ),
        Claim(
            "velocity_noise.authors_80_percent",
            "velocity noise",
            AUTHORS_SCRIPTS,
            "80 % of the baseline runs collide at 0.5 m/s.",
            f"equivalence: the Wilson 95 % interval of the baseline's collision rate at "
            f"0.5 m/s inside 80 +- {100 * RATE_MARGIN:.0f} %; fails if it excludes 80 %",
            _rate(base_05.collisions, base_05.n),
            _equivalent(Interval(base_05.rate_low, base_05.rate_high), 0.8, RATE_MARGIN),
            base_05.collision_rate,
            Interval(base_05.rate_low, base_05.rate_high),
            0.8,
        ),
        Claim(
            "velocity_noise.authors_collisions_only_at_0.9",
            "velocity noise",
            AUTHORS_SCRIPTS,
            "the obstacle-aware runs collide only at 0.9 and 1.0 m/s.",
            f"collision rate of the obstacle-aware runs below {_pct(RARE)} at every level "
            "below 0.9 m/s (Wilson 95 % intervals)",
            (
                f"highest below 0.9 m/s: {_rate(rarest.collisions, rarest.n)} at "
                f"{rarest.level:g} m/s"
                if rarest is not None
                else "no level below 0.9 m/s"
            )
            + "; "
            + ", ".join(f"{_rate(r.collisions, r.n)} at {r.level:g} m/s" for r in high),
            all_of(share_below(r.collisions, r.n, RARE) for r in below_09),
            rarest.collision_rate if rarest is not None else float("nan"),
            Interval(rarest.rate_low, rarest.rate_high) if rarest else NAN_INTERVAL,
            RARE,
        ),
    ]


def _equivalent(interval: Interval, value: float, margin: float) -> Verdict:
    if not interval.low <= value <= interval.high:
        return Verdict.FAILS
    return within(interval, value - margin, value + margin)


# -- position noise --------------------------------------------------------------------


def _zero_crossing(rows: list[LevelSummary]) -> str:
    """The noise level where the mean crosses 0 (linear interpolation), as text."""
    for a, b in pairwise(rows):
        if a.mean > 0 >= b.mean:
            level = a.level + (b.level - a.level) * a.mean / (a.mean - b.mean)
            return f"the mean crosses 0 at about {level:.3f} m"
    return "the mean does not cross 0 in the sweep"


def _position_noise(result: SceneResult) -> list[Claim]:
    levels = [float(v) for v in result.scene.experiment.levels]
    epochs = _epochs(result)
    ours_all = [_level(result, "obstacle_aware", v) for v in levels]
    ours = [r for r in ours_all if r.level < 0.023]
    worst = min(ours, key=lambda r: r.ci_low)
    base = [_level(result, "baseline", v) for v in levels]
    highest = max(base, key=lambda r: r.ci_high)
    base_0, ours_0 = _level(result, "baseline", 0.0), _level(result, "obstacle_aware", 0.0)
    noisy = [v for v in levels if v > 0]
    spread = [
        std_difference(_runs(result, "baseline", v), _runs(result, "obstacle_aware", v))
        for v in noisy
    ]
    smallest = min(spread, key=lambda e: e.ci.low) if spread else None
    return [
        Claim(
            "position_noise.obstacle_aware_above_zero_below_0.023",
            "position noise",
            PAPER_POSITION,
            "the obstacle-aware creates trajectories with the mean distance above zero "
            "for standard deviations of the position noise smaller than 0.023 m.",
            "obstacle-aware mean minimum distance above 0 at every level below 0.023 m "
            "(every CI above 0)",
            f"lowest below 0.023 m: {_fmt(worst.mean, _ci(worst))} at {worst.level:g} m "
            f"({epochs}); {_zero_crossing(ours_all)}",
            all_of(above(_ci(r), 0.0) for r in ours),
            worst.mean,
            _ci(worst),
            0.0,
        ),
        Claim(
            "position_noise.baseline_below_zero_everywhere",
            "position noise",
            PAPER_POSITION,
            "the velocity-preserving controller's mean distance to the surface is below "
            "zero for all experiment runs, indicating collisions.",
            "'all experiment runs' read as all noise levels (a mean is over runs): every "
            "level's CI below 0",
            f"highest: {_fmt(highest.mean, _ci(highest))} at {highest.level:g} m ({epochs})",
            all_of(below(_ci(r), 0.0) for r in base),
            highest.mean,
            _ci(highest),
            0.0,
        ),
        Claim(
            "position_noise.without_noise",
            "position noise",
            PAPER_POSITION,
            "The obstacle-aware controller maintains a greater distance to the surface "
            "even when no noise is present, while the velocity-preserving controller "
            "already exhibits collisions.",
            "at 0 m (deterministic): obstacle-aware above 0, baseline below 0",
            f"{ours_0.mean:+.3f} m vs {base_0.mean:+.3f} m",
            all_of([above(ours_0.mean, 0.0), below(base_0.mean, 0.0)]),
            ours_0.mean - base_0.mean,
            Interval(ours_0.mean - base_0.mean, ours_0.mean - base_0.mean),
            0.0,
        ),
        Claim(
            "position_noise.baseline_higher_variance",
            "position noise",
            PAPER_POSITION,
            "the velocity-preserving controller exhibits a higher distance variance",
            "at every noise level above 0: std of the baseline's minimum distance minus "
            "the obstacle-aware one's above 0 (paired bootstrap CI over the epochs)",
            (
                f"smallest difference {_fmt(smallest.value, smallest.ci)} at "
                f"{noisy[spread.index(smallest)]:g} m; larger at "
                f"{sum(e.value > 0 for e in spread)} of {len(noisy)} levels"
                if smallest is not None
                else "no noisy level"
            ),
            all_of(above(e.ci, 0.0) for e in spread),
            smallest.value if smallest is not None else float("nan"),
            smallest.ci if smallest is not None else NAN_INTERVAL,
            0.0,
        ),
    ]


# -- discrete time ---------------------------------------------------------------------


def _gain(result: SceneResult, integrator: str, factor: float) -> GainRun:
    for run in result.gains:
        if run.integrator == integrator and np.isclose(run.factor, factor):
            return run
    raise KeyError(f"a {integrator} run with k = {factor:g}")


def _integrator(result: SceneResult, integrator: str | None) -> str:
    return result.scene.plant.integrator if integrator is None else integrator


def _discrete_time_1(result: SceneResult, integrator: str | None = None) -> list[Claim]:
    name = _integrator(result, integrator)
    k2 = _gain(result, name, 2.0)
    one_step = k2.error_after_one_step / k2.initial_error
    decay = k2.final_error / k2.initial_error
    high = [_gain(result, name, k) for k in (2.1, 2.5)]
    return [
        Claim(
            "discrete_time_1.critical_damping_immediate_correction",
            "discrete time 1",
            PAPER_DISCRETE_1,
            "The critical value of s_i = 2.0 m/dt results in stable behavior with "
            "immediate correction to the desired velocity.",
            f"at k = 2.0 ({name} update): velocity error after one step below "
            f"{IMMEDIATE:g} of the initial one (immediate correction) and at the end "
            f"below {IMMEDIATE:g} of it (stable: the error decays)",
            f"velocity error {k2.initial_error:.2f} -> {k2.error_after_one_step:.2f} (one "
            f"step) -> {k2.final_error:.2f} m/s (end); linearised error dynamics "
            f"max |1 - dt s/m| = {k2.spectral_radius:.2f}; error visible in the positions "
            f"at the end {k2.final_apparent_error:.1e} m/s",
            all_of([below(one_step, IMMEDIATE), below(decay, IMMEDIATE)]),
            one_step,
            Interval(one_step, one_step),
            IMMEDIATE,
            note="at 2 m/dt the error flips sign every step without decaying (eigenvalue "
            "-1); m/dt corrects in one step; the trapezoid position update hides the "
            "oscillation from the positions, not from the velocity",
        ),
        Claim(
            "discrete_time_1.high_damping_unstable",
            "discrete time 1",
            PAPER_DISCRETE_1,
            "High damping leads to unstable behavior with increasingly high oscillations.",
            f"for k = 2.1 and 2.5 ({name} update): linearised error dynamics "
            "max |1 - dt s/m| above 1, the measured velocity error grows (per-step "
            "factor above 1) and flips sign in at least 90 % of the steps",
            "; ".join(
                f"k = {r.factor:g}: max |1 - dt s/m| = {r.spectral_radius:.2f}, error "
                f"x{r.error_growth:.3f} per step to {r.final_error:.1e} m/s, sign flips "
                f"{_pct(r.error_alternation)}"
                for r in high
            ),
            all_of(
                v
                for r in high
                for v in (
                    above(r.spectral_radius, 1.0),
                    above(r.error_growth, 1.0),
                    above(r.error_alternation, 0.9 - 1e-12),
                )
            ),
        ),
    ]


def _converges(run: GainRun) -> Verdict:
    """Settles at the attractor: within the tolerance over the whole tail (holds), or
    outside it over the whole tail (fails)."""
    if not run.bounded:
        return Verdict.FAILS
    return below(Interval(run.tail_distance_min, run.tail_distance_max), SETTLE_TOLERANCE)


def _orbit(run: GainRun) -> str:
    if not run.bounded:
        return "diverges"
    text = (
        f"distance to the attractor {run.tail_distance_min:.3f}-{run.tail_distance_max:.3f}"
        f" m over the last {_pct(TAIL)} of the steps"
    )
    if run.settle_step >= 0:
        text += f", within {SETTLE_TOLERANCE:g} m from step {run.settle_step}"
    elif run.orbit_period:
        text += f", periodic with period {run.orbit_period} steps"
    elif math.isfinite(run.orbit_closure):
        text += f", closed to {100 * run.orbit_closure:.1f} % of its size"
    return text


def _discrete_time_2(result: SceneResult, integrator: str | None = None) -> list[Claim]:
    name = _integrator(result, integrator)
    low, k20, k21, k23 = (_gain(result, name, k) for k in (0.5, 2.0, 2.1, 2.3))
    if not low.bounded or _converges(low) is Verdict.HOLDS:
        cycle = Verdict.FAILS
    elif low.orbit_closure <= PERIOD_TOLERANCE:
        cycle = Verdict.HOLDS
    elif low.orbit_closure > OPEN_ORBIT:
        cycle = Verdict.FAILS
    else:
        cycle = Verdict.INCONCLUSIVE
    unstable = all_of([above(k23.spectral_radius, 1.0), negate(_converges(k23))])
    return [
        Claim(
            "discrete_time_2.low_damping_limit_cycle",
            "discrete time 2",
            PAPER_DISCRETE_2,
            "With lower damping (top left), there is a large drift of the system, which "
            "converges to a limit cycle.",
            f"k = 0.5 ({name} update): a bounded closed orbit: over the last {_pct(TAIL)} "
            "of the steps the run keeps moving and every position of the second half lies "
            f"within {_pct(PERIOD_TOLERANCE)} of the orbit's size from the path it traced a "
            "revolution before (periodic or not); fails if it settles at the attractor, "
            f"diverges or stays more than {_pct(OPEN_ORBIT)} off its earlier path",
            _orbit(low),
            cycle,
            note="the drift is not quantified in the paper",
        ),
        Claim(
            "discrete_time_2.critical_converges",
            "discrete time 2",
            PAPER_DISCRETE_2,
            "The controller with a critical stiffness of 2.0 m/dt leads to fast "
            "convergence and a stable system.",
            f"k = 2.0 ({name} update): the distance to the attractor stays below "
            f"{SETTLE_TOLERANCE:g} m over the last {_pct(TAIL)} of the steps (the step "
            "from which it does is reported: 'fast' is not quantified)",
            _orbit(k20),
            _converges(k20),
            k20.tail_distance_max,
            Interval(k20.tail_distance_min, k20.tail_distance_max),
            SETTLE_TOLERANCE,
        ),
        Claim(
            "discrete_time_2.visibly_stable_at_2.1",
            "discrete time 2",
            PAPER_DISCRETE_2,
            "Interestingly, with damping of 2.1 m/dt in combination with the nonlinear "
            "dynamics, we obtain a visibly stable system.",
            f"k = 2.1 ({name} update) converges as 2.0 does (a bounded orbit that never "
            "settles is not read as stable: with the paper's Euler update 2.3 stays "
            "bounded too, and the paper calls it unstable)",
            _orbit(k21),
            _converges(k21),
            k21.tail_distance_max,
            Interval(k21.tail_distance_min, k21.tail_distance_max),
            SETTLE_TOLERANCE,
            note="'visibly stable' is not defined in the paper",
        ),
        Claim(
            "discrete_time_2.high_damping_unstable",
            "discrete time 2",
            PAPER_DISCRETE_2,
            "The high damping of 2.3 m/dt leads to an unstable system.",
            f"k = 2.3 ({name} update): the attractor is an unstable equilibrium "
            "(linearised error dynamics max |1 - dt s/m| above 1) and the run does not "
            f"settle there (distance above {SETTLE_TOLERANCE:g} m over the last "
            f"{_pct(TAIL)} of the steps)",
            f"max |1 - dt s/m| = {k23.spectral_radius:.2f}; {_orbit(k23)}",
            unstable,
            k23.spectral_radius,
            Interval(k23.spectral_radius, k23.spectral_radius),
            1.0,
            note="with the Euler update the speed cap of the field keeps the unstable "
            "motion bounded; with the trapezoid update it diverges",
        ),
    ]


#: Claim checks by built-in scene name; the discrete-time ones take the integrator.
CHECKS: dict[str, Callable[..., list[Claim]]] = {
    "qualitative": _qualitative,
    "velocity_noise": _velocity_noise,
    "position_noise": _position_noise,
    "discrete_time_1": _discrete_time_1,
    "discrete_time_2": _discrete_time_2,
}
#: Experiments whose claims take an ``integrator`` (they run both updates at once).
PER_INTEGRATOR = ("discrete_time_1", "discrete_time_2")


def has_claims(scene_name: str) -> bool:
    """Whether the paper makes claims about the built-in scene of this name."""
    return scene_name in CHECKS


def check_claims(result: SceneResult, integrator: str | None = None) -> list[Claim]:
    """The paper's claims about ``result``'s scene ([] for scenes the paper has not).

    ``integrator`` selects the update whose runs the discrete-time claims read (default:
    the scene's, the paper's Euler). A claim that needs something the scene lacks (a
    user's edited copy of a built-in scene) is returned as not evaluated (inconclusive).
    """
    name = result.scene.name
    check = CHECKS.get(name)
    if check is None:
        return []
    try:
        if name in PER_INTEGRATOR:
            return check(result, integrator)
        return check(result)
    except KeyError as missing:
        return [not_evaluated(f"{name}.not_evaluated", name.replace("_", " "), missing.args[0])]


# -- robot arm -------------------------------------------------------------------------


class ConditionTrials(NamedTuple):
    """Per-trial metrics of one condition of the robot experiment, in trial order (trial
    ``i`` of every condition shares its randomisation: paired samples).

    Attributes:
        closest_distance: Closest TCP distance to the cube [m], shape ``(T,)``.
        max_force: Maximum control force [N], ``(T,)``.
        collided: Robot-cube contact, ``(T,)`` bool.
    """

    closest_distance: np.ndarray
    max_force: np.ndarray
    collided: np.ndarray


OURS, BASELINE, UNDISTURBED = "obstacle-aware", "velocity-preserving", "undisturbed"


def robot_claims(trials: Mapping[str, ConditionTrials]) -> list[Claim]:
    """The paper's tab:evaluation_on_robot_arm claims against the simulated trials."""
    missing = [c for c in (OURS, BASELINE) if c not in trials]
    if missing:
        return [not_evaluated("robot.not_evaluated", "robot arm", f"condition {missing[0]!r}")]
    ours, base = trials[OURS], trials[BASELINE]
    n = len(base.collided)
    distance = mean_difference(ours.closest_distance, base.closest_distance)
    force = mean_difference(ours.max_force, base.max_force)
    hits, ours_hits = int(np.count_nonzero(base.collided)), int(np.count_nonzero(ours.collided))

    def mm(values: np.ndarray) -> str:
        std = float(np.std(values, ddof=1)) if len(values) > 1 else 0.0
        return f"{1e3 * float(np.mean(values)):.0f} +- {1e3 * std:.0f} mm"

    still = ""
    if UNDISTURBED in trials:
        still = f"; undisturbed {mm(trials[UNDISTURBED].closest_distance)}"
    difference_mm = Interval(1e3 * distance.ci.low, 1e3 * distance.ci.high)
    return [
        Claim(
            "robot.larger_distance",
            "robot arm",
            PAPER_ROBOT,
            "On average, the robot passes further away from the obstacle using the "
            "obstacle-aware controller (105 +- 21 vs 18 +- 21 mm).",
            "obstacle-aware minus velocity-preserving closest distance above 0 (paired "
            "bootstrap CI of the mean over the trials)",
            f"{mm(ours.closest_distance)} vs {mm(base.closest_distance)}{still}; difference "
            f"{_fmt(1e3 * distance.value, difference_mm, 'mm', 1)} ({n} trials)",
            above(distance.ci, 0.0),
            distance.value,
            distance.ci,
            0.0,
        ),
        Claim(
            "robot.numerous_collisions",
            "robot arm",
            PAPER_ROBOT,
            "numerous trajectories lead to collisions with the box [velocity-preserving]; "
            "the obstacle-aware damping avoids collision",
            f"'numerous' read as at least {_pct(NUMEROUS)} of the velocity-preserving trials "
            "(Wilson 95 % interval), and no obstacle-aware trial touches the box",
            f"collisions: velocity-preserving {_rate(hits, n)}, obstacle-aware "
            f"{ours_hits}/{len(ours.collided)}",
            all_of(
                [
                    share_above(hits, n, NUMEROUS),
                    Verdict.HOLDS if ours_hits == 0 else Verdict.FAILS,
                ]
            ),
            hits / max(n, 1),
            wilson_interval(hits, n),
            NUMEROUS,
            note="'numerous' is not quantified in the paper",
        ),
        Claim(
            "robot.higher_forces",
            "robot arm",
            PAPER_ROBOT,
            "This is achieved through momentarily higher forces (4.12 +- 0.25 vs 3.58 +- 0.24 N).",
            "obstacle-aware minus velocity-preserving maximum force above 0 (paired "
            "bootstrap CI of the mean over the trials)",
            f"{float(np.mean(ours.max_force)):.2f} vs {float(np.mean(base.max_force)):.2f} "
            f"N; difference {_fmt(force.value, force.ci, 'N', 2)}",
            above(force.ci, 0.0),
            force.value,
            force.ci,
            0.0,
            note="absolute forces differ from the lab: a short simulated push, see docs/panda.md",
        ),
    ]
