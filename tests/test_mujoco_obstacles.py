"""Obstacles from MuJoCo scenes: every geom type against MuJoCo's own distances, moving
bodies, velocities, named errors, and the scene files' MJCF tables."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.exceptions import InvalidGeometryError, InvalidParameterError

mujoco = pytest.importorskip("mujoco")

SCENE = "".join(
    [
        "<mujoco>",
        "<worldbody>",
        '<geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -0.2" euler="0.1 -0.05 0"/>',
        '<body name="table" pos="0.6 0 0.3" euler="0.3 0.4 0.5">',
        '<geom name="box" type="box" size="0.1 0.2 0.05"/>',
        "</body>",
        '<body name="person" mocap="true" pos="0 0.6 0.5">',
        '<geom name="arm" type="capsule" size="0.05 0.2" euler="0.3 0.5 0"/>',
        "</body>",
        '<body name="bottle" pos="0 -0.6 0.5">',
        "<freejoint/>",
        '<geom name="pole" type="cylinder" size="0.1 0.2" euler="0.7 0 0.2"/>',
        "</body>",
        '<body name="blob" pos="-0.6 0 0.5" euler="0.2 0.1 0.3">',
        '<geom name="ball" type="sphere" size="0.1" pos="0 0 0.6"/>',
        '<geom name="egg" type="ellipsoid" size="0.1 0.2 0.3"/>',
        "</body>",
        '<body name="probe" mocap="true" pos="0 0 2">',
        '<geom name="probe" type="sphere" size="0.02" contype="0" conaffinity="0"/>',
        "</body>",
        '<body name="art" pos="2 2 2">',
        '<geom name="mesh_like" type="hfield" size="1 1 1 1"/>',
        "</body>",
        "</worldbody>",
        "<asset>",
        '<hfield name="h" nrow="2" ncol="2" size="1 1 1 1"/>',
        "</asset>",
        "</mujoco>",
    ]
)


@pytest.fixture
def scene():
    xml = SCENE.replace('type="hfield" size="1 1 1 1"', 'type="hfield" hfield="h"')
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return model, data


NAMES = ["floor", "box", "arm", "pole", "ball", "egg"]


def test_distances_equal_mujocos_geom_distance_from_a_probe_sphere(scene, rng):
    model, data = scene
    obstacles = pa.ObstacleSet.from_mujoco(model, data, geoms=NAMES)
    probe = model.geom("probe").id
    radius = float(model.geom_size[probe, 0])
    for _ in range(150):
        data.mocap_pos[model.body("probe").mocapid[0]] = rng.uniform(-1.0, 1.0, 3) + [0, 0, 0.4]
        mujoco.mj_forward(model, data)
        x = data.geom_xpos[probe].copy()
        ours = obstacles.evaluate(x, inflation=radius).distance
        for index, name in enumerate(NAMES):
            theirs = mujoco.mj_geomDistance(model, data, probe, model.geom(name).id, 10.0, None)
            if name == "egg":  # ellipsoids: the ray distance, an upper bound outside
                assert theirs <= 0 or ours[index] >= theirs - 1e-6
                assert (ours[index] > 0) == (theirs > 0) or abs(theirs) < 1e-6
            else:
                assert ours[index] == pytest.approx(theirs, abs=2e-6), name


def test_poses_and_velocities_follow_moving_bodies(scene, rng):
    model, data = scene
    obstacles = pa.ObstacleSet.from_mujoco(model, data, geoms=NAMES)
    arm = obstacles[NAMES.index("arm")]
    mocap = model.body("person").mocapid[0]
    data.qvel[:] = [0.1, 0.2, 0.3, 1.0, -2.0, 0.5]
    for step in range(20):
        data.mocap_pos[mocap] = [0.01 * step, 0.6, 0.5 + 0.02 * step]
        mujoco.mj_step(model, data)
        mujoco.mj_forward(model, data)
        obstacles.update_from_mujoco(data)
        geom = model.geom("arm").id
        np.testing.assert_allclose(arm.center, data.geom_xpos[geom])
        np.testing.assert_allclose(arm.rotation, data.geom_xmat[geom].reshape(3, 3))
    pole = model.geom("pole").id
    expected = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, pole, expected, 0)
    cylinder = obstacles[NAMES.index("pole")]
    np.testing.assert_allclose(cylinder.linear_velocity, expected[3:], atol=1e-12)
    np.testing.assert_allclose(cylinder.angular_velocity, expected[:3], atol=1e-12)
    # distances after the moves still match MuJoCo's
    probe = model.geom("probe").id
    data.mocap_pos[model.body("probe").mocapid[0]] = data.geom_xpos[pole] + [0.25, 0.1, 0.0]
    mujoco.mj_forward(model, data)
    obstacles.update_from_mujoco(data)
    x = data.geom_xpos[probe]
    theirs = mujoco.mj_geomDistance(model, data, probe, pole, 10.0, None)
    assert obstacles.evaluate(x, inflation=0.02).distance[NAMES.index("pole")] == pytest.approx(
        theirs, abs=2e-6
    )


def test_mocap_velocities_are_the_differences_of_the_poses(scene):
    """MuJoCo has no mocap velocities (cvel stays 0): a tracker's backward differences."""
    from scipy.spatial.transform import Rotation

    model, data = scene
    obstacles = pa.ObstacleSet.from_mujoco(model, data, geoms=NAMES)
    arm = obstacles[NAMES.index("arm")]
    body = model.body("person")
    mocap = body.mocapid[0]
    velocity, rate = np.array([0.4, -0.3, 0.2]), np.array([0.0, 0.5, -1.0])  # [m/s], [rad/s]
    start, turn0 = data.mocap_pos[mocap].copy(), Rotation.from_quat(
        np.roll(data.mocap_quat[mocap], -1)
    )  # fmt: skip
    dt = model.opt.timestep
    for step in range(1, 6):
        data.mocap_pos[mocap] = start + velocity * step * dt
        turn = Rotation.from_rotvec(rate * step * dt) * turn0
        data.mocap_quat[mocap] = np.roll(turn.as_quat(), 1)  # w x y z
        mujoco.mj_step(model, data)
        assert np.all(data.cvel[body.id] == 0)  # what MuJoCo itself gives
        obstacles.update_from_mujoco(data)
        np.testing.assert_allclose(arm.angular_velocity, rate, atol=1e-9)
        # the geom centre sits off the body origin: v + omega x r (r turns within the step)
        lever = data.geom_xpos[model.geom("arm").id] - data.xpos[body.id]
        tolerance = 5e-3 * np.linalg.norm(rate) * np.linalg.norm(lever)
        expected = velocity + np.cross(rate, lever)
        np.testing.assert_allclose(arm.linear_velocity, expected, atol=tolerance)
    # an update at the same time keeps the estimate; a reset (time back) gives 0
    obstacles.update_from_mujoco(data)
    np.testing.assert_allclose(arm.angular_velocity, rate, atol=1e-9)
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    obstacles.update_from_mujoco(data)
    np.testing.assert_array_equal(arm.linear_velocity, 0.0)
    np.testing.assert_array_equal(arm.angular_velocity, 0.0)


def test_selection_by_body_robot_and_errors(scene):
    model, data = scene
    by_body = pa.ObstacleSet.from_mujoco(model, data, bodies=["blob"])
    assert [type(o).__name__ for o in by_body] == ["Ellipsoid", "Ellipsoid"]
    with pytest.raises(InvalidParameterError, match=r"'floor', 'box', 'arm'"):
        pa.ObstacleSet.from_mujoco(model, data, geoms=["nope"])
    with pytest.raises(InvalidParameterError, match=r"^bodies: .*'table'"):
        pa.ObstacleSet.from_mujoco(model, data, bodies=["nobody"])
    with pytest.raises(InvalidGeometryError, match=r"hfield.*supported geom types: box, sphere"):
        pa.ObstacleSet.from_mujoco(model, data, geoms=["mesh_like"])
    with pytest.raises(InvalidParameterError, match=r"update_from_mujoco"):
        pa.ObstacleSet([pa.Ellipsoid([0, 0, 0], [1, 1, 1])]).update_from_mujoco(data)


def test_import_passive_avoid_does_not_import_mujoco():
    code = "import sys, passive_avoid; print('mujoco' in sys.modules)"
    assert (
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip()
        == "False"
    )


def test_panda_scene_takes_obstacles_from_an_mjcf_file(tmp_path):
    from passive_avoid.robots.panda._deps import simulation_available

    if not simulation_available():
        pytest.skip("needs the Panda model (example-robot-data)")
    from passive_avoid.experiments.panda.trial import OBSTACLE_NAME, build_model
    from passive_avoid.experiments.scenes import load_scene, scene_from_dict

    (tmp_path / "cell.xml").write_text(
        '<mujoco><worldbody><body name="pole" pos="0.45 0.2 0.25">'
        '<geom name="pole" type="cylinder" size="0.03 0.25"/></body></worldbody></mujoco>'
    )
    data = load_scene("panda").to_dict()
    data["obstacles"].append(
        {"type": "mjcf", "file": str(tmp_path / "cell.xml"), "geoms": ["pole"], "margin": 0.05}
    )
    scene = scene_from_dict(data)
    obstacles = scene.build_obstacles()
    assert isinstance(obstacles[1], pa.Cylinder) and obstacles[1].margin == 0.05
    model = build_model(scene)
    state = mujoco.MjData(model)
    mujoco.mj_forward(model, state)
    np.testing.assert_allclose(
        state.geom_xpos[model.geom(OBSTACLE_NAME.format(1)).id], [0.45, 0.2, 0.25]
    )
    data["obstacles"][-1]["geoms"] = ["missing"]
    with pytest.raises(pa.exceptions.SceneError, match=r"geoms.*'pole'"):
        scene_from_dict(data)
