"""Base (nominal) velocity fields ``f_b(x)`` that the avoidance modulates."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np

from .._validation import as_points, as_scalar, as_vector
from ..exceptions import ShapeError


class VelocityField(ABC):
    """A desired velocity ``f(x)`` [m/s] on points ``x`` [m] of shape ``(..., N)``."""

    #: Dimension N, or ``None`` if the field works in any dimension.
    dimension: int | None = None

    @abstractmethod
    def evaluate(self, x: np.ndarray) -> np.ndarray:
        """Velocity at validated float64 points ``x`` of shape ``(..., N)`` [m/s]."""

    def __call__(self, x: Any) -> np.ndarray:
        dim = self.dimension if self.dimension is not None else np.shape(x)[-1]
        return self.evaluate(as_points(x, "x", dim))


class LinearAttractor(VelocityField):
    """``f_b(x) = gain (x_a - x)``, norm capped at ``max_speed`` (paper: gain 1, cap 1 m/s).

    Args:
        attractor: Attractor position ``x_a`` [m], shape ``(N,)``.
        gain: Convergence rate [1/s], > 0.
        max_speed: Speed cap [m/s] (``None``: uncapped).
    """

    def __init__(self, attractor: Any, gain: float = 1.0, max_speed: float | None = None):
        self.attractor = as_vector(attractor, "attractor")
        self.dimension = self.attractor.shape[0]
        self.gain = as_scalar(gain, "gain", positive=True)
        self.max_speed = (
            None if max_speed is None else as_scalar(max_speed, "max_speed", positive=True)
        )

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        velocity = self.gain * (self.attractor - x)
        if self.max_speed is not None:
            speed = np.sqrt(np.einsum("...i,...i->...", velocity, velocity))[..., None]
            velocity *= self.max_speed / np.maximum(speed, self.max_speed)
        return velocity

    def __repr__(self) -> str:
        return (
            f"LinearAttractor({self.attractor.tolist()}, gain={self.gain}, "
            f"max_speed={self.max_speed})"
        )


class ConstantVelocity(VelocityField):
    """``f_b(x) = v`` everywhere [m/s]."""

    def __init__(self, velocity: Any):
        self.velocity = as_vector(velocity, "velocity")
        self.dimension = self.velocity.shape[0]

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self.velocity, x.shape).copy()

    def __repr__(self) -> str:
        return f"ConstantVelocity({self.velocity.tolist()})"


class RotatedLinear(VelocityField):
    """2-D ``f(x) = R(angle) (x_a - x)``, optionally normalised (discrete-time figure).

    Args:
        attractor: ``x_a`` [m], shape ``(2,)``.
        angle: Rotation angle [rad] (the paper's figure: ``R(pi/6)``).
        gain: Rate [1/s].
        speed: If given, the speed is set to ``speed`` wherever ``|x_a - x| > radius``
            and scaled linearly inside it (the authors' script: 5 m/s beyond 1 m).
        radius: Radius of the linear region [m].
    """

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
        self._matrix = np.array([[c, -s], [s, c]])

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        velocity = self.gain * (self.attractor - x) @ self._matrix.T
        if self.speed is not None:
            dist = np.linalg.norm(self.attractor - x, axis=-1, keepdims=True)
            norm = np.linalg.norm(velocity, axis=-1, keepdims=True)
            target = self.speed * np.minimum(dist / self.radius, 1.0)
            velocity = np.where(norm > 0, velocity * target / np.where(norm > 0, norm, 1), 0)
        return velocity


class CallableField(VelocityField):
    """Wrap any callable ``(..., N) -> (..., N)`` as a velocity field."""

    def __init__(self, function: Callable[[np.ndarray], Any], dimension: int | None = None):
        self.function = function
        self.dimension = dimension

    def evaluate(self, x: np.ndarray) -> np.ndarray:
        velocity = np.asarray(self.function(x), dtype=np.float64)
        if velocity.shape != x.shape:
            raise ShapeError(
                f"base: the callable returned shape {velocity.shape} for points of shape "
                f"{x.shape}; it must return one velocity per point"
            )
        return velocity


def as_velocity_field(field: Any) -> VelocityField:
    """``field`` itself if it is a :class:`VelocityField`, else a :class:`CallableField`."""
    if isinstance(field, VelocityField):
        return field
    if callable(field):
        return CallableField(field)
    raise ShapeError(f"base: expected a VelocityField or a callable, got {type(field).__name__}")
