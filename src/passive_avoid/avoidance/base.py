"""Base (nominal) velocity fields ``f_b(x)`` that the avoidance modulates."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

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
)
from ..exceptions import InvalidParameterError, ShapeError


class VelocityField(ABC):
    """A desired velocity ``f(x)`` [m/s] on points ``x`` [m] of shape ``(..., N)``."""

    #: Dimension N, or ``None`` if the field works in any dimension.
    dimension: int | None = None

    @abstractmethod
    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """Velocity at validated float64 points ``x`` of shape ``(..., N)`` [m/s]."""

    def __call__(self, x: Any) -> np.ndarray:
        dim = self.dimension if self.dimension is not None else infer_dimension(x, "x")
        return self.evaluate(as_points(x, "x", dim))


class CompiledField(VelocityField):
    """A field evaluated by the compiled kernel (``kernel_kind``, ``kernel_params``), so
    that :class:`~passive_avoid.avoidance.ModulationAvoider` can fuse it into its kernel."""

    kernel_kind: int
    kernel_params: np.ndarray

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """Velocity at points known to be finite (shapes and dtypes are still checked)."""
        return self._run(as_points(x, "x", self.dimension, check=False), check=False)

    def __call__(self, x: Any) -> np.ndarray:
        return self._run(as_points(x, "x", self.dimension, check=False), check=True)

    def _run(self, x: np.ndarray, check: bool) -> np.ndarray:
        xs = flat(x)
        out = np.empty_like(xs)
        if base_velocities(xs.shape[0], self.kernel_kind, self.kernel_params, xs, check, out) >= 0:
            check_finite(x, "x")
        return out.reshape(x.shape)


class LinearAttractor(CompiledField):
    """``f_b(x) = gain (x_a - x)``, norm capped at ``max_speed`` (paper: gain 1, cap 1 m/s).

    Args:
        attractor: Attractor position ``x_a`` [m], shape ``(N,)``.
        gain: Convergence rate [1/s], > 0.
        max_speed: Speed cap [m/s] (``None``: uncapped).
    """

    kernel_kind = LINEAR

    def __init__(self, attractor: Any, gain: float = 1.0, max_speed: float | None = None):
        self.attractor = as_vector(attractor, "attractor")
        self.dimension = self.attractor.shape[0]
        self.gain = as_scalar(gain, "gain", positive=True)
        self.max_speed = (
            None if max_speed is None else as_scalar(max_speed, "max_speed", positive=True)
        )
        cap = np.inf if self.max_speed is None else self.max_speed
        self.kernel_params = np.concatenate([self.attractor, [self.gain, cap]])

    def __repr__(self) -> str:
        return (
            f"LinearAttractor({self.attractor.tolist()}, gain={self.gain}, "
            f"max_speed={self.max_speed})"
        )


class ConstantVelocity(CompiledField):
    """``f_b(x) = v`` everywhere [m/s]."""

    kernel_kind = CONSTANT

    def __init__(self, velocity: Any):
        self.velocity = as_vector(velocity, "velocity")
        self.dimension = self.velocity.shape[0]
        self.kernel_params = self.velocity.copy()

    def __repr__(self) -> str:
        return f"ConstantVelocity({self.velocity.tolist()})"


class RotatedLinear(CompiledField):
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

    kernel_kind = ROTATED
    dimension = 2

    def __init__(
        self,
        attractor: Any,
        angle: float,
        gain: float = 1.0,
        speed: float | None = None,
        radius: float = 1.0,
    ):
        self.attractor = as_vector(attractor, "attractor", 2)
        self.angle = as_scalar(angle, "angle")
        self.gain = as_scalar(gain, "gain", positive=True)
        self.speed = None if speed is None else as_scalar(speed, "speed", positive=True)
        self.radius = as_scalar(radius, "radius", positive=True)
        c, s = np.cos(self.angle), np.sin(self.angle)
        self.kernel_params = np.array(
            [
                *self.attractor,
                c,
                -s,
                s,
                c,
                self.gain,
                np.inf if self.speed is None else self.speed,
                self.radius,
            ]
        )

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
