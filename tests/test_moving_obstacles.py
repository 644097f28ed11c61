"""The moving-obstacle study (experiments/moving/): its runs and metrics against
independent computations, its claims' directions, its report, the reproduce wiring."""

from __future__ import annotations

import json

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.exceptions import SceneError
from passive_avoid.experiments import cli
from passive_avoid.experiments.moving import StudySpec, run_moving_study, total_steps
from passive_avoid.experiments.moving.claims import moving_claims
from passive_avoid.experiments.moving.report import add_to_report, study_report
from passive_avoid.experiments.moving.study import (
    GAMMA,
    MAIN,
    RUN_COLUMNS,
    SCALING,
    at_speed,
    draw_starts,
    load_study_scene,
)
from passive_avoid.experiments.reporting.report import Report, write_report
from passive_avoid.experiments.reporting.runs import RunTable
from passive_avoid.experiments.reporting.verdicts import BEYOND, Verdict
from passive_avoid.experiments.scenes import with_values

STUDY = StudySpec(speeds=(0.0, 1.5), gamma_criticals=(1.5, 3.0), distance_scalings=(0.5, 1.0))
EPOCHS = 12


@pytest.fixture(scope="module")
def scene():
    return with_values(load_study_scene(), {"plant.steps": 220})


@pytest.fixture(scope="module")
def result(scene):
    return run_moving_study(scene, epochs=EPOCHS, seed=3, spec=STUDY)


def test_the_batches_share_starts_and_noise(result, scene):
    runs = result.runs
    # main: 2 controllers x 2 levels x 2 speeds; Gamma_crit 1.5: 2 speeds; R0 0.5: 2 x 2
    assert len(runs) == EPOCHS * (8 + 2 + 4)
    assert set(runs["part"]) == {MAIN, GAMMA, SCALING}
    assert runs.names == list(RUN_COLUMNS)
    starts = draw_starts(scene, STUDY, EPOCHS, 3)
    np.testing.assert_allclose(result.starts, starts)
    assert np.all(np.abs(starts - [-2.5, 0.0]) <= 0.25)
    for controller in result.controllers:
        for speed in STUDY.speeds:
            rows = result.batch(part=MAIN, controller=controller, level=0.5, speed=speed)
            np.testing.assert_array_equal(rows["epoch"], np.arange(EPOCHS))
            np.testing.assert_allclose(rows["start_x"], starts[:, 0])
            np.testing.assert_allclose(rows["start_y"], starts[:, 1])
            assert set(rows["seed"]) == {3}
    assert total_steps(scene, STUDY) == 14 * 220


def test_at_speed_keeps_the_direction_and_rejects_other_paths(scene):
    fast = at_speed(scene, 1.5).build_obstacles()
    np.testing.assert_allclose(fast[0].linear_velocity, [0.0, 1.5])
    np.testing.assert_allclose(fast[1].linear_velocity, [0.0, -1.5])
    np.testing.assert_allclose(fast[0].center_at(1.75), [-0.75, 0.0])  # crossing kept
    still = at_speed(scene, 0.0).build_obstacles()
    np.testing.assert_allclose([o.center for o in still], [[-0.75, 0.0], [0.75, 0.0]])
    wavy = with_values(
        scene, {"obstacles[0].motion": {"type": "sinusoid", "amplitude": [0, 1], "period": 2}}
    )
    with pytest.raises(SceneError, match=r"'obstacles\[0\].motion' the speed sweep"):
        at_speed(wavy, 1.0)
    with pytest.raises(SceneError, match="needs obstacles with a 'motion'"):
        run_moving_study(pa.experiments.scenes.load_scene("velocity_noise"), epochs=2)


def test_the_metrics_match_an_independent_run(result, scene):
    """Re-simulate one batch with the library's public calls and recompute the metrics
    with plain NumPy from the states."""
    speed, controller = 1.5, "obstacle_aware"
    variant = at_speed(scene, speed)
    obstacles = variant.build_obstacles()
    run = pa.simulate(
        variant.controller(controller).build(obstacles),
        variant.dynamics.build(obstacles),
        variant.build_plant(),
        result.starts,
        steps=variant.plant.steps,
        obstacles=obstacles,
        seed=3,
    )
    rows = result.batch(part=MAIN, controller=controller, level=0.0, speed=speed)
    # the distance to the discs where they were at each step (radius 0.3 + margin 0.15)
    times = run.time
    centres = np.stack([o.center_at(times) for o in variant.build_obstacles()], axis=1)
    gap = np.linalg.norm(run.position[:, :, None, :] - centres[:, None], axis=-1) - 0.45
    np.testing.assert_allclose(rows["min_distance"], gap.min(axis=(0, 2)), atol=1e-9)
    np.testing.assert_array_equal(rows["collided"], gap.min(axis=(0, 2)) < 0)
    power = np.einsum("tbi,tbi->tb", run.velocity[:-1], run.force)
    np.testing.assert_allclose(rows["injected_energy"], 0.02 * np.clip(power, 0, None).sum(0))
    np.testing.assert_allclose(rows["controller_work"], 0.02 * power.sum(0))
    # work-energy: the Euler step adds dt^2 |F|^2 / 2m on top of the work, from rest
    kinetic = 0.5 * np.sum(run.velocity[-1] ** 2, axis=-1)
    extra = 0.02**2 * np.sum(run.force**2, axis=(0, 2)) / 2
    np.testing.assert_allclose(rows["controller_work"] + extra, kinetic, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(
        rows["max_desired_speed"], np.linalg.norm(run.desired_velocity, axis=-1).max(0)
    )
    np.testing.assert_allclose(rows["max_speed"], np.linalg.norm(run.velocity, axis=-1).max(0))


def test_at_speed_zero_the_runs_equal_static_obstacles(result, scene):
    """Obstacles on paths at rest are the scene's discs at their anchors, static."""
    static = with_values(scene, {"obstacles[*].motion": None})
    obstacles = static.build_obstacles()
    assert not obstacles.is_moving
    run = pa.simulate(
        static.controller("baseline").build(obstacles),
        static.dynamics.build(obstacles),
        static.build_plant(),
        result.starts,
        steps=static.plant.steps,
        obstacles=obstacles,
        velocity_noise=0.5,
        seed=3,
        store_states=False,
    )
    rows = result.batch(part=MAIN, controller="baseline", level=0.5, speed=0.0)
    np.testing.assert_allclose(rows["min_distance"], run.distance.min(axis=0), atol=1e-12)


def test_the_guarantee_columns(result):
    main = result.runs["part"] == MAIN
    quiet = main & (result.runs["level"] == 0.0)
    assert np.all(result.runs["energy_balance_error"][quiet] < 1e-12)
    assert np.all(np.isnan(result.runs["energy_balance_error"][main & ~quiet]))
    assert np.all(result.runs["bound_ratio"][main] <= 1.0 + 1e-9)
    assert np.all(result.runs["static_bound_ratio"][main] >= result.runs["bound_ratio"][main])
    assert np.all(np.isnan(result.runs["bound_ratio"][~main]))  # not measured there
    share = result.runs["injecting_share"][main]
    assert np.all((share >= 0) & (share <= 1))


def _with(result, change):
    """``result`` with some rows of the run table changed: ``change(columns)``."""
    columns = {name: np.array(result.runs[name], copy=True) for name in result.runs.names}
    change(columns)
    return result._replace(runs=RunTable(columns))


def _verdict(section, key):
    return next(c for c in section.claims if c.key == key).verdict


def test_the_claims_read_the_right_columns_in_the_right_direction(result):
    runs = result.runs
    ours = runs["controller"] == "obstacle_aware"
    base = runs["controller"] == "baseline"
    noisy = runs["level"] == 0.5
    key = "moving.fewer_collisions.obstacle_aware.baseline"

    def good(c):
        c["collided"][ours & noisy] = False
        c["collided"][base & noisy] = True

    def bad(c):
        c["collided"][ours & noisy] = True
        c["collided"][base & noisy] = False

    assert _verdict(moving_claims(_with(result, good)), key) is Verdict.HOLDS
    assert _verdict(moving_claims(_with(result, bad)), key) is Verdict.FAILS

    def loose_bound(c):
        c["bound_ratio"][np.flatnonzero(runs["part"] == MAIN)[0]] = 1.01

    assert _verdict(moving_claims(result), "moving.desired_speed_bound") is Verdict.HOLDS
    assert _verdict(moving_claims(_with(result, loose_bound)), "moving.desired_speed_bound") is (
        Verdict.FAILS
    )

    def broken_balance(c):
        c["energy_balance_error"][np.flatnonzero(runs["level"] == 0.0)[3]] = 1e-6

    assert _verdict(moving_claims(result), "moving.energy_balance") is Verdict.HOLDS
    assert _verdict(moving_claims(_with(result, broken_balance)), "moving.energy_balance") is (
        Verdict.FAILS
    )

    def no_collisions(c):
        c["collided"][:] = False

    clean = moving_claims(_with(result, no_collisions))
    # 12 runs without a collision cannot show a rate below 1 %: inconclusive, not holds
    assert _verdict(clean, "moving.no_noise.obstacle_aware") is Verdict.INCONCLUSIVE
    assert _verdict(clean, key) is Verdict.INCONCLUSIVE

    def gamma_matters(c):
        fast = np.isclose(runs["speed"].astype(float), 1.5) & noisy & ours
        c["collided"][fast & (runs["part"] == GAMMA)] = True
        c["collided"][fast & (runs["part"] == MAIN)] = False

    assert _verdict(moving_claims(_with(result, gamma_matters)), "moving.gamma_critical") is (
        Verdict.HOLDS
    )


def test_the_claims_are_a_section_of_their_own(result):
    section = moving_claims(result)
    assert section.origin == BEYOND and section.key == "moving_obstacles"
    keys = [c.key for c in section.claims]
    assert len(keys) == len(set(keys)) == 12
    for claim in section.claims:
        assert "STUDY" not in claim.quote + claim.criterion + claim.measured
        assert claim.verdict in tuple(Verdict)


def test_the_study_report(result, tmp_path):
    study = study_report(result, tmp_path)
    assert study.data == tmp_path / "data" / "moving_obstacles.csv"
    header = study.data.read_text().splitlines()[0].split(",")
    assert header == list(RUN_COLUMNS)
    assert len(study.data.read_text().splitlines()) == len(result.runs) + 1
    names = {p.name for p in study.figures}
    for stem in ("collisions", "trajectories", "guarantees", "gamma_r0"):
        assert {f"moving_obstacles_{stem}.png", f"moving_obstacles_{stem}.svg"} <= names
    text = "\n".join(study.section.lines)
    assert "### Collisions, velocity noise 0.5 m/s" in text
    assert "Gamma_crit 1.5 (activation 0.5 m)" in text
    base = Report("scenes", ["x"], [], [], [], [], [], {"command": "c"})
    report = add_to_report(base._replace(claims=[study.claims]), study, alone=True)
    assert report.title == "Moving obstacles (beyond the paper)"
    path = write_report(report, tmp_path)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["claim_sections"]["moving_obstacles"]["origin"] == BEYOND
    assert summary["moving_obstacles"]["epochs"] == EPOCHS
    assert "## Beyond the paper: moving obstacles" in path.read_text()


def test_reproduce_runs_the_study_by_default_and_alone(monkeypatch, tmp_path):
    calls = []
    monkeypatch.setattr(cli, "_run_scenes", lambda scenes, args, robot, **kw: calls.append(
        ([s.name for s in scenes], robot, kw["moving"])) or 0)  # fmt: skip
    assert cli.main(["reproduce", "--out", str(tmp_path / "a")]) == 0
    assert cli.main(["reproduce", "--only", "moving_obstacles", "--out", str(tmp_path)]) == 0
    assert cli.main(["reproduce", "--only", "qualitative", "--out", str(tmp_path)]) == 0
    assert calls[0][2] is True and len(calls[0][0]) == 5
    assert calls[1] == ([], None, True)
    assert calls[2] == (["qualitative"], None, False)


def test_reproduce_only_moving_obstacles_writes_its_outputs(tmp_path, capsys):
    out = tmp_path / "results"
    argv = ["reproduce", "--only", "moving_obstacles", "--epochs", "3", "--out", str(out)]
    assert cli.main(argv) == 0
    report = (out / "report.md").read_text()
    assert report.startswith("# passive-avoid: Moving obstacles (beyond the paper)")
    assert "## Beyond the paper: moving obstacles" in report
    assert "The paper's claims" not in report
    assert "## Moving obstacles (beyond the paper)" in report
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["claim_sections"]) == ["moving_obstacles"]
    rows = (out / "data" / "moving_obstacles.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 * (7 * 2 * 2 + 2 * 7 + 2 * 7)
    assert "12 claims" in capsys.readouterr().out
