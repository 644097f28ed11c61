"""The Franka Panda experiment in MuJoCo (issue 4): scene, plant, controller, experiment.

Needs the ``[sim]`` extra; nothing here renders (no EGL needed).
"""

from __future__ import annotations

import argparse
import json
import socket
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

from passive_avoid.plants import panda

if not panda.simulation_available():  # pragma: no cover
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

import mujoco

from passive_avoid.plants.panda import cli as panda_cli
from passive_avoid.plants.panda._deps import require_mujoco
from passive_avoid.plants.panda.conditions import condition
from passive_avoid.plants.panda.config import SceneFileError, default_scene_path
from passive_avoid.plants.panda.orientation import (
    orientation_error,
    quaternion_to_matrix,
    rotation_vector,
)


@pytest.fixture(scope="module")
def scene():
    return panda.load_scene()


@pytest.fixture(scope="module")
def arm(scene):
    return panda.PandaArm(scene)


@pytest.fixture(scope="module")
def q_start(arm, scene):
    return panda.start_configuration(arm, scene, np.asarray(scene.task.start))


@pytest.fixture(scope="module")
def pushed_trials(arm, scene, q_start):
    """One seeded pushed trial per controller (same draw for both)."""
    draw = panda.draw_trials(scene, 1, seed=0)[0]
    q0 = panda.start_configuration(arm, scene, draw.start)
    return {
        name: panda.run_trial(
            arm,
            panda.make_controller(scene, condition(name).controller),
            condition(name),
            draw,
            q0,
        )
        for name in ("obstacle-aware", "velocity-preserving")
    }


def _short_scene_file(tmp_path: Path, duration: float = 2.5) -> Path:
    text = default_scene_path().read_text(encoding="utf-8")
    text = text.replace("duration = 6.0", f"duration = {duration}")
    path = tmp_path / "short.toml"
    path.write_text(text, encoding="utf-8")
    return path


# -- scene -------------------------------------------------------------------------------
def test_scene_builds_offline_from_the_local_urdf(monkeypatch, scene):
    def no_network(*args, **kwargs):
        raise OSError("network disabled in this test")

    monkeypatch.setattr(socket, "socket", no_network)
    spec = panda.build_spec(scene)
    meshdir = Path(spec.meshdir)
    assert meshdir.is_dir() and meshdir.is_relative_to(panda.panda_description_dir())
    assert all((meshdir / mesh.file).is_file() for mesh in spec.meshes)
    model = spec.compile()
    assert (model.nq, model.nv, model.nu, model.neq) == (7, 7, 7, 0)
    assert model.opt.timestep == pytest.approx(0.002)
    np.testing.assert_allclose(model.actuator_ctrlrange[:, 1], [87] * 4 + [12] * 3)
    cube = model.geom("cube")
    margin = model.geom("cube_margin")
    np.testing.assert_allclose(cube.size, [0.08] * 3)
    np.testing.assert_allclose(margin.size, [0.2] * 3)
    assert margin.contype == 0 and margin.conaffinity == 0 and margin.rgba[3] < 0.5
    site = model.site("ee_site")
    assert model.body(int(site.bodyid.item())).name == "panda_hand"
    np.testing.assert_allclose(site.pos, [0, 0, 0.1034])
    assert model.body("panda_hand").id > 0  # not fused into panda_link7
    assert float(np.max(model.dof_damping)) == 0.0


def test_start_pose_is_the_papers(arm, scene, q_start):
    arm.reset(q_start)
    np.testing.assert_allclose(arm.ee_position(), scene.task.start, atol=1e-6)
    down = quaternion_to_matrix(scene.task.orientation)
    assert np.linalg.norm(orientation_error(down, arm.ee_rotation())) < 1e-5
    assert arm.cube_contacts() == []


# -- plant -------------------------------------------------------------------------------
@pytest.mark.parametrize("posture", ["start", "ready", "random"])
def test_gravity_compensation_alone_holds_the_arm(arm, scene, q_start, posture):
    rng = np.random.default_rng(7)
    low, high = arm.joint_range.T
    q0 = {
        "start": q_start,
        "ready": np.array(scene.robot.rest_posture),
        "random": low + (high - low) * rng.uniform(0.2, 0.8, 7),
    }[posture]
    arm.reset(q0)
    for _ in range(500):  # 1 s
        arm.forward()
        arm.apply_torque(arm.gravity())
        arm.integrate()
    assert np.max(np.abs(arm.q - q0)) < 1e-6
    arm.reset(q0)
    for _ in range(500):  # without it the arm falls
        arm.forward()
        arm.apply_torque(np.zeros(7))
        arm.integrate()
    assert np.max(np.abs(arm.q - q0)) > 0.05


def test_bias_is_gravity_plus_coriolis(arm, q_start):
    arm.reset(q_start, np.linspace(-1.0, 1.0, 7))
    arm.forward()
    bias, gravity = arm.bias(), arm.gravity()
    arm.reset(q_start)
    arm.forward()
    np.testing.assert_allclose(arm.bias(), gravity, atol=1e-12)
    assert np.max(np.abs(bias - gravity)) > 0.1  # the velocity terms are there


def test_jacobian_matches_finite_differences(arm):
    rng = np.random.default_rng(3)
    low, high = arm.joint_range.T
    eps = 1e-6
    for _ in range(5):
        q = low + (high - low) * rng.uniform(0.1, 0.9, 7)
        arm.reset(q)
        jacobian = arm.jacobian()
        numeric = np.empty((6, 7))
        for i in range(7):
            ends = []
            for sign in (1.0, -1.0):
                shifted = q.copy()
                shifted[i] += sign * eps
                arm.set_configuration(shifted)
                ends.append((arm.ee_position(), arm.ee_rotation()))
            numeric[:3, i] = (ends[0][0] - ends[1][0]) / (2 * eps)
            numeric[3:, i] = rotation_vector(ends[0][1] @ ends[1][1].T) / (2 * eps)
        np.testing.assert_allclose(jacobian, numeric, atol=1e-7)
        arm.reset(q, rng.normal(size=7))
        linear, angular = arm.ee_twist()
        velocity = np.empty(6)
        mujoco.mj_objectVelocity(
            arm.model, arm.data, mujoco.mjtObj.mjOBJ_SITE, arm.site_id, velocity, 0
        )
        np.testing.assert_allclose(np.concatenate([angular, linear]), velocity, atol=1e-12)


def test_push_acts_on_the_hand(arm, q_start):
    arm.reset(q_start)
    z0 = arm.ee_position()[2]
    arm.apply_push([0.0, 0.0, -20.0])
    for _ in range(25):  # 20 N for 50 ms: 1 N s
        arm.forward()
        arm.apply_torque(arm.gravity())
        arm.integrate()
    arm.forward()
    assert arm.ee_twist()[0][2] < -0.05  # the hand moves down
    assert arm.ee_position()[2] < z0 - 1e-3
    arm.apply_push([0.0, 0.0, 0.0])
    assert np.allclose(arm.data.xfrc_applied, 0.0)


def test_orientation_error_is_the_shortest_rotation_vector():
    rng = np.random.default_rng(11)
    for _ in range(50):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.uniform(0.0, np.pi - 1e-6)
        w, xyz = np.cos(angle / 2), np.sin(angle / 2) * axis
        rotation = quaternion_to_matrix(np.concatenate([[w], xyz]))
        np.testing.assert_allclose(rotation_vector(rotation), angle * axis, atol=1e-9)
        np.testing.assert_allclose(orientation_error(rotation, np.eye(3)), angle * axis, atol=1e-9)


# -- controller in the loop --------------------------------------------------------------
def test_undisturbed_reaches_the_attractor_and_never_enters_the_margin(arm, scene, q_start):
    draw = panda.TrialDraw(0, np.asarray(scene.task.start), panda.Push(1.45, 0.15, 0.0, 0, 0))
    result = panda.run_trial(
        arm,
        panda.make_controller(scene, "obstacle-aware"),
        condition("undisturbed"),
        draw,
        q_start,
    )
    m = result.metrics
    assert m.final_error < 0.01
    assert m.time_to_reach < scene.simulation.duration - 0.5
    assert np.all(result.log.box_distance > scene.obstacle.margin + 0.02)
    assert 0.14 < m.closest_distance < 0.20  # the paper: 167 +- 9 mm
    assert not m.collided and m.saturated_fraction == 0.0
    assert not result.pushed and not np.any(result.log.push_force)


def test_push_obstacle_aware_keeps_more_distance_than_velocity_preserving(pushed_trials):
    ours = pushed_trials["obstacle-aware"].metrics
    baseline = pushed_trials["velocity-preserving"].metrics
    assert ours.closest_distance > baseline.closest_distance + 0.05
    assert baseline.closest_distance < 0.06  # the push is calibrated: within a few cm
    assert ours.closest_distance > 0.1 and not ours.collided
    assert ours.max_force > baseline.max_force  # the paper: 4.12 N vs 3.58 N
    for result in pushed_trials.values():
        assert result.pushed
        impulse = np.linalg.norm(result.log.push_force, axis=1).sum() * 0.002
        assert impulse == pytest.approx(result.draw.push.magnitude * 0.15, rel=0.02)
        assert result.metrics.final_error < 0.01


def test_push_direction_points_at_the_cube_within_the_jitter(pushed_trials, scene):
    result = pushed_trials["obstacle-aware"]
    k = int(np.flatnonzero(np.any(result.log.push_force != 0, axis=1))[0])
    toward = np.asarray(scene.obstacle.center) - result.log.position[k]
    toward /= np.linalg.norm(toward)
    angle = np.degrees(np.arccos(np.clip(toward @ result.push_direction, -1, 1)))
    assert angle <= scene.push.direction_jitter + 1e-6
    assert np.isclose(np.linalg.norm(result.push_direction), 1.0)


def test_draws_are_seeded_and_within_the_randomisation(scene):
    a = panda.draw_trials(scene, 12, seed=5)
    b = panda.draw_trials(scene, 3, seed=5)
    for x, y in zip(a, b, strict=False):
        np.testing.assert_array_equal(x.start, y.start)
        assert x.push == y.push
    magnitudes = np.array([d.push.magnitude for d in a])
    times = np.array([d.push.time for d in a])
    assert np.all(np.abs(magnitudes / scene.push.magnitude - 1) <= scene.push.magnitude_jitter)
    assert np.all(np.abs(times - scene.push.time) <= scene.push.time_jitter)
    assert len(set(magnitudes.tolist())) == 12
    assert panda.draw_trials(scene, 1, seed=6)[0].push != a[0].push


# -- scene file --------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        (
            "magnitude = 32.0",
            "magnitude = 32.0\nmagnitud = 3.0",
            r"\[push\] magnitud: unknown key",
        ),
        ("magnitude = 32.0", "magnitude = -1.0", r"\[push\] magnitude: must be >= 0"),
        (
            "s_obstacle = 160.0",
            "s_obstacle = 'big'",
            r"\[controller\] s_obstacle: expected a number",
        ),
        ("side = 0.16", "side = [0.16]", r"\[obstacle\] side: expected a number"),
        ("start = [0.3, 0.4, 0.3]", "start = [0.3, 0.4]", r"\[task\] start: expected a list of 3"),
        ("trials = 10", "trials = 2.5", r"\[experiment\] trials: expected an integer"),
        ('compensation = "bias"', 'compensation = "none"', r"\[controller\] compensation"),
        ("[video]", "[videos]", r"unknown section \[videos\]"),
        ("time = 1.45", "time = 5.99", r"\[push\] time: the push window"),
    ],
)
def test_scene_file_errors_name_the_key_and_the_file(tmp_path, old, new, message):
    text = default_scene_path().read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    with pytest.raises(SceneFileError, match=message) as error:
        panda.load_scene(path)
    assert str(path) in str(error.value)
    assert isinstance(error.value, ValueError)


def test_scene_file_missing_key(tmp_path):
    text = default_scene_path().read_text(encoding="utf-8").replace("p_alpha = 5.5", "")
    path = tmp_path / "missing.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(SceneFileError, match=r"\[controller\] p_alpha: missing key"):
        panda.load_scene(path)


# -- experiment, report, CLI ---------------------------------------------------------------
def test_run_experiment_writes_table_record_and_figures(tmp_path):
    scene = panda.load_scene(_short_scene_file(tmp_path))
    lines = []
    results = panda.run_experiment(2, 3, tmp_path / "out", lines.append, scene=scene)
    assert len(lines) >= 6 and "trial  2/2" in lines[5]
    assert [s.condition for s in results.summaries] == [
        "obstacle-aware",
        "velocity-preserving",
        "undisturbed",
    ]
    assert all(s.trials == 2 for s in results.summaries)
    assert results.timing.real_time_factor > 1.0
    for kind in ("table_md", "table_txt", "json", "trajectories", "distance_force"):
        assert results.files[kind].stat().st_size > 0
    record = json.loads(results.files["json"].read_text(encoding="utf-8"))
    assert record["seed"] == 3 and record["trials_per_condition"] == 2
    assert record["passive_avoid_version"] == results.version
    assert record["scene"]["push"]["magnitude"] == 32.0
    assert len(record["trials"]) == 6 and "applied_direction" in record["trials"][0]["push"]
    table = panda.markdown_table(results)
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
    assert lines[0].count("|") == 5  # label column + the paper's three columns


def test_cli_runs_and_returns_zero(tmp_path, capsys):
    parser = argparse.ArgumentParser()
    panda_cli.add_arguments(parser)
    args = parser.parse_args(
        [
            "--trials",
            "1",
            "--out",
            str(tmp_path / "cli"),
            "--quiet",
            "--scene",
            str(_short_scene_file(tmp_path, 2.0)),
        ]
    )
    assert panda_cli.run(args) == 0
    out = capsys.readouterr().out
    assert "Closest distance [mm], paper" in out and "105 ± 21" in out
    assert (tmp_path / "cli" / "panda_results.json").is_file()
    bad = parser.parse_args(["--video", "movie.gif", "--out", str(tmp_path)])
    assert panda_cli.run(bad) == 2


def test_missing_simulator_gives_the_install_command(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    assert not panda.simulation_available()
    with pytest.raises(panda.MissingSimulatorError, match=r'pip install "passive-avoid\[sim\]"'):
        require_mujoco()
    parser = argparse.ArgumentParser()
    panda_cli.add_arguments(parser)
    assert panda_cli.run(parser.parse_args([])) == 2
    assert "passive-avoid[sim]" in capsys.readouterr().err
