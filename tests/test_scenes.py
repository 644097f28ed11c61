"""Scene files: one reader for point-mass and Panda scenes, validation by the constructors."""

import numpy as np
import pytest

from passive_avoid.experiments.scenes import (
    BUILTIN_SCENES,
    PANDA_SCENE,
    SceneError,
    builtin_scene_path,
    load_scene,
    scene_from_dict,
    scene_from_toml,
)
from passive_avoid.robots.panda import simulation_available

needs_sim = pytest.mark.skipif(not simulation_available(), reason="needs passive-avoid[sim]")


@pytest.mark.parametrize("name", BUILTIN_SCENES)
def test_builtin_scenes_parse_and_round_trip(name):
    scene = load_scene(name)
    assert scene.name == name
    again = scene_from_toml(scene.to_toml(), "round-trip")
    assert again.to_dict() == scene.to_dict()
    obstacles = scene.build_obstacles()
    assert len(obstacles) == len(scene.obstacles)
    assert obstacles is not scene.build_obstacles()  # fresh objects for every run
    for spec in scene.controllers:
        assert spec.build(obstacles) is not None
    field = scene.dynamics.build(obstacles)
    assert np.all(np.isfinite(field(np.array(scene.start.positions))))


def test_scene_values_are_the_authors():
    velocity = load_scene("velocity_noise")
    assert velocity.plant.dt == 0.02  # not the paper's typo 0.2
    ours = velocity.controller("obstacle_aware").build(velocity.build_obstacles())
    assert ours.s_obstacle == 50.0 and ours.s_follow == 40.0 and ours.s_compliant == 5.0
    assert velocity.experiment.levels[-1] == 1.0 and len(velocity.experiment.levels) == 11
    position = load_scene("position_noise")
    corners = {tuple(np.round(o.reference_point, 9)) for o in position.build_obstacles()}
    assert corners == {(-0.9, -0.2), (0.9, 0.2)}
    qualitative = load_scene("qualitative")
    assert [tuple(d.force) for d in qualitative.disturbances] == [
        (700.0, -700.0),
        (700.0, 350.0),
        (700.0, -700.0),
    ]


def broken(tmp_path, text_change, name="velocity_noise"):
    text = builtin_scene_path(name).read_text()
    old, new = text_change
    assert old in text
    path = tmp_path / "scene.toml"
    path.write_text(text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    "change, message",
    [
        (("dt = 0.02", "dt = 0.02\nsub_steps = 3"), r"'plant.sub_steps' is not a parameter"),
        (("dt = 0.02", "dt = -0.02"), r"'plant.dt' must be > 0"),
        (("dt = 0.02", 'dt = "fast"'), r"'plant.dt' expected a real number"),
        (("margin = 0.15", "margin = -1.0"), r"'obstacles\[0\].margin' -1.0 makes the box empty"),
        (
            ("s_obstacle = 50.0", "s_obstacle = 0.0"),
            r"'controllers.obstacle_aware.s_obstacle' must be > 0",
        ),
        (("gamma_critical = 3.0", "gamma_critical = 1.0"), r"gamma_critical' must be > 1"),
        (('kind = "noise_sweep"', 'kind = "sweep"'), r"'experiment.kind' expected disturbance"),
        (
            ("center = [-1.0, 2.0]", "center = [-1.0, 2.0, 0.0]"),
            r"'obstacles\[0\].axes_lengths' expected shape \(3,\)",
        ),
        (('integrator = "euler"', 'integrator = "rk45"'), r"'plant.integrator' expected one of"),
        (
            ("example_level = 1.0", "example_level = 0.55"),
            r"'experiment.example_level' must be one",
        ),
        (("[plant]", "[plant\n"), r"not valid TOML"),
        (('name = "velocity_noise"\n', ""), r"'name' is required"),
        (("[start]", "[start]\nextra = 1"), r"'start.extra' is not a parameter"),
        (("[start]", "[starts]"), r"'start' is required"),
    ],
)
def test_malformed_scenes_name_the_key_and_the_file(tmp_path, change, message):
    path = broken(tmp_path, change)
    with pytest.raises(SceneError, match=message) as error:
        load_scene(path)
    assert str(path) in str(error.value)


def test_disturbance_index_is_checked(tmp_path):
    path = broken(tmp_path, ("start = 2\n", "start = 7\n"), "qualitative")
    with pytest.raises(
        SceneError, match=r"'disturbances\[2\].start' must be >= 0 and <= 2, got 7"
    ):
        load_scene(path)


def test_unknown_top_level_keys_and_orientations(tmp_path):
    with pytest.raises(SceneError, match=r"unknown key 'colour'"):
        load_scene(broken(tmp_path, ("dimension = 2", 'dimension = 2\ncolour = "red"')))
    text = "margin = 0.15\nrotation_deg = 30.0\nrotation = [[1.0, 0.0], [0.0, 1.0]]"
    with pytest.raises(SceneError, match=r"'obstacles\[0\].rotation' conflicts with"):
        load_scene(broken(tmp_path, ("margin = 0.15", text)))
    turned = load_scene(broken(tmp_path, ("margin = 0.15", "margin = 0.15\nrotation_deg = 90")))
    rotation = turned.build_obstacles()[0].rotation
    np.testing.assert_allclose(rotation, [[0.0, -1.0], [1.0, 0.0]], atol=1e-15)


def test_none_means_absent_and_the_file_content_is_kept():
    data = load_scene("qualitative").to_dict()
    data["controllers"]["baseline"]["max_force"] = None
    scene = scene_from_dict(data, "mine")
    assert "max_force" not in scene.data["controllers"]["baseline"]
    assert scene.controller("baseline").build(scene.build_obstacles()).max_force is None


def test_missing_file_and_unknown_builtin(tmp_path):
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(SceneError, match="unknown built-in scene"):
        builtin_scene_path("nope")


@needs_sim
def test_the_panda_scene_uses_the_same_reader():
    scene = load_scene(PANDA_SCENE)
    assert scene.experiment.kind == "panda" and scene.timestep == 0.002
    assert [c.name for c in scene.conditions] == [
        "obstacle-aware",
        "velocity-preserving",
        "undisturbed",
        "whole-arm",
    ]
    assert [c.whole_arm for c in scene.conditions] == [False, False, False, True]
    body = scene.body_obstacles()[0]  # the body spheres' view of the cube
    assert body.margin == scene.whole_arm.margin == 0.03 and body.distance_scaling == 0.05
    cube = scene.build_obstacles()[0]
    assert cube.margin == 0.12 and cube.distance_scaling == 0.1
    assert scene.build_obstacles(without_margin=True)[0].margin == 0.0
    assert scene_from_toml(scene.to_toml(), "again").to_dict() == scene.to_dict()


@needs_sim
@pytest.mark.parametrize(
    "change, message",
    [
        (("p_alpha = 5.5", "p_alpha = -1.0"), r"'task_control.p_alpha' must be >= 0"),
        (("p_alpha = 5.5", "p_alpha = 5.5\nkp = 3"), r"'task_control.kp' is not a parameter"),
        (("magnitude = 32.0", "magnitude = -3.0"), r"'push.magnitude' must be >= 0"),
        (("time = 1.45", "time = 5.99"), r"'push.time' ends the push window after the trial"),
        (("timestep = 0.002", "timestep = 0.05"), r"'robot.timestep' must be in \(0, 0.01\]"),
        (("trials = 10", "trials = 0"), r"'experiment.trials' must be >= 1"),
        (('controller = "velocity_preserving"', 'controller = "pid"'), r"conditions\[1\]"),
        (("orientation = [0.0, 1.0, 0.0, 0.0]", "orientation = [0.0, 2.0, 0.0, 0.0]"), "unit"),
    ],
)
def test_malformed_panda_scenes_name_the_key(tmp_path, change, message):
    path = broken(tmp_path, change, PANDA_SCENE)
    with pytest.raises(SceneError, match=message) as error:
        load_scene(path)
    assert str(path) in str(error.value)


def test_with_values_sets_key_paths_and_validates_them():
    from passive_avoid.experiments.scenes import with_values

    scene = load_scene("velocity_noise")
    changed = with_values(
        scene,
        {
            "obstacles[*].distance": "ray",
            "controllers.obstacle_aware.gamma_critical": 2.0,
            "plant.integrator": "trapezoid",
        },
    )
    assert [o.distance_mode for o in changed.build_obstacles()] == ["ray", "ray"]
    aware = changed.controller("obstacle_aware").build(changed.build_obstacles())
    assert aware.gamma_critical == 2.0 and changed.plant.integrator == "trapezoid"
    assert scene.plant.integrator == "euler"  # the original is unchanged
    both = with_values(scene, {"controllers.*.s_follow": 30.0})
    assert [c.build(both.build_obstacles()).s_follow for c in both.controllers] == [30.0, 30.0]
    for bad, message in [
        ({"controllers.*.gamma_critical": 2.0}, r"'controllers.baseline.gamma_critical' is not"),
        ({"plant.nope": 1}, r"'plant.nope' is not a parameter"),
        ({"plantx.dt": 1}, r"'plantx.dt': the scene has no 'plantx'"),
        ({"obstacles[5].margin": 0.1}, r"the scene has no '5'"),
        ({"plant.dt": -1.0}, r"'plant.dt' must be > 0"),
    ]:
        with pytest.raises(SceneError, match=message):
            with_values(scene, bad)
