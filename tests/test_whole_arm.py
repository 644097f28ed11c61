"""Whole-arm avoidance on the Panda: the sphere model, the compiled body term, the
controller's limits and passivity, and the whole-arm experiment on a short scene."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

import mujoco
from scipy.spatial import ConvexHull

from passive_avoid import ConstantVelocity, ModulationAvoider
from passive_avoid._core import body_forces
from passive_avoid.exceptions import InvalidParameterError, SceneError
from passive_avoid.experiments.cli import main
from passive_avoid.experiments.panda.experiment import run_experiment
from passive_avoid.experiments.panda.push import draw_trials
from passive_avoid.experiments.panda.report import markdown_table
from passive_avoid.experiments.panda.trial import (
    build_model,
    make_controller,
    run_trial,
    start_configuration,
)
from passive_avoid.experiments.panda.whole_arm import whole_arm_claims
from passive_avoid.experiments.scenes import (
    PANDA_WHOLE_ARM_SCENE,
    builtin_scene_path,
    load_scene,
    scene_from_dict,
    scene_from_toml,
)
from passive_avoid.experiments.verify.whole_arm import _point_bounds, check_whole_arm_passivity
from passive_avoid.obstacles import Capsule, Cuboid, Cylinder, ObstacleSet
from passive_avoid.robots.panda import (
    PandaArm,
    WholeArmController,
    add_obstacle,
    link_spheres,
    panda_spec,
)
from passive_avoid.robots.panda.spheres import body_geom_vertices

OVERSHOOT = 0.02  # [m]


@pytest.fixture(scope="module")
def scene():
    return load_scene(PANDA_WHOLE_ARM_SCENE)


@pytest.fixture(scope="module")
def arm(scene):
    return PandaArm(build_model(scene))


@pytest.fixture(scope="module")
def controller(scene):
    return make_controller(scene, scene.condition("whole-arm"))


def _near_pole(arm):
    """The undisturbed run 0.1 s before the elbow's closest approach to the pole (58 mm)."""
    q = np.array([-0.175, -1.114, -0.211, -2.641, -0.238, 1.628, 0.509])
    arm.reset(q, np.array([-1.68, -0.299, -0.347, -0.337, -0.165, 0.429, -1.775]))
    return arm


# -- the sphere model ----------------------------------------------------------------------
def test_every_mesh_vertex_lies_in_a_sphere_of_its_link_and_no_sphere_overshoots():
    spheres = link_spheres()
    geoms = body_geom_vertices(PandaArm())
    assert set(spheres.bodies) == set(geoms)  # every body with collision geoms is covered
    for body, parts in geoms.items():
        mine = np.array([b == body for b in spheres.bodies])
        centers, radii = spheres.centers[mine], spheres.radii[mine]
        vertices = np.concatenate(parts)
        gap = np.linalg.norm(vertices[:, None] - centers[None], axis=-1) - radii
        assert gap.min(axis=1).max() <= 1e-9, body  # coverage
        # overshoot: a sphere of radius r around a centre at depth d inside a convex geom
        # lies within r - d of it (the ball of radius d is inside the geom)
        depth = np.full(len(centers), -np.inf)
        for part in parts:
            eq = ConvexHull(part).equations
            depth = np.maximum(depth, -(centers @ eq[:, :3].T + eq[:, 3]).max(axis=1))
        assert np.all(depth > 0), body  # centres inside their link
        assert np.all(radii - depth <= OVERSHOOT), (body, (radii - depth).max())


def test_sphere_file_errors_name_the_entry(tmp_path):
    bad = tmp_path / "s.toml"
    bad.write_text('[[spheres]]\nbody = "panda_link1"\ncenter = [0, 0]\nradius = 0.1\n')
    with pytest.raises(InvalidParameterError, match=r"spheres\[0\]\.center"):
        link_spheres(bad)
    bad.write_text('[[spheres]]\nbody = "panda_link1"\ncenter = [0, 0, 0]\n')
    with pytest.raises(InvalidParameterError, match=r"spheres\[0\] needs"):
        link_spheres(bad)
    spheres = link_spheres()
    assert len(spheres.without(["panda_link0"])) == len(spheres) - spheres.bodies.count(
        "panda_link0"
    )


# -- kinematics and the compiled body term ----------------------------------------------------
def test_sphere_jacobians_match_mujoco_and_the_compiled_kinematics(arm, controller):
    rng = np.random.default_rng(3)
    low, high = arm.joint_range.T
    jacp, jacr = np.zeros((3, arm.model.nv)), np.zeros((3, arm.model.nv))
    for _ in range(3):
        arm.reset(low + (high - low) * rng.random(7), rng.normal(size=7))
        position, jacobian = controller.sphere_kinematics(arm)
        command = controller.command(arm)
        np.testing.assert_allclose(command.body.position, position, atol=1e-12)
        np.testing.assert_allclose(command.jacobians, jacobian, atol=1e-12)
        np.testing.assert_allclose(command.body.velocity, jacobian @ arm.qdot, atol=1e-12)
        bodies = controller._kinematics(arm)[0].body
        for i in range(0, len(position), 7):
            mujoco.mj_jac(arm.model, arm.data, jacp, jacr, position[i], int(bodies[i]))
            np.testing.assert_allclose(jacobian[i], jacp[:, arm.dof_index], atol=1e-12)
    assert "panda_link0" not in controller.spheres_for(arm).bodies  # the base never moves


def test_body_force_is_w_times_obstacle_damping_on_the_modulated_nominal_velocity(controller):
    body = controller.body_damping
    obstacles = body.obstacles
    rng = np.random.default_rng(4)
    pole = obstacles[1].center
    x = (
        pole
        + np.c_[0.02 + 0.25 * rng.random(40), 0.05 * rng.normal(size=40), 0.3 * rng.random(40)]
    )
    xdot, nominal = 0.3 * rng.normal(size=(40, 3)), 0.3 * rng.normal(size=(40, 3))
    radii = 0.02 + 0.04 * rng.random(40)
    f, force, scalars = np.empty((40, 3)), np.empty((40, 3)), np.empty((40, 2))
    compiled = obstacles.compiled
    body_forces(x, xdot, nominal, compiled.kinds, compiled.parameters, radii, False, False,
                body.compiled.parameters, True, f, force, scalars)  # fmt: skip
    for i in range(40):  # the modulation of the given velocity, the library's avoider
        field = ModulationAvoider(ConstantVelocity(nominal[i]), obstacles)
        np.testing.assert_allclose(f[i], field(x[i], inflation=radii[i]), atol=1e-12)
    terms = body.diagnostics(x, xdot, f, obstacles.evaluate(x, inflation=radii))
    expected = terms.danger_weight[:, None] * np.einsum(
        "pij,pj->pi", terms.obstacle_damping, f - xdot
    )
    np.testing.assert_allclose(force, expected, atol=1e-10)
    np.testing.assert_allclose(scalars[:, 0], terms.danger_weight)
    np.testing.assert_allclose(scalars[:, 1], terms.min_gamma)
    assert 0 < np.count_nonzero(scalars[:, 0]) < 40  # some inside the band, some beyond


# -- the controller's limits ----------------------------------------------------------------
def test_far_from_obstacles_the_whole_arm_law_is_the_tcp_law(scene, arm, controller):
    q = start_configuration(arm, scene, np.asarray(scene.start.position))
    arm.reset(q, np.full(7, 0.1))  # the start: every link far from the pole and the cube
    command = controller.command(arm)
    assert np.all(command.body.weight == 0.0) and np.all(command.body.force == 0.0)
    np.testing.assert_array_equal(command.torque, controller.task.command(arm).torque)
    np.testing.assert_array_equal(command.body_torque, np.zeros(7))


def test_shares_average_each_links_forces(arm, scene, controller):
    _near_pole(arm)
    command = controller.command(arm)
    w, share = command.body.weight, command.body.share
    assert w.max() > 0.0  # the elbow is in the band
    link = controller._kinematics(arm)[0].link
    for group in np.unique(link[w > 0]):
        mine = link == group
        np.testing.assert_allclose(share[mine].sum(), 1.0)
        np.testing.assert_allclose(share[mine], w[mine] / w[mine].sum())
    assert np.all(share[w == 0] == 0.0)
    plain = WholeArmController(controller.task, controller.body_damping, average_links=False)
    summed = plain.command(arm)
    np.testing.assert_allclose(summed.body.share, 1.0)
    np.testing.assert_allclose(  # the torque is the J^T map of the applied point forces
        command.body_torque, np.einsum("sij,si->j", command.jacobians, command.body.force)
    )
    assert np.linalg.norm(summed.body_torque) >= np.linalg.norm(command.body_torque)


def test_nominal_joint_velocity_is_damped_least_squares(arm, controller):
    rng = np.random.default_rng(5)
    arm.reset(np.array([0.1, -0.5, 0.1, -2.0, 0.1, 1.6, 0.7]))
    jacobian = arm.jacobian()[:3]
    for _ in range(5):
        f = rng.normal(size=3)
        qdot_d = controller.nominal_joint_velocity(jacobian, f)
        lam = controller.damped_least_squares
        expected = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + lam**2 * np.eye(3), f)
        np.testing.assert_allclose(qdot_d, expected, rtol=1e-10)
        assert np.linalg.norm(qdot_d) <= np.linalg.norm(f) / (2 * lam) + 1e-12
    singular = np.zeros((3, 7))
    singular[0, 0] = 1.0  # rank 1: still finite and bounded
    assert np.all(np.isfinite(controller.nominal_joint_velocity(singular, np.ones(3))))


def test_bad_arguments_name_themselves(controller):
    with pytest.raises(InvalidParameterError, match="task"):
        WholeArmController(object(), controller.body_damping)
    with pytest.raises(InvalidParameterError, match="body_damping"):
        WholeArmController(controller.task, object())
    with pytest.raises(InvalidParameterError, match="damped_least_squares"):
        WholeArmController(controller.task, controller.body_damping, damped_least_squares=0.0)


# -- passivity --------------------------------------------------------------------------------
def test_point_bounds_are_the_non_passive_ellipsoid():
    d = np.array([np.diag([3.0, 1.0, 2.0])] * 3)
    f = np.array([[1.0, 0.0, 0.0]] * 3)
    xdot = np.array([[0.5, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    power, inside, bound, _ = _point_bounds(d, f, xdot)
    np.testing.assert_allclose(power, [0.75, -6.0, -1.0])  # xdot^T D (f - xdot)
    np.testing.assert_array_equal(inside, [True, False, False])
    np.testing.assert_allclose(bound, 0.75)  # f^T D f / 4, attained at xdot = f / 2


def test_whole_arm_power_stays_within_the_per_point_bounds(scene):
    result = check_whole_arm_passivity(scene, 120, np.random.default_rng(0))[0]
    assert result.outcome == "holds", result.measured
    assert result.details["states_with_active_body_spheres"] > 10  # the check has teeth


def test_the_passivity_check_catches_an_energy_injecting_body_term(scene, monkeypatch):
    command = WholeArmController.command

    def injecting(self, arm):  # the body torque reversed: it pushes the links inward
        out = command(self, arm)
        return out._replace(body_torque=-out.body_torque)

    monkeypatch.setattr(WholeArmController, "command", injecting)
    result = check_whole_arm_passivity(scene, 120, np.random.default_rng(0))[0]
    assert result.outcome == "fails" and result.details["power_above_bound"] > 0


# -- the model --------------------------------------------------------------------------------
def test_add_obstacle_builds_cylinders_and_capsules():
    spec = panda_spec()
    add_obstacle(spec, Cylinder([0.5, 0, 0.3], [0, 0, 1], 0.03, 0.3, margin=0.1), "pole",
                 support=True)  # fmt: skip
    add_obstacle(spec, Capsule([0.5, 0.3, 0.2], [0.5, 0.5, 0.2], 0.02, margin=0.05), "bar")
    model = spec.compile()
    pole, bar = model.geom("pole"), model.geom("bar")
    assert pole.type == mujoco.mjtGeom.mjGEOM_CYLINDER and np.allclose(pole.size[:2], [0.03, 0.3])
    assert bar.type == mujoco.mjtGeom.mjGEOM_CAPSULE and np.allclose(bar.size[:2], [0.02, 0.1])
    assert np.allclose(model.geom("pole_margin").size[:2], [0.13, 0.4])
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.geom_xpos[bar.id], [0.5, 0.4, 0.2])
    with pytest.raises(InvalidParameterError, match="obstacle"):
        add_obstacle(spec, ObstacleSet([Cuboid([0, 0], [1, 1])])[0], "flat")


# -- the experiment ----------------------------------------------------------------------------
def _short_scene(tmp_path: Path, duration: float = 2.6, push: float = 1.75) -> Path:
    text = builtin_scene_path(PANDA_WHOLE_ARM_SCENE).read_text(encoding="utf-8")
    text = text.replace("duration = 6.0", f"duration = {duration}")
    text = text.replace("time = 1.75 ", f"time = {push} ")
    path = tmp_path / "short_whole_arm.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_whole_arm_experiment_keeps_the_elbow_farther_from_the_pole(tmp_path):
    scene = load_scene(_short_scene(tmp_path))
    results = run_experiment(1, 0, tmp_path / "out", None, scene=scene, rerun="arm.rrd")
    by_name = {s.condition: s for s in results.summaries}
    assert list(by_name) == [
        "whole-arm",
        "obstacle-aware",
        "velocity-preserving",
        "undisturbed",
        "undisturbed-whole-arm",
    ]
    ours, tcp, base = (
        by_name["whole-arm"],
        by_name["obstacle-aware"],
        by_name["velocity-preserving"],
    )
    assert ours.collisions == 0
    assert ours.closest_distance_mean > tcp.closest_distance_mean + 0.015
    assert ours.closest_distance_mean > base.closest_distance_mean + 0.015
    assert base.closest_distance_mean < 0.04  # the push is calibrated: within a few cm
    for trial in results.trials:  # the energy bookkeeping closes
        m = trial.metrics
        exchanged = abs(m.motor_work) + abs(m.push_work) + abs(m.contact_work)
        assert abs(m.energy_residual) < 0.02 * exchanged
        assert m.table_distance == m.closest_geom_distance
        if trial.condition.endswith("whole-arm"):
            assert trial.log.body_weight.shape[1] > 20 and trial.log.body_weight.max() > 0
    record = json.loads(results.files["json"].read_text(encoding="utf-8"))
    summary = record["summaries"][0]
    for key in ("condition", "closest_distance_mean", "closest_distance_std", "collisions",
                "closest_distance_ci_low", "energy_injected_mean"):  # fmt: skip
        assert key in summary
    assert record["paper"] == {} and record["scene_name"] == "panda_whole_arm"
    table = markdown_table(results)
    assert "105 ± 21" not in table and "95 % CI" in table
    for kind in ("geom_distance", "closest_approach", "rerun"):
        assert results.files[kind].stat().st_size > 0
    claims = {c.key: c for c in whole_arm_claims(results)}
    assert str(claims["whole_arm.no_contacts"].verdict) == "holds"
    # one trial per condition: degenerate CIs, apart by > 15 mm
    assert str(claims["whole_arm.larger_distance"].verdict) == "holds"
    # 2.6 s trials never reach the attractor: no verdict on the time to reach
    assert str(claims["whole_arm.time_to_reach"].verdict) == "inconclusive"


def test_the_recording_reads_back_through_rerun(tmp_path):
    rerun = pytest.importorskip("rerun")
    from rerun.chunk import RrdReader

    scene = load_scene(_short_scene(tmp_path, 0.8, push=0.25))
    results = run_experiment(1, 0, tmp_path / "out", None, scene=scene, rerun="arm.rrd")
    chunks = RrdReader(results.files["rerun"]).store().stream().to_chunks()
    paths = {str(c.entity_path) for c in chunks}
    assert "/whole-arm/spheres" in paths and "/whole-arm/obstacles/1" in paths
    assert any(p.startswith("/velocity-preserving/robot/panda_link4") for p in paths)
    rows = [c.to_record_batch() for c in chunks if str(c.entity_path) == "/whole-arm/spheres"]
    first = rows[0].column("Points3D:positions")[0].as_py()
    arm = PandaArm(build_model(scene))
    trial = results.condition_trials("whole-arm")[0]
    arm.reset(trial.log.qpos[0], trial.log.qvel[0])
    expected = make_controller(scene, scene.condition("whole-arm")).sphere_kinematics(arm)[0]
    np.testing.assert_allclose(np.array(first), expected, atol=1e-5)  # float32 positions
    assert rerun.__version__


def test_cli_experiment_and_rerun_errors(tmp_path, capsys):
    assert main(["panda", "--experiment", "nope", "--out", str(tmp_path / "a")]) == 2
    assert "--experiment: expected one of paper, whole-arm" in capsys.readouterr().err
    scene = str(_short_scene(tmp_path))
    args = ["panda", "--experiment", "whole-arm", "--scene", scene, "--out", str(tmp_path / "b")]
    assert main(args) == 2
    assert "either --scene or --experiment" in capsys.readouterr().err
    assert main(["panda", "--rerun", "x.txt", "--out", str(tmp_path / "c")]) == 2
    assert "--rerun: expected a .rrd path" in capsys.readouterr().err


def test_scene_errors_for_the_whole_arm_tables():
    text = builtin_scene_path(PANDA_WHOLE_ARM_SCENE).read_text(encoding="utf-8")
    data = tomllib.loads(text)
    del data["whole_arm"]
    with pytest.raises(SceneError, match=r"conditions\[0\]\.whole_arm"):
        scene_from_dict(data, "x.toml")
    with pytest.raises(SceneError, match="toward"):
        scene_from_toml(text.replace('toward = "surface"', 'toward = "nowhere"'), "x.toml")
    with pytest.raises(SceneError, match=r"push\.target"):
        scene_from_toml(text.replace("target = 1 ", "target = 5 "), "x.toml")
    with pytest.raises(SceneError, match=r"whole_arm\.controller"):
        scene_from_toml(text.replace('controller = "body"', 'controller = "velocity_preserving"'),
                        "x.toml")  # fmt: skip


def test_pushes_on_a_link_point_at_the_pole(arm, scene, controller):
    draw = draw_trials(scene, 1, 0)[0]
    q0 = start_configuration(arm, scene, draw.start)
    text = builtin_scene_path(PANDA_WHOLE_ARM_SCENE).read_text(encoding="utf-8")
    short = scene_from_toml(text.replace("duration = 6.0", "duration = 1.9"), "x.toml")
    condition = short.condition("velocity-preserving")
    result = run_trial(short, arm, make_controller(short, condition), condition, draw, q0)
    k = int(np.flatnonzero(np.any(result.log.push_force != 0, axis=1))[0])
    arm.reset(result.log.qpos[k - 1])  # the state the push direction was taken at
    com = arm.data.xipos[arm.body_id("panda_link4")]
    toward = np.array([-0.40, 0.0]) - com[:2]
    horizontal = result.push_direction[:2] / np.linalg.norm(result.push_direction[:2])
    assert np.degrees(np.arccos(horizontal @ toward / np.linalg.norm(toward))) < 8.0
    assert abs(result.push_direction[2]) < 0.1  # toward the vertical pole: horizontal
