"""Base (nominal) velocity fields ``f_b(x)`` that the avoidance modulates."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

from .._core import CONSTANT, LINEAR, ROTATED, base_velocities
from .._validation import (
    as_count,
    as_float_array,
    as_points,
    as_scalar,
    as_vector,
    check_finite,
    describe,
    flat,
    infer_dimension,
    read_only,
)
from ..exceptions import InvalidParameterError, ShapeError
from ..obstacles import CompiledObstacles


class CompiledField(NamedTuple):
    """A desired velocity in the form the compiled kernels read.

    Attributes:
        kind: The base field ``f_b``: ``LINEAR`` (``parameters = [attractor (N), gain,
            max_speed]``, ``max_speed = inf``: uncapped), ``CONSTANT`` (``[velocity (N)]``)
            or ``ROTATED`` (2-D, ``[attractor (2), R00, R01, R10, R11, gain, speed,
            radius]``); codes in :mod:`passive_avoid.avoidance`.
        parameters: The base field's parameters (float64).
        obstacles: The obstacles ``f_b`` is modulated around (eq:modulated_ds), or ``None``
            for the plain base field.
        tail_effect: The modulation's tail-effect option (see :class:`ModulationAvoider`).
    """

    kind: int
    parameters: np.ndarray
    obstacles: CompiledObstacles | None
    tail_effect: bool


class VelocityField(ABC):
    """A desired velocity ``f(x)`` [m/s] on points ``x`` [m] of shape ``(..., N)``.

    A field written in Python works everywhere, including :func:`passive_avoid.simulate`
    (which then calls it once per step); a field with a :attr:`compiled` form is fused into
    the compiled closed loop.
    """

    #: Dimension N, or ``None`` if the field works in any dimension.
    dimension: int | None = None

    @abstractmethod
    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """Velocity at validated float64 points ``x`` of shape ``(..., N)`` [m/s]."""

    def __call__(self, x: Any) -> np.ndarray:
        dim = self.dimension if self.dimension is not None else infer_dimension(x, "x")
        return self.evaluate(as_points(x, "x", dim))

    @property
    def compiled(self) -> CompiledField | None:
        """The compiled form, or ``None`` (evaluated in Python)."""
        return None


class BuiltinField(VelocityField):
    """A base field with a compiled per-point function (``_kind``, ``_params``), so that
    :class:`~passive_avoid.avoidance.ModulationAvoider` and the closed loop fuse it."""

    _kind: int
    _params: np.ndarray

    @property
    def compiled(self) -> CompiledField:
        return CompiledField(self._kind, read_only(self._params), None, False)

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """Velocity at points known to be finite (shapes and dtypes are still checked)."""
        return self._run(as_points(x, "x", self.dimension, check=False), check=False)

    def __call__(self, x: Any) -> np.ndarray:
        return self._run(as_points(x, "x", self.dimension, check=False), check=True)

    def _run(self, x: np.ndarray, check: bool) -> np.ndarray:
        xs = flat(x)
        out = np.empty_like(xs)
        if base_velocities(xs.shape[0], self._kind, self._params, xs, check, out) >= 0:
            check_finite(x, "x")
        return out.reshape(x.shape)


class LinearAttractor(BuiltinField):
    """``f_b(x) = gain (x_a - x)``, norm capped at ``max_speed`` (paper: gain 1, cap 1 m/s).

    Args:
        attractor: Attractor position ``x_a`` [m], shape ``(N,)``.
        gain: Convergence rate [1/s], > 0.
        max_speed: Speed cap [m/s] (``None``: uncapped).
    """

    _kind = LINEAR

    def __init__(self, attractor: Any, gain: float = 1.0, max_speed: float | None = None):
        attractor = as_vector(attractor, "attractor")
        self.dimension = attractor.shape[0]
        gain = as_scalar(gain, "gain", positive=True)
        self._max_speed = (
            None if max_speed is None else as_scalar(max_speed, "max_speed", positive=True)
        )
        cap = np.inf if self._max_speed is None else self._max_speed
        self._params = np.concatenate([attractor, [gain, cap]])

    @property
    def attractor(self) -> np.ndarray:
        """``x_a`` [m] (a copy)."""
        return self._params[: self.dimension].copy()

    @property
    def gain(self) -> float:
        """Convergence rate [1/s]."""
        return float(self._params[self.dimension])

    @property
    def max_speed(self) -> float | None:
        """Speed cap [m/s], or ``None``."""
        return self._max_speed

    def __repr__(self) -> str:
        return (
            f"LinearAttractor({self.attractor.tolist()}, gain={self.gain}, "
            f"max_speed={self.max_speed})"
        )


class ConstantVelocity(BuiltinField):
    """``f_b(x) = v`` everywhere [m/s]."""

    _kind = CONSTANT

    def __init__(self, velocity: Any):
        self._params = as_vector(velocity, "velocity")
        self.dimension = self._params.shape[0]

    @property
    def velocity(self) -> np.ndarray:
        """``v`` [m/s] (a copy)."""
        return self._params.copy()

    def __repr__(self) -> str:
        return f"ConstantVelocity({self.velocity.tolist()})"


class RotatedLinear(BuiltinField):
    """2-D ``f(x) = gain R(angle) (x_a - x)``, optionally speed-normalised.

    Used in the paper's second discrete-time figure.

    Args:
        attractor: ``x_a`` [m], shape ``(2,)``.
        angle: Rotation angle [rad] (the authors' script: -30 deg).
        gain: Rate [1/s].
        speed: If given, the speed is ``speed`` wherever ``|x_a - x| >= radius`` and
            ``speed |x_a - x| / radius`` inside (the authors' ``LinearSystem`` with
            maximum velocity 5 m/s and distance decrease 1 m).
        radius: Radius of the linear region [m].
    """

    _kind = ROTATED
    dimension = 2

    def __init__(
        self,
        attractor: Any,
        angle: float,
        gain: float = 1.0,
        speed: float | None = None,
        radius: float = 1.0,
    ):
        attractor = as_vector(attractor, "attractor", 2)
        self._angle = as_scalar(angle, "angle")
        gain = as_scalar(gain, "gain", positive=True)
        self._speed = None if speed is None else as_scalar(speed, "speed", positive=True)
        radius = as_scalar(radius, "radius", positive=True)
        c, s = np.cos(self._angle), np.sin(self._angle)
        cap = np.inf if self._speed is None else self._speed
        self._params = np.array([*attractor, c, -s, s, c, gain, cap, radius])

    attractor = property(lambda self: self._params[:2].copy(), doc="``x_a`` [m] (a copy).")
    angle = property(lambda self: self._angle, doc="Rotation angle [rad].")
    gain = property(lambda self: float(self._params[6]), doc="Rate [1/s].")
    speed = property(lambda self: self._speed, doc="Normalised speed [m/s], or ``None``.")
    radius = property(lambda self: float(self._params[8]), doc="Linear region [m].")

    def __repr__(self) -> str:
        return f"RotatedLinear({self.attractor.tolist()}, angle={self.angle}, speed={self.speed})"


class CallableField(VelocityField):
    """Wrap any callable ``(..., N) -> (..., N)`` as a velocity field."""

    def __init__(self, function: Callable[[np.ndarray], Any], dimension: int | None = None):
        if not callable(function):
            raise InvalidParameterError(
                f"function: expected a callable (..., N) -> (..., N), got {describe(function)}"
            )
        self.function = function
        self.dimension = None if dimension is None else as_count(dimension, "dimension", minimum=1)

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """The callable's velocity at ``x``, validated (shape, dtype, finite)."""
        dim = self.dimension if self.dimension is not None else infer_dimension(x, "x")
        x = as_points(x, "x", dim, check=False)
        velocity = as_float_array(self.function(x), "base velocity (returned by the callable)")
        if velocity.shape != x.shape:
            raise ShapeError(
                f"base velocity (returned by the callable): expected shape {x.shape}, one "
                f"velocity per point, got {velocity.shape}"
            )
        check_finite(velocity, "base velocity (returned by the callable)")
        return velocity


def as_velocity_field(field: Any, name: str = "base") -> VelocityField:
    """``field`` itself if it is a :class:`VelocityField`, else a :class:`CallableField`."""
    if isinstance(field, VelocityField):
        return field
    if callable(field):
        return CallableField(field)
    raise ShapeError(f"{name}: expected a VelocityField or a callable, got {describe(field)}")
