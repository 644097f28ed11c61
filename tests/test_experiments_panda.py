"""The paper's robot experiment (``passive_avoid.experiments.panda``) in MuJoCo."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from passive_avoid.exceptions import InvalidParameterError
from passive_avoid.experiments.cli import main
from passive_avoid.experiments.panda.experiment import run_experiment
from passive_avoid.experiments.panda.push import Push, TrialDraw, draw_trials
from passive_avoid.experiments.panda.report import markdown_table
from passive_avoid.experiments.panda.trial import (
    build_model,
    make_controller,
    run_trial,
    start_configuration,
)
from passive_avoid.experiments.scenes import PANDA_SCENE, builtin_scene_path, load_scene
from passive_avoid.experiments.workers import worker_pool
from passive_avoid.robots import panda
from passive_avoid.robots.panda._deps import require_mujoco


@pytest.fixture(scope="module")
def scene():
    return load_scene(PANDA_SCENE)


@pytest.fixture(scope="module")
def arm(scene):
    return panda.PandaArm(build_model(scene))


@pytest.fixture(scope="module")
def q_start(arm, scene):
    return start_configuration(arm, scene, np.asarray(scene.start.position))


@pytest.fixture(scope="module")
def pushed_trials(arm, scene, q_start):
    """One seeded pushed trial per controller (same draw for both)."""
    draw = draw_trials(scene, 1, seed=0)[0]
    q0 = start_configuration(arm, scene, draw.start)
    return {
        name: run_trial(
            scene,
            arm,
            make_controller(scene, scene.condition(name)),
            scene.condition(name),
            draw,
            q0,
        )
        for name in ("obstacle-aware", "velocity-preserving")
    }


def _short_scene_file(tmp_path: Path, duration: float = 2.5) -> Path:
    text = builtin_scene_path(PANDA_SCENE).read_text(encoding="utf-8")
    text = text.replace("duration = 6.0", f"duration = {duration}")
    path = tmp_path / "short.toml"
    path.write_text(text, encoding="utf-8")
    return path


# -- controller in the loop: physical checks ----------------------------------------------
def _undisturbed(arm, scene, q_start):
    draw = TrialDraw(0, np.asarray(scene.start.position), Push(1.45, 0.15, 0.0, 0, 0))
    undisturbed = scene.condition("undisturbed")
    return run_trial(scene, arm, make_controller(scene, undisturbed), undisturbed, draw, q_start)


def test_undisturbed_reaches_the_attractor_and_never_enters_the_margin(arm, scene, q_start):
    result = _undisturbed(arm, scene, q_start)
    m = result.metrics
    assert m.final_error < scene.metrics.reach_tolerance
    assert m.time_to_reach < scene.experiment.duration - 0.5
    margin = scene.build_obstacles()[0].margin
    assert np.all(result.log.box_distance > margin)  # the modulated path clears the margin
    assert not m.collided and m.saturated_fraction == 0.0
    assert not result.pushed and not np.any(result.log.push_force)
    # the TCP tracks the modulated field: never much faster than the fastest desired
    # velocity (passivity: the damping only removes energy relative to f), at rest at the end
    speed = np.linalg.norm(result.log.velocity, axis=1)
    desired = np.linalg.norm(result.log.desired_velocity, axis=1)
    assert speed.max() < 1.1 * desired.max() and speed[-1] < 0.01


def test_push_delivers_its_impulse_and_moves_the_arm_toward_the_cube(pushed_trials, scene):
    cube = scene.build_obstacles(without_margin=True)[0].center
    for result in pushed_trials.values():
        assert result.pushed
        log, push = result.log, result.draw.push
        impulse = np.linalg.norm(log.push_force, axis=1).sum() * scene.timestep
        assert impulse == pytest.approx(push.magnitude * push.duration, rel=0.02)
        # during the push the TCP velocity gains a component toward the cube centre
        window = np.flatnonzero(np.any(log.push_force != 0, axis=1))
        toward = cube - log.position[window[0]]
        toward /= np.linalg.norm(toward)
        gained = (log.velocity[window[-1]] - log.velocity[window[0]]) @ toward
        assert gained > 0.05  # m/s
        # and the closest approach follows the push
        assert result.metrics.closest_time > push.start
        assert result.metrics.final_error < scene.metrics.reach_tolerance


def test_energy_balance_of_a_pushed_trial(arm, scene, pushed_trials):
    """The arm's kinetic energy changes by the work of the applied torques net of gravity
    (``dT/dt = qdot^T (tau - g)``: the Coriolis terms do no work) and of the push; no other
    force acts (no joint friction, no contact for the obstacle-aware controller)."""
    mujoco = require_mujoco()
    model, data = arm.model, arm.data
    assert not np.any(model.dof_damping) and not np.any(model.dof_frictionloss)
    condition = scene.condition("obstacle-aware")
    controller = make_controller(scene, condition)
    draw = pushed_trials["obstacle-aware"].draw
    arm.reset(start_configuration(arm, scene, draw.start))
    direction = pushed_trials["obstacle-aware"].push_direction
    dt, energy, work, exchanged = scene.timestep, [], 0.0, 0.0
    qfrc = np.zeros(model.nv)
    for _ in range(round(1.8 / dt)):
        arm.forward()
        qdot, mass = arm.qdot, arm.mass_matrix()
        energy.append(0.5 * qdot @ mass @ qdot)
        command = controller.command(arm)
        applied = arm.apply_torque(command.torque)
        push = draw.push
        force = push.magnitude * direction if push.start <= arm.time < push.end else np.zeros(3)
        arm.apply_push(force)
        qfrc[:] = 0.0
        mujoco.mj_applyFT(
            model, data, force, np.zeros(3), data.xipos[arm.hand_id], arm.hand_id, qfrc
        )
        generalized = applied - arm.gravity() + qfrc[arm.dof_index]
        arm.integrate()
        assert data.ncon == 0 or not any(
            arm.contacts_with(g) for g in range(model.ngeom) if g not in arm.robot_geoms
        )
        middle = 0.5 * (qdot + arm.qdot)  # the work over the step of a constant force
        power = middle @ generalized
        work += power * dt
        exchanged += abs(power) * dt
    arm.forward()
    change = 0.5 * arm.qdot @ arm.mass_matrix() @ arm.qdot - energy[0]
    assert exchanged > 0.5  # J: the push and the controller exchange energy with the arm
    assert change == pytest.approx(work, abs=0.005 * exchanged)  # measured: 0.03 %


# -- calibration checks: the values the scene's free parameters were chosen to produce ---
def test_calibration_undisturbed_distance_is_the_papers(arm, scene, q_start):
    """Calibration check, not a result: the cube's height was chosen once so that the
    undisturbed path passes 167 mm from it (the paper: 167 +- 9 mm)."""
    assert 0.158 < _undisturbed(arm, scene, q_start).metrics.closest_distance < 0.176


def test_calibration_push_brings_the_baseline_within_a_few_cm(pushed_trials):
    """Calibration check, not a result: the push magnitude was chosen once so that the
    velocity-preserving controller comes within about 2 cm of the cube (the paper:
    18 +- 21 mm). What the obstacle-aware controller then does is the experiment's result
    (the claims and their sensitivity to the push magnitude are in the report)."""
    assert pushed_trials["velocity-preserving"].metrics.closest_distance < 0.04


def test_push_direction_points_at_the_cube_within_the_jitter(pushed_trials, scene):
    result = pushed_trials["obstacle-aware"]
    k = int(np.flatnonzero(np.any(result.log.push_force != 0, axis=1))[0])
    toward = scene.build_obstacles()[0].center - result.log.position[k]
    toward /= np.linalg.norm(toward)
    angle = np.degrees(np.arccos(np.clip(toward @ result.push_direction, -1, 1)))
    assert angle <= scene.push.direction_jitter + 1e-6
    assert np.isclose(np.linalg.norm(result.push_direction), 1.0)


def test_draws_are_seeded_and_within_the_randomisation(scene):
    a = draw_trials(scene, 12, seed=5)
    b = draw_trials(scene, 3, seed=5)
    for x, y in zip(a, b, strict=False):
        np.testing.assert_array_equal(x.start, y.start)
        assert x.push == y.push
    magnitudes = np.array([d.push.magnitude for d in a])
    times = np.array([d.push.time for d in a])
    assert np.all(np.abs(magnitudes / scene.push.magnitude - 1) <= scene.push.magnitude_jitter)
    assert np.all(np.abs(times - scene.push.time) <= scene.push.time_jitter)
    assert len(set(magnitudes.tolist())) == 12
    assert draw_trials(scene, 1, seed=6)[0].push != a[0].push


# -- experiment, report, CLI ---------------------------------------------------------------
def test_run_experiment_writes_table_record_and_figures(tmp_path):
    scene = load_scene(_short_scene_file(tmp_path))
    lines = []
    results = run_experiment(2, 3, tmp_path / "out", lines.append, scene=scene)
    assert len(lines) >= 6 and "trial  2/2" in lines[5]
    assert [s.condition for s in results.summaries] == [
        "obstacle-aware",
        "velocity-preserving",
        "undisturbed",
        "whole-arm",
    ]
    assert all(s.trials == 2 for s in results.summaries)
    assert results.timing.real_time_factor > 1.0
    for kind in ("table_md", "table_txt", "json", "trajectories", "distance_force"):
        assert results.files[kind].stat().st_size > 0
    record = json.loads(results.files["json"].read_text(encoding="utf-8"))
    assert record["seed"] == 3 and record["trials_per_condition"] == 2
    assert record["passive_avoid_version"] == results.version
    assert record["scene"]["push"]["magnitude"] == 32.0
    assert len(record["trials"]) == 8 and "applied_direction" in record["trials"][0]["push"]
    table = markdown_table(results)
    for paper_value in (
        "105 ± 21",
        "18 ± 21",
        "167 ± 9",
        "4.12 ± 0.25",
        "3.58 ± 0.24",
        "2.86 ± 0.37",
    ):
        assert paper_value in table
    lines = table.splitlines()
    assert sum(line.startswith("|---") for line in lines) == 1 and "Collisions" in table
    assert lines[0].count("|") == 6  # label column + the paper's three columns + whole-arm


def test_worker_processes_give_the_trials_of_one_process(tmp_path):
    scene = load_scene(_short_scene_file(tmp_path, 2.0))
    serial = run_experiment(2, 3, None, None, scene=scene)
    lines = []
    with worker_pool(2) as pool:  # a pool shared by calls, as reproduce does
        shared = run_experiment(2, 3, None, lines.append, scene=scene, workers=pool)
    own = run_experiment(2, 3, None, None, scene=scene, workers=2)
    order = [(t.condition, t.draw.index) for t in serial.trials]
    for other in (shared, own):
        assert [(t.condition, t.draw.index) for t in other.trials] == order
        for a, b in zip(serial.trials, other.trials, strict=True):
            np.testing.assert_equal(tuple(a.metrics), tuple(b.metrics))  # NaN == NaN
            np.testing.assert_array_equal(a.log.position, b.log.position)
        assert [s.condition for s in other.summaries] == [s.condition for s in serial.summaries]
    assert len(lines) == len(order) and "trial  2/2" in lines[1]
    for bad in (0, -1, 1.5, True):
        with pytest.raises(InvalidParameterError, match="workers"):
            run_experiment(1, 0, None, None, scene=scene, workers=bad)


def test_cli_runs_and_returns_zero(tmp_path, capsys):
    out = tmp_path / "cli"
    scene = str(_short_scene_file(tmp_path, 2.0))
    assert main(["panda", "--trials", "1", "--out", str(out), "--quiet", "--scene", scene]) == 0
    printed = capsys.readouterr().out
    assert "Closest distance [mm], paper" in printed and "105 ± 21" in printed
    assert (out / "panda_results.json").is_file()
    assert main(["panda", "--video", "movie.gif", "--out", str(tmp_path)]) == 2
    assert "--video: expected a .mp4 path" in capsys.readouterr().err


def test_run_of_a_panda_scene_of_ones_own_has_no_paper_claims(tmp_path, capsys):
    text = _short_scene_file(tmp_path, 2.0).read_text(encoding="utf-8")
    text = text.replace('name = "panda"', 'name = "my_arm"').replace("trials = 10", "trials = 1")
    path = tmp_path / "my_arm.toml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "res"
    assert main(["run", str(path), "--out", str(out)]) == 0
    report = (out / "report.md").read_text(encoding="utf-8")
    assert report.startswith("# passive-avoid: Franka Panda pushed toward a cube\n")
    assert "## The paper's claims" not in report and "## Sensitivity" not in report
    assert "## Franka Panda in MuJoCo" in report and "(a scene of your own" in report
    assert (out / "panda" / "panda_trajectories.svg").is_file()
    assert "claims" not in capsys.readouterr().out


def test_missing_simulator_gives_the_install_command(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    assert not panda.simulation_available()
    with pytest.raises(panda.MissingSimulatorError, match=r'pip install "passive-avoid\[sim\]"'):
        require_mujoco()
    assert main(["panda", "--out", "unused"]) == 2
    assert "passive-avoid[sim]" in capsys.readouterr().err
