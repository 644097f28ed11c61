"""The Franka Panda in MuJoCo (``passive_avoid.robots.panda``): model, arm, torque law."""

from __future__ import annotations

import socket
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco")

import mujoco

from passive_avoid.obstacles import Cuboid
from passive_avoid.robots import panda
from passive_avoid.robots.panda.orientation import (
    orientation_error,
    quaternion_to_matrix,
    rotation_vector,
)

START = np.array([0.3, 0.4, 0.3])
DOWN = (0.0, 1.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def spec():
    spec = panda.panda_spec()
    panda.add_obstacle(
        spec, Cuboid([0.3, 0.0, 0.19], [0.16] * 3, margin=0.12), "cube", support=True
    )
    return spec


@pytest.fixture(scope="module")
def arm(spec):
    return panda.PandaArm(spec.compile())


@pytest.fixture(scope="module")
def q_start(arm):
    return panda.solve_ik(arm, START, DOWN, panda.posture_toward(START)).q


# -- scene -------------------------------------------------------------------------------
def test_model_builds_offline_from_the_local_urdf(monkeypatch):
    def no_network(*args, **kwargs):
        raise OSError("network disabled in this test")

    monkeypatch.setattr(socket, "socket", no_network)
    spec = panda.panda_spec()
    panda.add_obstacle(spec, Cuboid([0.3, 0.0, 0.19], [0.16] * 3, margin=0.12), "cube")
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


def test_ik_reaches_the_start_pose(arm, q_start):
    arm.reset(q_start)
    np.testing.assert_allclose(arm.ee_position(), START, atol=1e-6)
    down = quaternion_to_matrix(DOWN)
    assert np.linalg.norm(orientation_error(down, arm.ee_rotation())) < 1e-5
    assert arm.contacts_with(arm.geom_id("cube")) == []
    with pytest.raises(ValueError, match="no geom 'table'"):
        arm.geom_id("table")


# -- plant -------------------------------------------------------------------------------
@pytest.mark.parametrize("posture", ["start", "ready", "random"])
def test_gravity_compensation_alone_holds_the_arm(arm, q_start, posture):
    rng = np.random.default_rng(7)
    low, high = arm.joint_range.T
    q0 = {
        "start": q_start,
        "ready": np.array(panda.READY_POSTURE),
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
