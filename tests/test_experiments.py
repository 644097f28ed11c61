"""Experiments: statistics, batched runs, claims, CLI end to end."""

import csv
import json

import numpy as np
import pytest

from passive_avoid.experiments import bootstrap_mean_ci, run_scene, summarize, wilson_interval
from passive_avoid.experiments.cli import main
from passive_avoid.experiments.reporting.report import CSV_COLUMNS
from passive_avoid.experiments.scenes import load_scene


def test_wilson_interval_matches_the_closed_form():
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)


def test_bootstrap_ci_of_the_mean():
    assert bootstrap_mean_ci([2.0, 2.0, 2.0]) == (2.0, 2.0)
    data = np.random.default_rng(3).normal(1.0, 2.0, 400)
    low, high = bootstrap_mean_ci(data, seed=1)
    half = 1.96 * data.std(ddof=1) / np.sqrt(data.size)
    assert low == pytest.approx(data.mean() - half, abs=0.1 * half)
    assert high == pytest.approx(data.mean() + half, abs=0.1 * half)
    assert bootstrap_mean_ci(data, seed=1) == (low, high)  # seeded
    summary = summarize([1.0, 2.0, 3.0, 4.0])
    assert summary.mean == 2.5 and summary.std == pytest.approx(np.std([1, 2, 3, 4], ddof=1))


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
    behaviour = {(r.integrator, r.factor): r.behaviour for r in result.gains}
    assert behaviour[("euler", 1.0)].startswith("deadbeat")
    assert behaviour[("euler", 2.0)] == "oscillates without decaying"
    assert behaviour[("euler", 2.5)] == "diverges"
    k2 = next(r for r in result.gains if r.integrator == "trapezoid" and r.factor == 2.0)
    assert k2.final_error == pytest.approx(1.0) and k2.final_apparent_error < 1e-12


def test_cli_reproduce_end_to_end(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["reproduce", "--epochs", "2", "--only", "velocity_noise", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    assert "## The paper's claims" in report and "2 epochs" in report
    assert "Velocity noise" in report and "figures/velocity_noise.png" in report
    for name in ("velocity_noise", "passivity_region", "damping_basis"):
        png = out / "figures" / f"{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
        assert (out / "figures" / f"{name}.svg").stat().st_size > 1000
    with open(out / "data" / "velocity_noise.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == CSV_COLUMNS["noise_sweep"]
    assert len(rows) == 2 * 11 * 2
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seed"] == 0 and summary["epochs"] == 2 and summary["version"]
    assert summary["scenes"]["velocity_noise"]["parameters"]["plant"]["dt"] == 0.02
    assert "claims" in capsys.readouterr().out


def test_cli_run_a_user_scene(tmp_path):
    text = load_scene("qualitative").to_toml().replace('name = "qualitative"', 'name = "mine"')
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "res")]) == 0
    with open(tmp_path / "res" / "data" / "mine.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == CSV_COLUMNS["disturbance"]
    assert (tmp_path / "res" / "figures" / "qualitative.png").exists() is False
    assert (tmp_path / "res" / "figures" / "mine.png").exists()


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
