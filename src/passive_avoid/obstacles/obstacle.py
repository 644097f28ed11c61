"""The obstacle abstraction (paper section "Obstacle Definition", eq:levelFunc).

An obstacle is star-shaped around its reference point ``x_r``: every ray from ``x_r``
crosses its (margin-inflated) surface once. Its distance function ``Gamma(x)`` is 0 at
``x_r``, 1 on the surface and grows with distance outside (eq:distance_function):

* outside: ``Gamma = 1 + (|x - x_r| - rho(u)) / R0``, ``u = (x - x_r) / |x - x_r|``,
  where ``rho(u)`` is the distance from ``x_r`` to the surface along ``u`` (the paper's
  ``|x - x_b|`` with ``x_b`` the boundary point on the ray);
* inside: ``Gamma = |x - x_r| / rho(u)`` (continuous; our reading for interior points).

Boxes use the exact Euclidean distance outside instead (see :class:`Cuboid`).

Units: positions [m], velocities [m/s], angular velocities [rad/s], ``R0`` [m].
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from .._core import evaluate_obstacles, layout
from .._validation import MAX_DIMENSION, as_float_array, as_scalar, as_vector
from ..exceptions import InvalidGeometryError, InvalidParameterError, ShapeError
from .motion import Motion
from .rotation import integrate_rotation, rotation_matrix

#: Supported range of every obstacle length (semi-axes, side lengths, radii, the inflated
#: sizes, ``R0``) [m]. Within it (and for coordinates up to ``MAX_MAGNITUDE``) Gamma, the
#: normals and the distances are finite: products such as ``rho^2 |grad rho| / d`` and
#: ``d / R0`` stay far from the float64 overflow. No robot scene comes near either end.
MIN_LENGTH = 1e-50
MAX_LENGTH = 1e50


def check_lengths(values: Any, name: str, what: str = "") -> None:
    """Raise :class:`InvalidGeometryError` unless every length lies in the supported range.

    ``what`` describes a derived length (e.g. the inflated semi-axes) in the message.
    """
    lengths = np.atleast_1d(np.asarray(values, dtype=np.float64))
    if np.all((lengths >= MIN_LENGTH) & (lengths <= MAX_LENGTH)):
        return
    subject = f"{name} ({what})" if what else name
    raise InvalidGeometryError(
        f"{subject}: must lie in [{MIN_LENGTH:.0e}, {MAX_LENGTH:.0e}] m, got "
        f"{np.array2string(lengths, precision=3)}"
    )


def packed_row(obstacle: Obstacle, out: np.ndarray | None = None) -> np.ndarray:
    """``obstacle`` as one row of the kernels' parameter array (``CompiledObstacles``),
    written into ``out`` if given."""
    n = obstacle.dimension
    rotation, reference, shape, scaling, linear, angular, size = layout(n)
    row = np.zeros(size) if out is None else out
    row[:n] = obstacle._center
    row[rotation:reference] = obstacle._rotation.reshape(-1)
    row[reference:shape] = obstacle._reference
    row[shape:scaling] = obstacle._shape_parameters()
    row[scaling] = obstacle._distance_scaling
    row[linear:angular] = obstacle._linear_velocity
    row[angular : angular + obstacle._angular_velocity.size] = obstacle._angular_velocity
    return row


def signed_distance_at(obstacle: Obstacle, point: np.ndarray) -> float:
    """The compiled kernel's signed distance of ``obstacle`` at the world ``point`` (for
    validating a shape's own definition, e.g. that its reference point lies inside)."""
    n = obstacle.dimension
    gamma, distance = np.empty((1, 1)), np.empty((1, 1))
    normal, ref_dir = np.empty((1, 1, n)), np.empty((1, 1, n))
    kinds = np.array([obstacle.kind], dtype=np.int64)
    params = packed_row(obstacle)[None, :]
    evaluate_obstacles(1, np.ascontiguousarray(point, dtype=np.float64)[None, :], kinds,
                       params, gamma, normal, ref_dir, distance)  # fmt: skip
    return float(distance[0, 0])


class Obstacle(ABC):
    """Base class of star-shaped obstacles.

    Args:
        center: Position of the obstacle's frame origin, shape ``(N,)`` [m].
        rotation: Orientation (see :func:`passive_avoid.obstacles.rotation.rotation_matrix`).
        margin: Safety margin added around the shape [m].
        reference_point: Reference point ``x_r`` in the obstacle's local frame (default:
            the center). Must lie strictly inside the inflated shape.
        distance_scaling: ``R0 > 0`` of eq:distance_function [m] (paper: 1).
        linear_velocity: Velocity of the obstacle, shape ``(N,)`` [m/s].
        angular_velocity: Angular velocity [rad/s]: a number in 2-D, a 3-vector in 3-D
            (world frame), about ``center``.
        motion: A prescribed path of the center (:mod:`passive_avoid.obstacles.motion`).
            ``center`` is then its anchor: the obstacle starts at ``center +
            motion.offset(0)`` with velocity ``motion.velocity(0)``, and
            :meth:`ObstacleSet.step` keeps it on the path. Not together with
            ``linear_velocity`` (the path gives the velocity).
    """

    #: Shape code used by the geometry kernel (``shapes.h`` in :mod:`passive_avoid._core`).
    kind: ClassVar[int]

    def __init__(
        self,
        center: Any,
        *,
        rotation: Any = None,
        margin: float = 0.0,
        reference_point: Any = None,
        distance_scaling: float = 1.0,
        linear_velocity: Any = None,
        angular_velocity: Any = None,
        motion: Motion | None = None,
    ) -> None:
        self._center = as_vector(center, "center")
        dimension = self._center.shape[0]
        if not 2 <= dimension <= MAX_DIMENSION:
            raise ShapeError(
                f"center: obstacles need 2 <= N <= {MAX_DIMENSION} dimensions, got N = {dimension}"
            )
        self._rotation = rotation_matrix(rotation, dimension)
        self._margin = as_scalar(margin, "margin")
        if not abs(self._margin) <= MAX_LENGTH:
            raise InvalidGeometryError(
                f"margin: |margin| must be <= {MAX_LENGTH:.0e} m, got {self._margin:.3g}"
            )
        self._distance_scaling = as_scalar(distance_scaling, "distance_scaling", positive=True)
        check_lengths(self._distance_scaling, "distance_scaling")
        self._reference = (
            np.zeros(dimension)
            if reference_point is None
            else as_vector(reference_point, "reference_point", dimension)
        )
        self._linear_velocity = (
            np.zeros(dimension)
            if linear_velocity is None
            else as_vector(linear_velocity, "linear_velocity", dimension)
        )
        self._angular_velocity = self._parse_angular_velocity(angular_velocity, dimension)
        self._motion, self._anchor = None, None
        if motion is not None:
            self._attach_motion(motion, linear_velocity is not None)

    def _attach_motion(self, motion: Any, has_velocity: bool) -> None:
        if not isinstance(motion, Motion):
            raise InvalidParameterError(
                f"motion: expected a Motion (passive_avoid.obstacles.motion), got "
                f"{type(motion).__name__}"
            )
        if motion.dimension != self.dimension:
            raise ShapeError(
                f"motion: the path is {motion.dimension}-D, the obstacle {self.dimension}-D"
            )
        if has_velocity:
            raise InvalidParameterError(
                "linear_velocity: conflicts with motion (the path gives the velocity)"
            )
        self._motion, self._anchor = motion, self._center
        self._center = self._anchor + motion.offset(0.0)
        self._linear_velocity = motion.velocity(0.0)

    @staticmethod
    def _parse_angular_velocity(value: Any, dimension: int) -> np.ndarray:
        if dimension not in (2, 3):
            if value is not None and np.any(as_float_array(value, "angular_velocity") != 0):
                raise InvalidParameterError("angular_velocity: only supported in 2-D and 3-D")
            return np.zeros(0)
        size = 1 if dimension == 2 else 3
        if value is None:
            return np.zeros(size)
        return as_vector(np.atleast_1d(value), "angular_velocity", size)

    @abstractmethod
    def _shape_parameters(self) -> np.ndarray:
        """The shape's parameters as packed for the geometry kernel, shape ``(N + 2,)``.

        Margins are already applied; lengths in metres.
        """

    # -- read-only properties (poses change only through ObstacleSet.step / set_pose) --
    @property
    def dimension(self) -> int:
        """Dimension N of the space."""
        return self._center.shape[0]

    @property
    def center(self) -> np.ndarray:
        """Origin of the local frame in world coordinates [m] (a copy)."""
        return self._center.copy()

    @property
    def rotation(self) -> np.ndarray:
        """Rotation matrix; its columns are the local axes in world coordinates (a copy)."""
        return self._rotation.copy()

    @property
    def margin(self) -> float:
        """Safety margin around the shape [m]."""
        return self._margin

    @property
    def distance_scaling(self) -> float:
        """``R0`` of eq:distance_function [m]."""
        return self._distance_scaling

    @property
    def reference_point(self) -> np.ndarray:
        """Reference point ``x_r`` in world coordinates [m]."""
        return self._center + self._rotation @ self._reference

    @property
    def local_reference_point(self) -> np.ndarray:
        """Reference point in the obstacle's local frame [m] (a copy)."""
        return self._reference.copy()

    @property
    def linear_velocity(self) -> np.ndarray:
        """Linear velocity [m/s] (a copy)."""
        return self._linear_velocity.copy()

    @property
    def angular_velocity(self) -> np.ndarray:
        """Angular velocity [rad/s]: shape (1,) in 2-D, (3,) in 3-D, (0,) otherwise."""
        return self._angular_velocity.copy()

    @property
    def motion(self) -> Motion | None:
        """The prescribed path of the center, or ``None``."""
        return self._motion

    @property
    def anchor(self) -> np.ndarray | None:
        """The point the path's offsets are measured from [m] (``None`` without a path)."""
        return None if self._anchor is None else self._anchor.copy()

    def center_at(self, t: Any) -> np.ndarray:
        """The center at time(s) ``t`` of the obstacle's path, ``(..., N)`` [m]; requires a
        :attr:`motion`."""
        if self._motion is None:
            raise InvalidParameterError("t: the obstacle has no motion; its center is fixed")
        return self._anchor + self._motion.offset(t)

    @property
    @abstractmethod
    def bounding_radius(self) -> float:
        """Radius of a ball about :attr:`center` that contains the inflated shape [m]."""

    @property
    def is_bounded(self) -> bool:
        """Whether the inflated shape is bounded (a :class:`Boundary` needs one)."""
        return math.isfinite(self.bounding_radius)

    @property
    def is_moving(self) -> bool:
        """Whether the obstacle has a path or a non-zero linear or angular velocity."""
        return bool(
            self._motion is not None
            or np.any(self._linear_velocity)
            or np.any(self._angular_velocity)
        )

    def _set_pose(self, center: np.ndarray, rotation: np.ndarray) -> None:
        self._center = center
        self._rotation = rotation

    def _advanced_pose(self, dt: float, time: float) -> tuple[np.ndarray, np.ndarray]:
        """The pose ``dt`` seconds on, ``time`` the set's clock after the step: on the path
        (exact) or by the velocity (explicit Euler); the rotation by the angular velocity."""
        if self._motion is not None:
            center = self._anchor + self._motion.offset(time)
        else:
            center = self._center + dt * self._linear_velocity
        rotation = self._rotation
        if np.any(self._angular_velocity):
            rotation = integrate_rotation(rotation, self._angular_velocity, dt)
        return center, rotation

    def __repr__(self) -> str:
        return f"{type(self).__name__}(center={self._center.tolist()}, margin={self._margin})"
