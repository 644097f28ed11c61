"""Bad input raises clear errors that name the argument."""

import numpy as np
import pytest

import passive_avoid as pa
from passive_avoid.exceptions import (
    InvalidGeometryError,
    InvalidParameterError,
    NonFiniteError,
    ShapeError,
)

SCENE = pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1])])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 1e300])
def test_non_finite_states_are_rejected(bad):
    controller = pa.ObstacleAwareController(SCENE, 20, 10, 2)
    ds = pa.ModulationAvoider(pa.LinearAttractor([3, 0]), SCENE)
    for name, call in [
        ("x", lambda: controller.force([bad, 0], [0, 0], [1, 0])),
        ("xdot", lambda: controller.force([0, 0], [0, bad], [1, 0])),
        ("f", lambda: controller.damping([0, 0], [0, 0], [bad, 0])),
        ("x", lambda: ds([[1, 1], [bad, 0]])),
        ("x", lambda: SCENE.gamma([bad, 1])),
    ]:
        with pytest.raises(NonFiniteError, match=name):
            call()


def test_wrong_shapes_are_rejected():
    controller = pa.ObstacleAwareController(SCENE, 20, 10, 2)
    with pytest.raises(ShapeError, match=r"x: expected shape \(\.\.\., 2\)"):
        controller.force([0, 0, 0], [0, 0], [1, 0])
    with pytest.raises(ShapeError, match="xdot: batch shape"):
        controller.force([[0, 0], [1, 1]], [[0, 0]], [[1, 0], [1, 0]])
    with pytest.raises(ShapeError, match="x"):
        SCENE.gamma(5.0)
    with pytest.raises(ShapeError, match="center"):
        pa.Ellipsoid([[0, 0]], [1, 1])
    with pytest.raises(ShapeError, match="semi_axes"):
        pa.Ellipsoid([0, 0], [1, 1, 1])
    with pytest.raises(ShapeError, match="obstacles"):
        pa.ObstacleSet([pa.Cuboid([0, 0], [1, 1]), pa.Cuboid([0, 0, 0], [1, 1, 1])])
    with pytest.raises(ShapeError, match="x"):
        SCENE.gamma("not a number")


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(s_obstacle=0.0), "s_obstacle"),
        (dict(s_follow=-1.0), "s_follow"),
        (dict(s_compliant=np.nan), "s_compliant"),
        (dict(gamma_critical=1.0), "gamma_critical"),
        (dict(gamma_critical=0.5), "gamma_critical"),
        (dict(speed_critical=0.0), "speed_critical"),
        (dict(max_force=-3.0), "max_force"),
    ],
)
def test_bad_controller_parameters_are_rejected(kwargs, name):
    params = dict(s_obstacle=20.0, s_follow=10.0, s_compliant=2.0, gamma_critical=3.0)
    params.update(kwargs)
    with pytest.raises(InvalidParameterError, match=name):
        pa.ObstacleAwareController(SCENE, **params)
    assert issubclass(InvalidParameterError, ValueError)


@pytest.mark.parametrize(
    "build, name",
    [
        (lambda: pa.Ellipsoid([0, 0], [1, 0.5], margin=-0.5), "margin"),
        (lambda: pa.Cuboid([0, 0], [1, 2], margin=-0.5), "margin"),
        (lambda: pa.StarShape([0, 0], 1.0, 0.5, 3, margin=-0.6), "margin"),
        (lambda: pa.StarShape([0, 0], 1.0, 1.0, 3), "amplitude"),
        (lambda: pa.Ellipsoid([0, 0], [1, -1]), "semi_axes"),
        (lambda: pa.Cuboid([0, 0], [0, 1]), "axes_lengths"),
        (lambda: pa.Cuboid([0, 0], [1, 1], distance="manhattan"), "distance"),
        (lambda: pa.Ellipsoid([0, 0], [1, 1], distance_scaling=0.0), "distance_scaling"),
        (lambda: pa.Ellipsoid([0, 0, 0], [1, 1, 1], rotation=[1.0, 1.0, 0, 0]), "rotation"),
        (lambda: pa.Ellipsoid([0, 0], [1, 1], rotation=[[1, 0], [0, -1]]), "rotation"),
        (lambda: pa.Ellipsoid([0, 0, 0], [1, 1, 1], rotation=0.3), "rotation"),
    ],
)
def test_bad_geometry_is_rejected(build, name):
    with pytest.raises((InvalidGeometryError, InvalidParameterError, ShapeError), match=name):
        build()


def test_bad_plant_parameters_are_rejected():
    with pytest.raises(InvalidParameterError, match="dt"):
        pa.PointMass(1.0, 0.0)
    with pytest.raises(InvalidParameterError, match="mass"):
        pa.PointMass(-1.0, 0.1)
    with pytest.raises(InvalidParameterError, match="mass"):
        pa.PointMass(np.array([[1.0, 2.0], [2.0, 1.0]]), 0.1)
