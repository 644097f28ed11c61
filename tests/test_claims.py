"""The claim logic (``passive_avoid.experiments.claims``) on synthetic results.

Every claim function is fed results built by hand, so that each claim must hold, must
fail and must be inconclusive; edge cases include runs without a single collision, a
single trial, missing levels and diverged runs. No simulation runs here.
"""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from passive_avoid.experiments.claims import (
    BASELINE,
    OURS,
    UNDISTURBED,
    ConditionTrials,
    check_claims,
    has_claims,
    robot_claims,
)
from passive_avoid.experiments.point_mass.runner import (
    GainRun,
    SceneResult,
    _level_summary,
)
from passive_avoid.experiments.reporting.runs import RunTable
from passive_avoid.experiments.reporting.verdicts import Verdict
from passive_avoid.experiments.scenes import load_scene

HOLDS, FAILS, OPEN = Verdict.HOLDS, Verdict.FAILS, Verdict.INCONCLUSIVE


def _verdicts(claims) -> dict[str, Verdict]:
    return {c.key.split(".", 1)[1]: c.verdict for c in claims}


# -- synthetic noise sweeps ------------------------------------------------------------


def sweep(name: str, distances: dict[str, np.ndarray]) -> SceneResult:
    """A noise-sweep result of the built-in scene ``name`` whose minimum distances are
    ``distances[controller]`` of shape ``(levels, epochs)`` (epoch ``e`` of every
    controller is paired, as common random numbers make it)."""
    scene = load_scene(name)
    levels = np.array(scene.experiment.levels)
    columns: dict[str, list] = {"controller": [], "level": [], "epoch": [], "min_distance": []}
    summaries = []
    epochs = 0
    for controller, values in distances.items():
        values = np.asarray(values, dtype=float)
        assert values.shape[0] == len(levels)
        epochs = values.shape[1]
        for index, level in enumerate(levels):
            row = values[index]
            columns["controller"] += [controller] * epochs
            columns["level"] += [level] * epochs
            columns["epoch"] += list(range(epochs))
            columns["min_distance"] += list(row)
            summaries.append(
                _level_summary(controller, level, (row, row < 0, np.ones(epochs)), index)
            )
    return SceneResult(scene, RunTable(columns), summaries, [], {}, epochs, 0, 0.0)


def _constant(levels: int, epochs: int, value: float) -> np.ndarray:
    return np.full((levels, epochs), value)


def _noisy(rng, levels: int, epochs: int, mean, std) -> np.ndarray:
    mean = np.broadcast_to(np.asarray(mean, dtype=float), (levels,))[:, None]
    std = np.broadcast_to(np.asarray(std, dtype=float), (levels,))[:, None]
    values = mean + std * rng.standard_normal((levels, epochs))
    values[0] = mean[0, 0]  # the noise-free level is deterministic
    return values


def sweep_verdicts(name: str, base: np.ndarray, ours: np.ndarray) -> dict[str, Verdict]:
    return _verdicts(check_claims(sweep(name, {"baseline": base, "obstacle_aware": ours})))


VELOCITY_LEVELS = 11  # 0, 0.1, ..., 1.0 m/s
AT_05 = 5


def test_velocity_noise_claims_hold_on_a_clear_separation(rng):
    base = _noisy(rng, VELOCITY_LEVELS, 1000, np.linspace(0.12, -0.3, 11), 0.05)
    ours = _noisy(rng, VELOCITY_LEVELS, 1000, np.full(11, 0.2), 0.01)
    base[AT_05] = np.where(np.arange(1000) < 800, -0.1, 0.05)  # 80 % collide
    verdict = sweep_verdicts("velocity_noise", base, ours)
    assert verdict["baseline_below_zero_at_0.5"] is HOLDS
    assert verdict["many_baseline_collisions_at_0.5"] is HOLDS
    assert verdict["obstacle_aware_rejects_noise"] is HOLDS
    assert verdict["larger_distance_without_noise"] is HOLDS
    assert verdict["authors_80_percent"] is HOLDS
    # no obstacle-aware collision at all in 9000 runs below 0.9 m/s: the rate is firmly rare
    assert verdict["authors_collisions_only_at_0.9"] is HOLDS


def test_velocity_noise_claims_fail_when_the_baseline_keeps_its_distance(rng):
    base = _noisy(rng, VELOCITY_LEVELS, 1000, np.full(11, 0.12), 0.01)
    ours = _noisy(rng, VELOCITY_LEVELS, 1000, np.full(11, 0.1), 0.01)
    ours[3:9] = -0.05  # obstacle-aware collides from 0.3 m/s on
    verdict = sweep_verdicts("velocity_noise", base, ours)
    assert verdict["baseline_below_zero_at_0.5"] is FAILS
    assert verdict["many_baseline_collisions_at_0.5"] is FAILS  # no collisions at all
    assert verdict["obstacle_aware_rejects_noise"] is FAILS
    assert verdict["larger_distance_without_noise"] is FAILS  # 0.10 < 0.12
    assert verdict["authors_80_percent"] is FAILS  # 0 % excludes 80 %
    assert verdict["authors_collisions_only_at_0.9"] is FAILS


def test_velocity_noise_claims_are_inconclusive_at_ten_epochs_near_the_thresholds(rng):
    base = _noisy(rng, VELOCITY_LEVELS, 10, np.full(11, 0.1), 0.05)
    base[AT_05] = [-0.2, 0.2, -0.15, 0.15, -0.1, 0.1, -0.05, 0.05, -0.12, 0.12]  # mean 0
    ours = _noisy(rng, VELOCITY_LEVELS, 10, np.full(11, 0.2), 0.01)
    ours[8] = [0.3, -0.3, 0.25, -0.25, 0.2, -0.2, 0.1, -0.1, 0.05, -0.05]  # mean 0 at 0.8
    verdict = sweep_verdicts("velocity_noise", base, ours)
    assert verdict["baseline_below_zero_at_0.5"] is OPEN
    assert verdict["obstacle_aware_rejects_noise"] is OPEN
    # 5 of 10 collide: Wilson [24 %, 76 %] straddles 30 %; 8/10 would straddle 80 +- 10 %
    assert verdict["many_baseline_collisions_at_0.5"] is OPEN
    # no collision below 0.9 m/s except at 0.8 (5/10): fails; without it, 0 in 80 runs
    # is not enough to call the rate below 5 %
    assert verdict["authors_collisions_only_at_0.9"] is FAILS
    ours[8] = 0.2
    verdict = sweep_verdicts("velocity_noise", base, ours)
    assert verdict["authors_collisions_only_at_0.9"] is OPEN


def test_the_authors_80_percent_is_an_equivalence_claim():
    def verdict(hits: int, n: int) -> Verdict:
        base = _constant(VELOCITY_LEVELS, n, 0.1)
        base[AT_05] = np.where(np.arange(n) < hits, -0.1, 0.1)
        ours = _constant(VELOCITY_LEVELS, n, 0.2)
        result = sweep("velocity_noise", {"baseline": base, "obstacle_aware": ours})
        return _verdicts(check_claims(result))["authors_80_percent"]

    assert verdict(800, 1000) is HOLDS  # [77.4, 82.4] inside 70-90 %
    assert verdict(8, 10) is OPEN  # [49, 94]: contains 80 %, not inside 70-90 %
    assert verdict(700, 1000) is FAILS  # [67, 73] excludes 80 %
    assert verdict(0, 10) is FAILS


POSITION_LEVELS = 11  # 0, 0.003, ..., 0.03 m


def test_position_noise_claims(rng):
    base = _noisy(rng, POSITION_LEVELS, 1000, np.full(11, -0.06), np.linspace(0, 0.1, 11))
    above_until_0_021 = np.concatenate([np.full(8, 0.03), [-0.01, -0.02, -0.03]])
    ours = _noisy(rng, POSITION_LEVELS, 1000, above_until_0_021, np.linspace(0, 0.05, 11))
    verdict = sweep_verdicts("position_noise", base, ours)
    assert verdict["obstacle_aware_above_zero_below_0.023"] is HOLDS  # +0.02 at 0.021 m
    assert verdict["baseline_below_zero_everywhere"] is HOLDS
    assert verdict["without_noise"] is HOLDS
    assert verdict["baseline_higher_variance"] is HOLDS
    # the obstacle-aware mean crosses 0 near 0.018 m; the baseline rises above 0 at one level
    ours = _noisy(rng, POSITION_LEVELS, 1000, np.linspace(0.03, -0.06, 11), 0.01)
    base[4] = 0.05 + 0.001 * rng.standard_normal(1000)
    verdict = sweep_verdicts("position_noise", base, ours)
    assert verdict["obstacle_aware_above_zero_below_0.023"] is FAILS
    assert verdict["baseline_below_zero_everywhere"] is FAILS
    assert verdict["baseline_higher_variance"] is FAILS  # std 0.001 < 0.01 at 0.012 m


def test_position_noise_variance_claim_is_paired_and_can_be_inconclusive(rng):
    shared = rng.standard_normal((POSITION_LEVELS, 1000))
    base = -0.06 + 0.05 * shared
    ours = 0.03 + 0.05 * shared  # identical spread, perfectly correlated: difference 0
    base[0], ours[0] = -0.06, 0.03
    claims = check_claims(sweep("position_noise", {"baseline": base, "obstacle_aware": ours}))
    variance = next(c for c in claims if c.key.endswith("baseline_higher_variance"))
    assert variance.verdict is OPEN
    assert variance.ci.low <= 0.0 <= variance.ci.high
    assert variance.estimate == pytest.approx(0.0, abs=1e-12)


def test_without_noise_claim_needs_both_sides_of_zero():
    base = _constant(POSITION_LEVELS, 5, -0.1)
    ours = _constant(POSITION_LEVELS, 5, -0.01)  # greater, but it also collides
    verdict = sweep_verdicts("position_noise", base, ours)
    assert verdict["without_noise"] is FAILS
    assert verdict["baseline_higher_variance"] is OPEN  # zero spread everywhere


# -- synthetic disturbances --------------------------------------------------------------


def disturbance(separation: float, toward: tuple[float, float] = (-0.05, 0.2)) -> SceneResult:
    """A qualitative result: three starts; the away start's two disturbed paths separate
    by ``separation`` times the baseline's push-induced deviation (1 m)."""
    scene = load_scene("qualitative")
    t = np.linspace(0.0, 1.0, 50)
    straight = np.stack([t, np.zeros_like(t)], -1)
    bump = np.stack([np.zeros_like(t), np.sin(np.pi * t)], -1)  # max 1 m at t = 0.5
    paths = {}
    for name, size in (("baseline", 1.0), ("obstacle_aware", 1.0 - separation)):
        paths[f"{name}/disturbed"] = np.stack([straight + bump] * 2 + [straight + size * bump], 1)
        paths[f"{name}/undisturbed"] = np.stack([straight] * 3, 1)
    trajectories = {k: SimpleNamespace(position=v) for k, v in paths.items()}
    levels = []
    for controller, first in (("baseline", toward[0]), ("obstacle_aware", toward[1])):
        for start in range(3):
            value = first if start < 2 else 0.4
            levels.append(_level_summary(controller, start, ([value], [value < 0], [1.0]), 0))
    return SceneResult(scene, RunTable({}), levels, [], trajectories, 1, 0, 0.0)


@pytest.mark.parametrize(
    ("separation", "expected"), [(0.1, HOLDS), (0.5, OPEN), (0.9, FAILS), (0.0, HOLDS)]
)
def test_nearly_identical_reads_the_separation_relative_to_the_push(separation, expected):
    claims = check_claims(disturbance(separation))
    away = next(c for c in claims if c.key.endswith("away_nearly_identical"))
    assert away.verdict is expected
    assert away.estimate == pytest.approx(separation, abs=0.01)


def test_disturbance_claims_toward_obstacles():
    verdict = _verdicts(check_claims(disturbance(0.1)))
    assert verdict["toward_lone_obstacle"] is HOLDS
    assert verdict["between_two_obstacles"] is HOLDS
    for toward in ((0.05, 0.2), (-0.05, -0.01)):  # baseline safe / obstacle-aware collides
        verdict = _verdicts(check_claims(disturbance(0.1, toward)))
        assert verdict["toward_lone_obstacle"] is FAILS
    verdict = _verdicts(check_claims(disturbance(0.1, (0.0, 0.2))))  # exactly on the surface
    assert verdict["toward_lone_obstacle"] is OPEN


# -- synthetic gain sweeps -------------------------------------------------------------


def gain(integrator: str, factor: float, **fields) -> GainRun:
    values = dict(
        s_follow=factor,
        s_compliant=factor,
        spectral_radius=abs(1 - factor),
        initial_error=1.0,
        error_after_one_step=abs(1 - factor),
        final_error=1.0,
        final_apparent_error=1.0,
        final_distance=float("nan"),
        behaviour="-",
        error_growth=abs(1 - factor),
        error_alternation=1.0 if factor > 1 else 0.0,
        bounded=True,
        orbit_spread=1.0,
        orbit_period=0,
        orbit_closure=1.0,
        tail_distance_min=1.0,
        tail_distance_max=1.2,
        settle_step=-1,
    )
    values.update(fields)
    return GainRun(integrator, float(factor), **values)


def gain_result(name: str, runs: list[GainRun]) -> SceneResult:
    return SceneResult(load_scene(name), RunTable({}), [], runs, {}, 1, 0, 0.0)


def _dt1(k2: dict, high: dict) -> dict[str, Verdict]:
    runs = [gain("euler", 2.0, **k2)] + [gain("euler", k, **high) for k in (2.1, 2.5)]
    return _verdicts(check_claims(gain_result("discrete_time_1", runs)))


def test_discrete_time_one_critical_damping():
    deadbeat = dict(error_after_one_step=0.0, final_error=0.0, spectral_radius=0.0)
    assert _dt1(deadbeat, {})["critical_damping_immediate_correction"] is HOLDS
    # the paper's case: the error flips sign with the same size every step
    flipping = dict(error_after_one_step=1.0, final_error=1.0, spectral_radius=1.0)
    assert _dt1(flipping, {})["critical_damping_immediate_correction"] is FAILS
    # corrected at once, but it comes back: not stable
    back = dict(error_after_one_step=0.0, final_error=0.5)
    assert _dt1(back, {})["critical_damping_immediate_correction"] is FAILS


def test_discrete_time_one_high_damping():
    growing = dict(spectral_radius=1.2, error_growth=1.2, error_alternation=1.0)
    assert _dt1({}, growing)["high_damping_unstable"] is HOLDS
    decaying = dict(spectral_radius=0.8, error_growth=0.8, error_alternation=1.0)
    assert _dt1({}, decaying)["high_damping_unstable"] is FAILS
    no_oscillation = dict(spectral_radius=1.2, error_growth=1.2, error_alternation=0.0)
    assert _dt1({}, no_oscillation)["high_damping_unstable"] is FAILS
    on_the_bound = dict(spectral_radius=1.0, error_growth=1.0, error_alternation=1.0)
    assert _dt1({}, on_the_bound)["high_damping_unstable"] is OPEN


def _dt2(**by_factor) -> dict[str, Verdict]:
    runs = []
    for integrator in ("euler", "trapezoid"):
        for k in (0.5, 2.0, 2.1, 2.3):
            fields = by_factor.get(f"{integrator}_{str(k).replace('.', '_')}", {})
            runs.append(gain(integrator, k, **fields))
    return _verdicts(check_claims(gain_result("discrete_time_2", runs)))


SETTLED = dict(tail_distance_min=0.0, tail_distance_max=0.01, settle_step=10, orbit_spread=0.0)


def test_discrete_time_two_limit_cycle():
    assert _dt2(euler_0_5=dict(orbit_closure=0.001))["low_damping_limit_cycle"] is HOLDS
    assert _dt2(euler_0_5=dict(orbit_closure=0.05))["low_damping_limit_cycle"] is OPEN
    assert _dt2(euler_0_5=dict(orbit_closure=0.3))["low_damping_limit_cycle"] is FAILS
    assert _dt2(euler_0_5=dict(SETTLED))["low_damping_limit_cycle"] is FAILS
    diverged = dict(bounded=False, orbit_closure=0.0)
    assert _dt2(euler_0_5=diverged)["low_damping_limit_cycle"] is FAILS


def test_discrete_time_two_convergence_and_instability():
    verdict = _dt2(euler_2_0=SETTLED, euler_2_1=SETTLED, euler_2_3=dict(spectral_radius=1.3))
    assert verdict["critical_converges"] is HOLDS
    assert verdict["visibly_stable_at_2.1"] is HOLDS
    assert verdict["high_damping_unstable"] is HOLDS
    # a bounded orbit around the attractor is not convergence
    verdict = _dt2(euler_2_0=dict(tail_distance_min=1.1, tail_distance_max=1.2))
    assert verdict["critical_converges"] is FAILS
    # passing through the tolerance without staying: not decided by the run
    verdict = _dt2(euler_2_1=dict(tail_distance_min=0.01, tail_distance_max=0.3))
    assert verdict["visibly_stable_at_2.1"] is OPEN
    # settling at the attractor with a stable linearisation: not unstable
    verdict = _dt2(euler_2_3=dict(SETTLED, spectral_radius=0.7))
    assert verdict["high_damping_unstable"] is FAILS


def test_discrete_time_claims_read_the_requested_integrator():
    runs = [gain("euler", k) for k in (0.5, 2.0, 2.1, 2.3)]
    runs += [gain("trapezoid", k, **SETTLED) for k in (0.5, 2.0, 2.1, 2.3)]
    result = gain_result("discrete_time_2", runs)
    assert _verdicts(check_claims(result))["critical_converges"] is FAILS  # the scene's euler
    assert _verdicts(check_claims(result, "trapezoid"))["critical_converges"] is HOLDS
    claims = check_claims(result, "leapfrog")
    assert len(claims) == 1 and claims[0].verdict is OPEN  # not evaluated: no such runs
    assert "leapfrog" in claims[0].measured


# -- robot -----------------------------------------------------------------------------


def trials(closest, force, collided) -> ConditionTrials:
    return ConditionTrials(
        np.asarray(closest, float), np.asarray(force, float), np.asarray(collided, bool)
    )


def test_robot_claims_hold_fail_and_are_inconclusive(rng):
    n = 10
    ours = trials(0.13 + 0.002 * rng.standard_normal(n), 29 + rng.standard_normal(n), [0] * n)
    base = trials(
        0.02 + 0.009 * rng.standard_normal(n), 22 + rng.standard_normal(n), [1] * 6 + [0] * 4
    )
    still = trials(np.full(n, 0.167), np.full(n, 17.0), [0] * n)
    verdict = _verdicts(robot_claims({OURS: ours, BASELINE: base, UNDISTURBED: still}))
    assert verdict == {
        "larger_distance": HOLDS,
        "numerous_collisions": HOLDS,
        "higher_forces": HOLDS,
    }
    # the 16 N case: no baseline collision at all, the baseline's force higher
    weak = trials(
        0.094 + 0.006 * rng.standard_normal(n), 21.6 + 0.5 * rng.standard_normal(n), [0] * n
    )
    ours_weak = trials(
        0.15 + 0.002 * rng.standard_normal(n), 18.2 + 0.3 * rng.standard_normal(n), [0] * n
    )
    verdict = _verdicts(robot_claims({OURS: ours_weak, BASELINE: weak}))
    assert verdict == {
        "larger_distance": HOLDS,
        "numerous_collisions": FAILS,
        "higher_forces": FAILS,
    }
    # four trials without a collision cannot rule out 30 %; equal forces are open
    few = trials([0.05, 0.06, 0.04, 0.05], [20, 22, 21, 23], [0] * 4)
    mine = trials([0.1, 0.11, 0.09, 0.1], [21, 21, 22, 22], [0] * 4)
    verdict = _verdicts(robot_claims({OURS: mine, BASELINE: few}))
    assert verdict["numerous_collisions"] is OPEN and verdict["higher_forces"] is OPEN
    # one obstacle-aware collision fails the claim however many baseline trials collide
    ours_hit = ours._replace(collided=np.array([1] + [0] * (n - 1), bool))
    assert _verdicts(robot_claims({OURS: ours_hit, BASELINE: base}))["numerous_collisions"] is (
        FAILS
    )


def test_robot_claims_with_one_trial_and_missing_conditions():
    single = {OURS: trials([0.1], [5.0], [0]), BASELINE: trials([0.0], [4.0], [1])}
    one = _verdicts(robot_claims(single))
    # a single trial has a degenerate interval: the distance and force are decided, the
    # collision share (Wilson [21 %, 100 %]) is not
    assert one == {"larger_distance": HOLDS, "numerous_collisions": OPEN, "higher_forces": HOLDS}
    missing = robot_claims({OURS: trials([0.1], [5.0], [0])})
    assert len(missing) == 1 and missing[0].verdict is OPEN


def test_only_built_in_scenes_have_claims():
    assert has_claims("velocity_noise") and not has_claims("my3d")
    result = sweep("velocity_noise", {"baseline": _constant(11, 2, 0.1)})
    renamed = result._replace(scene=dataclasses.replace(result.scene, name="mine"))
    assert check_claims(renamed) == []
    # the edited copy lacks the obstacle-aware runs: not evaluated, counted inconclusive
    claims = check_claims(result)
    assert (
        len(claims) == 1 and claims[0].verdict is OPEN and "obstacle_aware" in claims[0].measured
    )
