"""Scene files: parsing, validation, round trip."""

import numpy as np
import pytest

from passive_avoid.scenes import BUILTIN_SCENES, Scene, SceneError, builtin_scene_path, load_scene


@pytest.mark.parametrize("name", BUILTIN_SCENES)
def test_builtin_scenes_parse_and_round_trip(name):
    scene = load_scene(name)
    assert scene.name == name
    again = Scene.from_toml(scene.to_toml(), "round-trip")
    assert again.to_dict() == scene.to_dict()
    obstacles = scene.build_obstacles()
    assert len(obstacles) == len(scene.obstacles)
    for spec in scene.controllers:
        assert spec.build(obstacles) is not None
    field = scene.dynamics.build(obstacles)
    assert np.all(np.isfinite(field(np.array(scene.start.positions))))


def test_scene_values_are_the_authors():
    velocity = load_scene("velocity_noise")
    assert velocity.plant.dt == 0.02  # not the paper's typo 0.2
    assert velocity.controller("obstacle_aware").s_obstacle == 50.0
    assert velocity.experiment.levels[-1] == 1.0 and len(velocity.experiment.levels) == 11
    position = load_scene("position_noise")
    corners = {tuple(np.round(o.build().reference_point, 9)) for o in position.obstacles}
    assert corners == {(-0.9, -0.2), (0.9, 0.2)}
    qualitative = load_scene("qualitative")
    assert [d.force for d in qualitative.disturbances] == [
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
        (("dt = 0.02", "dt = 0.02\nsub_steps = 3"), r"unknown key 'plant.sub_steps'"),
        (("dt = 0.02", "dt = -0.02"), r"'plant.dt' must be > 0"),
        (("dt = 0.02", 'dt = "fast"'), r"'plant.dt' must be a number"),
        (("margin = 0.15", "margin = -1.0"), r"obstacles\[0\].*margin"),
        (
            ("s_obstacle = 50.0", "s_obstacle = 0.0"),
            r"'controllers.obstacle_aware.s_obstacle' must be > 0",
        ),
        (("gamma_critical = 3.0", "gamma_critical = 1.0"), r"gamma_critical' must be > 1"),
        (('kind = "noise_sweep"', 'kind = "sweep"'), r"'experiment.kind' must be one of"),
        (
            ("center = [-1.0, 2.0]", "center = [-1.0, 2.0, 0.0]"),
            r"'obstacles\[0\].center' must have 2",
        ),
        (('integrator = "euler"', 'integrator = "rk45"'), r"'plant.integrator' must be one of"),
        (
            ("example_level = 1.0", "example_level = 0.55"),
            r"example_level' must be one of the levels",
        ),
        (("[plant]", "[plant\n"), r"not valid TOML"),
        (('name = "velocity_noise"\n', ""), r"'name' is required"),
    ],
)
def test_malformed_scenes_name_the_key_and_the_file(tmp_path, change, message):
    path = broken(tmp_path, change)
    with pytest.raises(SceneError, match=message) as error:
        Scene.load(path)
    assert str(path) in str(error.value)


def test_disturbance_index_is_checked(tmp_path):
    path = broken(tmp_path, ("start = 2\n", "start = 7\n"), "qualitative")
    with pytest.raises(
        SceneError, match=r"disturbances\[2\].start' must index one of the 3 starts"
    ):
        Scene.load(path)


def test_missing_file_and_unknown_builtin(tmp_path):
    with pytest.raises(SceneError, match="cannot read"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(SceneError, match="unknown built-in scene"):
        builtin_scene_path("nope")
