"""Prescribed obstacle motion: a path giving an obstacle's position and velocity at time t.

A :class:`Motion` describes where an obstacle's center is at time ``t`` relative to its
*anchor* (the ``center`` the obstacle was built with), and how fast it moves there:
``center(t) = anchor + offset(t)``, ``velocity(t) = d offset / dt``. An obstacle built with
``motion=...`` starts at ``anchor + offset(0)``; :meth:`ObstacleSet.step
<passive_avoid.obstacles.ObstacleSet.step>` advances the set's clock and places every such
obstacle on its path, with the path's velocity, so that the modulation (which avoids moving
obstacles in their own frame, eq:modulated_ds) and everything that steps the set
(:func:`~passive_avoid.simulate`, a robot's control loop) follow it without knowing the
kind of motion. Positions are exact at every time (not integrated step by step).

Three paths, each also a scene-file ``[obstacles.motion]`` table (``type`` = ``linear``,
``waypoints``, ``sinusoid``):

* :class:`LinearMotion`: constant velocity, at the anchor at time ``time``;
* :class:`WaypointMotion`: piecewise-linear through waypoints at given times (held before
  the first and after the last, or repeated);
* :class:`SinusoidalMotion`: ``amplitude sin(2 pi t / period + phase)`` about the anchor.

A motion moves the center only; an obstacle's angular velocity still turns it. Going
beyond the paper (which covers static obstacles): see ``docs/moving_obstacles.md``.

Units: times [s], offsets [m], velocities [m/s], phases [rad].
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from .._validation import as_flag, as_float_array, as_scalar, as_vector, check_finite
from ..exceptions import InvalidParameterError, ShapeError


def _times(t: Any) -> np.ndarray:
    """Times as a float64 array of any shape (a scalar gives a 0-d array), finite."""
    times = np.asarray(as_float_array(t, "t"), dtype=np.float64)
    check_finite(times, "t")
    return times


class Motion(ABC):
    """A path of an obstacle's center relative to its anchor (see the module docstring).

    Subclasses implement :meth:`_offset` and :meth:`_velocity` on flat time arrays; the
    public :meth:`offset` and :meth:`velocity` take a time or an array of times of any
    shape ``S`` and return ``S + (N,)``.
    """

    def __init__(self, dimension: int) -> None:
        self._dimension = int(dimension)

    @property
    def dimension(self) -> int:
        """Dimension N of the space."""
        return self._dimension

    def offset(self, t: Any) -> np.ndarray:
        """Displacement of the center from the anchor at time(s) ``t`` [m], ``(..., N)``."""
        times = _times(t)
        return self._offset(times.reshape(-1)).reshape(*times.shape, self._dimension)

    def velocity(self, t: Any) -> np.ndarray:
        """Velocity of the center at time(s) ``t`` [m/s], ``(..., N)``."""
        times = _times(t)
        return self._velocity(times.reshape(-1)).reshape(*times.shape, self._dimension)

    @property
    @abstractmethod
    def max_speed(self) -> float:
        """The largest speed along the path [m/s] (for bounds such as that of ``|f|``)."""

    @abstractmethod
    def _offset(self, t: np.ndarray) -> np.ndarray:
        """Offsets ``(T, N)`` at the flat times ``t (T,)``."""

    @abstractmethod
    def _velocity(self, t: np.ndarray) -> np.ndarray:
        """Velocities ``(T, N)`` at the flat times ``t (T,)``."""


class LinearMotion(Motion):
    """Constant velocity: ``offset(t) = velocity (t - time)``.

    Args:
        velocity: Velocity [m/s], shape ``(N,)``.
        time: Time at which the obstacle is at its anchor [s] (default 0: it starts there).
            A crossing scene puts the anchor where the obstacle crosses a path and ``time``
            when it does.
    """

    def __init__(self, velocity: Any, time: float = 0.0) -> None:
        self._velocity_vector = as_vector(velocity, "velocity")
        self._time = as_scalar(time, "time")
        super().__init__(self._velocity_vector.shape[0])

    @property
    def time(self) -> float:
        """Time at which the center is at the anchor [s]."""
        return self._time

    @property
    def max_speed(self) -> float:
        return float(np.linalg.norm(self._velocity_vector))

    def _offset(self, t: np.ndarray) -> np.ndarray:
        return (t - self._time)[:, None] * self._velocity_vector

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        return np.broadcast_to(self._velocity_vector, (t.shape[0], self._dimension)).copy()

    def __repr__(self) -> str:
        return f"LinearMotion(velocity={self._velocity_vector.tolist()}, time={self._time})"


class WaypointMotion(Motion):
    """Piecewise-linear through ``points`` (offsets from the anchor) at ``times``.

    Before the first time the obstacle waits at the first point and after the last at the
    last point (velocity 0), unless ``cyclic``: then the path repeats with period
    ``times[-1] - times[0]`` (and must end where it starts). The velocity is that of the
    segment a time lies in; at a waypoint, that of the segment starting there (it jumps:
    the path has corners).

    Args:
        times: Strictly increasing times [s], shape ``(W,)``, ``W >= 2``.
        points: Offsets of the center from the anchor [m], shape ``(W, N)``.
        cyclic: Repeat the path (see above).
    """

    def __init__(self, times: Any, points: Any, cyclic: bool = False) -> None:
        knots = as_vector(times, "times")
        if knots.shape[0] < 2:
            raise ShapeError(f"times: expected at least 2 waypoint times, got {knots.shape[0]}")
        if not np.all(np.diff(knots) > 0):
            raise InvalidParameterError(
                f"times: must be strictly increasing, got {knots.tolist()}"
            )
        path = np.array(as_float_array(points, "points"), dtype=np.float64)
        if path.ndim != 2 or path.shape[0] != knots.shape[0]:
            raise ShapeError(
                f"points: expected shape ({knots.shape[0]}, N), one offset per time, got "
                f"{tuple(path.shape)}"
            )
        check_finite(path, "points")
        self._cyclic = as_flag(cyclic, "cyclic")
        if self._cyclic and not np.array_equal(path[0], path[-1]):
            raise InvalidParameterError(
                f"points: a cyclic path must end where it starts, got {path[0].tolist()} and "
                f"{path[-1].tolist()}"
            )
        self._knots, self._points = knots, path
        self._slopes = np.diff(path, axis=0) / np.diff(knots)[:, None]
        super().__init__(path.shape[1])

    @property
    def times(self) -> np.ndarray:
        """Waypoint times [s] (a copy)."""
        return self._knots.copy()

    @property
    def points(self) -> np.ndarray:
        """Waypoint offsets [m] (a copy)."""
        return self._points.copy()

    @property
    def cyclic(self) -> bool:
        """Whether the path repeats."""
        return self._cyclic

    @property
    def max_speed(self) -> float:
        return float(np.max(np.linalg.norm(self._slopes, axis=-1)))

    def _local(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Times mapped into the path's span, their segment, and whether they are inside."""
        first, last = self._knots[0], self._knots[-1]
        if self._cyclic:
            t = first + np.mod(t - first, last - first)
        clipped = np.clip(t, first, last)
        segment = np.clip(
            np.searchsorted(self._knots, clipped, side="right") - 1, 0, len(self._knots) - 2
        )
        inside = (t >= first) & (t < last)
        return clipped, segment, inside

    def _offset(self, t: np.ndarray) -> np.ndarray:
        clipped, segment, _ = self._local(t)
        start = self._points[segment]
        return start + (clipped - self._knots[segment])[:, None] * self._slopes[segment]

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        _, segment, inside = self._local(t)
        return np.where(inside[:, None], self._slopes[segment], 0.0)

    def __repr__(self) -> str:
        return (
            f"WaypointMotion(times={self._knots.tolist()}, points={self._points.tolist()}, "
            f"cyclic={self._cyclic})"
        )


class SinusoidalMotion(Motion):
    """``offset(t) = amplitude sin(2 pi t / period + phase)``: back and forth along
    ``amplitude`` about the anchor, peak speed ``2 pi |amplitude| / period``.

    Args:
        amplitude: Largest displacement [m], shape ``(N,)``.
        period: Period [s], > 0.
        phase: Phase at ``t = 0`` [rad] (0: starts at the anchor, moving along
            ``amplitude``).
    """

    def __init__(self, amplitude: Any, period: float, phase: float = 0.0) -> None:
        self._amplitude = as_vector(amplitude, "amplitude")
        self._period = as_scalar(period, "period", positive=True)
        self._phase = as_scalar(phase, "phase")
        super().__init__(self._amplitude.shape[0])

    @property
    def amplitude(self) -> np.ndarray:
        """Amplitude [m] (a copy)."""
        return self._amplitude.copy()

    @property
    def period(self) -> float:
        """Period [s]."""
        return self._period

    @property
    def phase(self) -> float:
        """Phase at t = 0 [rad]."""
        return self._phase

    @property
    def max_speed(self) -> float:
        return float(2.0 * np.pi * np.linalg.norm(self._amplitude) / self._period)

    def _angle(self, t: np.ndarray) -> np.ndarray:
        return 2.0 * np.pi * t / self._period + self._phase

    def _offset(self, t: np.ndarray) -> np.ndarray:
        return np.sin(self._angle(t))[:, None] * self._amplitude

    def _velocity(self, t: np.ndarray) -> np.ndarray:
        rate = 2.0 * np.pi / self._period
        return (rate * np.cos(self._angle(t)))[:, None] * self._amplitude

    def __repr__(self) -> str:
        return (
            f"SinusoidalMotion(amplitude={self._amplitude.tolist()}, period={self._period}, "
            f"phase={self._phase})"
        )


__all__ = ["LinearMotion", "Motion", "SinusoidalMotion", "WaypointMotion"]
