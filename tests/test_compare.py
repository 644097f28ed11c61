"""``passive-avoid compare`` (experiments/compare)."""

import json

import numpy as np
import pytest

from passive_avoid.experiments.cli import main
from passive_avoid.experiments.compare import CONTROLLERS, build, run_compare, run_scene
from passive_avoid.experiments.point_mass.runner import run_scene as run_paper_scene
from passive_avoid.experiments.scenes import load_scene

pytest.importorskip("qpsolvers")


def test_the_paper_controllers_give_the_numbers_of_reproduce():
    scene = load_scene("qualitative")
    ours = run_scene(scene, 1, 0, names=("velocity_preserving", "obstacle_aware"))
    paper = run_paper_scene(scene)
    for name, label in (("velocity_preserving", "baseline"), ("obstacle_aware", "obstacle_aware")):
        mask = paper.runs.where(controller=label, condition="disturbed")
        expected = np.asarray(paper.runs["min_distance"][mask], dtype=float)
        np.testing.assert_allclose(ours.runs[name]["min_distance"], expected, atol=1e-12)


def test_every_controller_runs_and_is_metered():
    scene = load_scene("qualitative")
    result = run_scene(scene, 1, 0)
    assert {r.controller for r in result.rows} == set(CONTROLLERS)
    rows = {(r.controller, r.level): r for r in result.rows}
    for name in CONTROLLERS:
        row = rows[(name, 0.0)]
        assert row.energy > 0 and row.control_us > 0 and row.max_force > 0
        assert np.isfinite(row.tracking_error)
    # the filter changes the force only near the obstacles and reports its own energy
    assert rows[("cbf", 0.0)].min_distance > 0 > rows[("velocity_preserving", 0.0)].min_distance
    assert rows[("velocity_preserving", 0.0)].filter_energy == 0.0


def test_the_tank_controller_of_the_comparison_is_built_by_its_rules():
    scene = load_scene("velocity_noise")
    tank = build("energy_tank", scene, scene.build_obstacles()).controller
    assert tank.stiffness_radius == pytest.approx(1.0)  # max_speed / gain
    np.testing.assert_allclose(tank.stiffness, 400.0 * np.eye(2))  # s_f^2 / (4 m)
    assert tank.initial_level == tank.upper == pytest.approx(1.0)  # m v_max^2


def test_outputs(tmp_path, monkeypatch):
    import passive_avoid.robots.panda as panda

    monkeypatch.setattr(panda, "simulation_available", lambda: False)
    report = run_compare(tmp_path, epochs=2, seed=1, command="test")
    text = report.read_text()
    for heading in ("## qualitative", "## velocity_noise", "## position_noise", "## panda push",
                    "under our formula and under the authors'"):  # fmt: skip
        assert heading in text
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["seed"] == 1 and summary["epochs"] == 2
    assert len(summary["scenes"]["velocity_noise"]) == 11 * len(CONTROLLERS)
    assert (tmp_path / "figures" / "collision_rate.png").stat().st_size > 0
    lines = (tmp_path / "data" / "position_noise.csv").read_text().splitlines()
    assert len(lines) == 1 + 11 * 2 * len(CONTROLLERS)


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["compare", "--epochs", "0"], "--epochs: must be >= 1, got 0"),
        (["compare", "--seed", "x"], "--seed: expected an integer"),
    ],
)
def test_bad_arguments_are_one_line_with_status_2(argv, fragment, capsys, tmp_path):
    try:
        status = main([*argv, "--out", str(tmp_path / "out")])
    except SystemExit as stop:
        status = stop.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert fragment in err and err.count("\n") == 0
