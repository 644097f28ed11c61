"""Point-mass experiments: batched runs, orbit metrics, sensitivity, the CLI end to end,
and the report of a user's own scene in any dimension."""

import csv
import json

import numpy as np
import pytest

from passive_avoid.experiments import run_scene
from passive_avoid.experiments.cli import main
from passive_avoid.experiments.point_mass.metrics import error_metrics, orbit_metrics
from passive_avoid.experiments.point_mass.report import CSV_COLUMNS, changed_keys
from passive_avoid.experiments.point_mass.sensitivity import run_sensitivity, variants
from passive_avoid.experiments.scenes import load_scene, with_values

PNG = b"\x89PNG\r\n\x1a\n"


def test_noise_sweep_is_batched_and_seeded():
    scene = load_scene("velocity_noise")
    a = run_scene(scene, epochs=3, seed=5)
    b = run_scene(scene, epochs=3, seed=5)
    assert len(a.runs) == 2 * 11 * 3
    for name in a.runs.names:
        np.testing.assert_array_equal(a.runs[name], b.runs[name])
    c = run_scene(scene, epochs=3, seed=6)
    assert not np.array_equal(a.runs["min_distance"], c.runs["min_distance"])
    # zero noise: every epoch is identical and equals the deterministic run
    zero = a.runs.where(controller="obstacle_aware", level=0.0)
    assert np.ptp(a.runs["min_distance"][zero]) == 0.0
    assert a.runs["min_distance"][zero][0] == pytest.approx(0.1966, abs=1e-3)


def test_gain_sweep_behaviours():
    result = run_scene(load_scene("discrete_time_1"))
    behaviour = {(r.integrator, r.factor): r for r in result.gains}
    assert behaviour[("euler", 1.0)].behaviour.startswith("deadbeat")
    assert behaviour[("euler", 2.0)].behaviour == "oscillates without decaying"
    assert behaviour[("euler", 2.5)].behaviour == "diverges"
    # the initial velocity error (0, -1) is across f = (1, 0), where the damping is
    # s_c = k m/dt: the error is exactly (1 - k)^t, so its per-step factor is |1 - k| and
    # it flips sign when 1 - k < 0
    for factor in (0.5, 2.0, 2.1, 2.5):
        run = behaviour[("euler", factor)]
        assert run.error_growth == pytest.approx(abs(1 - factor), rel=1e-6)
        assert run.error_alternation == (1.0 if factor > 1 else 0.0)
    k2 = next(r for r in result.gains if r.integrator == "trapezoid" and r.factor == 2.0)
    assert k2.final_error == pytest.approx(1.0) and k2.final_apparent_error < 1e-12


def _circle(steps: int, turn: float, radius=lambda t: 1.0) -> np.ndarray:
    t = np.arange(steps + 1)
    r = np.array([radius(k) for k in t])
    return np.stack([r * np.cos(turn * t), r * np.sin(turn * t)], -1)


def test_orbit_metrics_tell_cycles_from_spirals_and_rest():
    attractor = np.zeros(2)
    periodic = orbit_metrics(_circle(100, 2 * np.pi / 6), attractor)
    assert periodic.period == 6 and periodic.closure < 1e-9 and periodic.settle_step == -1
    # a closed orbit sampled at an irrational rotation has no period but is closed ...
    quasi = orbit_metrics(_circle(200, 2 * np.pi / (30 + np.sqrt(2) / 7)), attractor)
    assert quasi.period == 0 and quasi.closure < 0.02
    # ... unless it is sampled so coarsely that its chords leave it (1 - cos 18 deg = 5 %)
    coarse = orbit_metrics(_circle(100, 2 * np.pi / (10 + np.sqrt(2) / 7)), attractor)
    assert 0.02 < coarse.closure < 0.1
    spiral = orbit_metrics(_circle(100, 0.6, lambda k: 0.97**k), attractor)
    assert spiral.closure > 0.1
    at_rest = orbit_metrics(np.zeros((101, 2)), attractor)
    assert at_rest.settle_step == 0 and at_rest.period == 0 and at_rest.tail_distance == (0, 0)
    arrives = orbit_metrics(np.linspace([1.0, 0.0], [0.0, 0.0], 101), attractor)
    assert arrives.settle_step == 96  # within 0.05 m from x = 0.04
    diverged = orbit_metrics(np.array([[0.0, 0.0], [np.inf, 0.0]] * 10), attractor)
    assert not diverged.bounded and diverged.spread == np.inf


def test_error_metrics():
    flipping = np.array([[(-1.0) ** t * 1.1**t, 0.0] for t in range(11)])
    growth, alternation = error_metrics(flipping)
    assert growth == pytest.approx(1.1) and alternation == 1.0
    assert error_metrics(np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])).growth == 0.0
    assert error_metrics(np.array([[1.0, 0.0], [np.inf, 0.0]])).growth == np.inf


def test_discrete_time_two_orbits():
    gains = {(r.integrator, r.factor): r for r in run_scene(load_scene("discrete_time_2")).gains}
    assert gains[("euler", 0.5)].orbit_closure < 0.02  # a limit cycle
    assert gains[("euler", 2.0)].orbit_period > 0  # a periodic orbit around the attractor
    assert gains[("euler", 2.3)].orbit_closure > 0.1  # bounded, irregular
    assert gains[("trapezoid", 2.0)].settle_step >= 0  # converges with the trapezoid rule
    assert not gains[("trapezoid", 2.3)].bounded


def test_sensitivity_variants_and_readings():
    assert [v[0] for v in variants(load_scene("velocity_noise"))] == [
        "noise order",
        "box distance",
        "integration",
    ]
    assert [v[0] for v in variants(load_scene("position_noise"))] == [
        "box distance",
        "integration",
    ]
    # the discrete-time scenes re-read their own trapezoid runs: no re-run
    result = run_scene(load_scene("discrete_time_2"))
    (choice,) = run_sensitivity(result, epochs=2, seed=0)
    assert choice.name == "integration" and choice.readings[0].size == "same runs"
    verdicts = {c.key: c.verdict for c in choice.readings[0].claims}
    assert verdicts["discrete_time_2.critical_converges"] == "holds"
    mine = with_values(load_scene("velocity_noise"), {"name": "mine"})
    assert run_sensitivity(run_scene(mine, epochs=2), epochs=2, seed=0) == []


def test_changed_keys_tell_built_in_scenes_from_copies():
    assert changed_keys(load_scene("velocity_noise")) == []
    copy = with_values(load_scene("velocity_noise"), {"plant.dt": 0.01})
    assert changed_keys(copy) == ["plant.dt"]
    assert changed_keys(with_values(copy, {"name": "mine"})) is None


def test_cli_reproduce_end_to_end(tmp_path, capsys):
    out = tmp_path / "out"
    argv = ["reproduce", "--epochs", "10", "--only", "velocity_noise", "--out", str(out)]
    assert main(argv) == 0
    report = (out / "report.md").read_text()
    assert report.startswith("# passive-avoid: reproduction of Huber et al., RA-L 2024")
    assert "10 epochs per noise level (the paper's protocol)" in report
    assert "Velocity noise" in report and "figures/velocity_noise.png" in report
    for name in (
        "velocity_noise",
        "velocity_noise_passivity_region",
        "velocity_noise_damping_basis",
    ):
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == PNG and png.stat().st_size > 10_000
        assert (out / "figures" / f"{name}.svg").stat().st_size > 1000
    with open(out / "data" / "velocity_noise.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == CSV_COLUMNS["noise_sweep"] and len(rows) == 2 * 11 * 10
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 0 and summary["epochs"] == 10 and summary["version"]
    assert summary["scenes"]["velocity_noise"]["parameters"]["plant"]["dt"] == 0.02
    paper = summary["claim_sections"]["paper"]
    claims = paper["claims"]
    assert len(claims) == 6
    assert {c["verdict"] for c in claims} <= {"holds", "fails", "inconclusive"}
    counts = paper["counts"]
    assert sum(counts.values()) == 6
    assert counts == {v: sum(c["verdict"] == v for c in claims) for v in counts}
    at_05 = next(c for c in claims if c["key"] == "velocity_noise.baseline_below_zero_at_0.5")
    assert at_05["ci_low"] <= at_05["estimate"] <= at_05["ci_high"] and at_05["threshold"] == 0
    line = (
        f"**{counts['holds']} hold, {counts['fails']} fail, "
        f"{counts['inconclusive']} inconclusive** (of 6)"
    )
    assert line in report
    # the sensitivity tables: every choice that applies to the scene, with its readings
    assert "## Sensitivity: the choices that decide verdicts" in report
    for heading in ("### Noise order", "### Box distance", "### Integration"):
        assert heading in report
    labels = {c["name"] for c in summary["sensitivity"]["choices"]}
    assert labels == {"noise order", "box distance", "integration"}
    printed = capsys.readouterr().out
    assert (
        f"6 claims, {counts['holds']} hold, {counts['fails']} fail, "
        f"{counts['inconclusive']} inconclusive" in printed
    )
    assert "compile" not in printed


def test_cli_run_a_user_scene(tmp_path, capsys):
    text = load_scene("qualitative").to_toml().replace('name = "qualitative"', 'name = "mine"')
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "res")]) == 0
    with open(tmp_path / "res" / "data" / "mine.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == CSV_COLUMNS["disturbance"]
    figures = tmp_path / "res" / "figures"
    assert not (figures / "qualitative.png").exists() and (figures / "mine.png").exists()
    assert (figures / "mine_passivity_region.png").exists()
    assert (figures / "mine_damping_basis.png").exists()
    assert not (figures / "passivity_region.png").exists()  # no built-in analysis figures
    report = (tmp_path / "res" / "report.md").read_text()
    assert report.startswith("# passive-avoid: Qualitative disturbance rejection\n")
    assert "reproduction of Huber" not in report and "authors' scripts define" not in report
    assert "## The paper's claims" not in report and "inconclusive" not in report
    assert "a scene of your own" in report and "Position-noise start point" not in report
    assert "claims" not in capsys.readouterr().out


SCENE_3D = """
name = "three_d"
title = "A 3-D scene of my own"
dimension = 3

[plant]
dt = 0.02
steps = 120

[dynamics]
type = "linear"
attractor = [2.0, 0.0, 0.3]
max_speed = 1.0

[[obstacles]]
type = "cuboid"
center = [0.0, 0.0, 0.0]
axes_lengths = [0.6, 0.6, 0.6]
margin = 0.1

[[obstacles]]
type = "ellipsoid"
center = [1.0, 0.6, 0.4]
semi_axes = [0.4, 0.3, 0.3]

[controllers.baseline]
type = "velocity_preserving"
s_follow = 40.0
s_compliant = 5.0

[controllers.obstacle_aware]
type = "obstacle_aware"
s_obstacle = 50.0
s_follow = 40.0
s_compliant = 5.0

[start]
positions = [[-1.5, 0.1, 0.1]]

[experiment]
kind = "noise_sweep"
noise = "velocity"
levels = [0.0, 0.5]
"""


def test_cli_run_a_three_dimensional_scene(tmp_path, capsys):
    path = tmp_path / "three_d.toml"
    path.write_text(SCENE_3D)
    out = tmp_path / "res"
    assert main(["run", str(path), "--epochs", "3", "--out", str(out)]) == 0
    for name in ("three_d", "three_d_passivity_region", "three_d_damping_basis"):
        assert (out / "figures" / f"{name}.png").read_bytes()[:8] == PNG
        assert (out / "figures" / f"{name}.svg").is_file()
    report = (out / "report.md").read_text()
    assert report.startswith("# passive-avoid: A 3-D scene of my own\n")
    assert "figures/three_d.png" in report and "| 0.5 |" in report
    assert "0 of 0" not in report and "The paper's claims" not in report
    assert "Noise order" in report  # a reading that applies to this scene's velocity noise
    assert "Position-noise start point" not in report
    summary = json.loads((out / "summary.json").read_text())
    assert summary["claim_sections"] == {} and summary["scenes"]["three_d"]["dimension"] == 3


def test_cli_run_a_modified_built_in_scene_labels_its_claims(tmp_path):
    scene = with_values(load_scene("discrete_time_2"), {"plant.steps": 120})
    path = tmp_path / "dt2.toml"
    path.write_text(scene.to_toml())
    assert main(["run", str(path), "--out", str(tmp_path / "res")]) == 0
    report = (tmp_path / "res" / "report.md").read_text()
    assert "a modified copy of the built-in scene 'discrete_time_2' (changed: plant.steps)" in (
        report
    )
    assert "## The paper's claims" in report and "### Integration" in report


def test_cli_check_gains(capsys):
    # the paper's printed dt = 0.2 s for the velocity-noise gains violates the bound
    assert main(["check-gains", "--mass", "1", "--dt", "0.2", "--s-obstacle", "50"]) == 1
    assert "UNSTABLE" in capsys.readouterr().out
    assert main(["check-gains", "--mass", "2", "--dt", "0.01", "--s-obstacle", "400"]) == 0
    out = capsys.readouterr().out
    assert "bound 2 min eig(M) / dt = 400" in out and "s_follow = 200" in out


def test_cli_reports_bad_scene_files(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text('name = "x"\n')
    assert main(["run", str(path)]) == 2
    assert "bad.toml" in capsys.readouterr().err


def test_a_study_beyond_the_paper_adds_its_own_claims_and_sections(tmp_path):
    from passive_avoid.experiments.point_mass.report import build_report
    from passive_avoid.experiments.reporting.report import Section, write_report
    from passive_avoid.experiments.reporting.verdicts import BEYOND, Claim, ClaimSection, Verdict

    claim = Claim("moving.keeps_distance", "moving obstacle", "this study", "It keeps away.",
                  "distance above 0", "+0.1 m", Verdict.FAILS)  # fmt: skip
    study = ClaimSection("moving", "Moving obstacles", BEYOND, (claim,), "A study of ours.")
    result = run_scene(load_scene("discrete_time_2"))
    report = build_report([result], command="", seed=0, epochs=1, elapsed=0.0, figures={},
                          beyond=[study], extra_sections=[Section("Moving runs", ["| t |"])],
                          reproduction=True)  # fmt: skip
    text = write_report(report, tmp_path).read_text()
    paper, _, beyond = text.partition("## Beyond the paper: Moving obstacles")
    assert "(of 4)" in paper and "It keeps away" not in paper
    assert "A study of ours." in beyond and "**0 hold, 1 fail, 0 inconclusive** (of 1)" in beyond
    assert "## Moving runs" in beyond
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["claim_sections"]["moving"]["counts"]["fails"] == 1
    assert summary["claim_sections"]["paper"]["counts"]["fails"] == 2
