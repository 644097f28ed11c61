"""A set of obstacles evaluated together on batches of points."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any, NamedTuple

import numpy as np

from .._validation import as_points, as_scalar, as_vector, flat
from ..exceptions import InvalidParameterError, ShapeError
from ._kernel import evaluate_obstacles
from .obstacle import Obstacle
from .rotation import rotation_matrix


class ObstacleGeometry(NamedTuple):
    """Every obstacle evaluated at a batch of points ``x`` of shape ``(..., N)``.

    Attributes:
        gamma: Distance function Gamma_o (eq:distance_function), shape ``(..., K)``.
        normal: Unit outward normals n_o, shape ``(..., K, N)``.
        reference_direction: Unit reference directions r_o (eq:modulated_ds),
            shape ``(..., K, N)``.
        distance: Signed distance to the inflated surface [m], negative inside,
            shape ``(..., K)``.
    """

    gamma: np.ndarray
    normal: np.ndarray
    reference_direction: np.ndarray
    distance: np.ndarray


class ObstacleSet:
    """K obstacles of one dimension N, evaluated all at once.

    An empty set is legal (pass ``dimension``): Gamma is then ``+inf`` everywhere
    (:meth:`min_gamma`) and there are no normals.

    Obstacle poses change only through :meth:`step` (integrate velocities) and
    :meth:`set_pose` (e.g. from motion capture), which keep the packed arrays that the
    kernels read in sync with the :class:`Obstacle` objects.
    """

    def __init__(self, obstacles: Sequence[Obstacle] = (), *, dimension: int | None = None):
        self._obstacles = list(obstacles)
        for index, obstacle in enumerate(self._obstacles):
            if not isinstance(obstacle, Obstacle):
                raise InvalidParameterError(
                    f"obstacles[{index}]: expected an Obstacle, got {type(obstacle).__name__}"
                )
        dims = {obstacle.dimension for obstacle in self._obstacles}
        if dimension is not None:
            dims.add(int(dimension))
        if len(dims) > 1:
            raise ShapeError(f"obstacles: all obstacles must share one dimension, got {dims}")
        if not dims:
            raise ShapeError("dimension: an empty ObstacleSet needs dimension=N")
        self._dimension = dims.pop()
        if self._dimension < 2:
            raise ShapeError(f"dimension: must be >= 2, got {self._dimension}")
        k, n = len(self._obstacles), self._dimension
        self._kinds = np.array([o.kind for o in self._obstacles], dtype=np.int64)
        self._centers = np.array([o._center for o in self._obstacles]).reshape(k, n)
        self._rotations = np.array([o._rotation for o in self._obstacles]).reshape(k, n, n)
        self._references = np.array([o._reference for o in self._obstacles]).reshape(k, n)
        self._shapes = np.array([o._shape_parameters() for o in self._obstacles]).reshape(k, n + 2)
        self._scalings = np.array([o.distance_scaling for o in self._obstacles]).reshape(k)
        self._moving = any(o.is_moving for o in self._obstacles)

    # -- container protocol ------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._obstacles)

    def __iter__(self) -> Iterator[Obstacle]:
        return iter(self._obstacles)

    def __getitem__(self, index: int) -> Obstacle:
        return self._obstacles[index]

    def __repr__(self) -> str:
        return f"ObstacleSet({self._obstacles!r}, dimension={self._dimension})"

    @property
    def dimension(self) -> int:
        """Dimension N of the space."""
        return self._dimension

    @property
    def is_moving(self) -> bool:
        """Whether any obstacle has a non-zero velocity."""
        return self._moving

    # -- evaluation --------------------------------------------------------------------
    def evaluate(self, x: Any, *, check: bool = True) -> ObstacleGeometry:
        """Gamma, normals, reference directions and distances of all obstacles at ``x``.

        Args:
            x: Points, shape ``(..., N)`` [m].
            check: Validate ``x`` (finite, right shape). ``False`` skips the finiteness
                scan (for hot loops whose inputs are known to be valid).
        """
        points = as_points(x, "x", self._dimension, check=check)
        return self._evaluate(points)

    def _evaluate(self, points: np.ndarray) -> ObstacleGeometry:
        batch = points.shape[:-1]
        xs = flat(points)
        m, n, k = xs.shape[0], self._dimension, len(self._obstacles)
        gamma = np.empty((m, k))
        normal = np.empty((m, k, n))
        ref_dir = np.empty((m, k, n))
        distance = np.empty((m, k))
        if k and m:
            evaluate_obstacles(
                m,
                xs,
                self._kinds,
                self._centers,
                self._rotations,
                self._references,
                self._shapes,
                self._scalings,
                gamma,
                normal,
                ref_dir,
                distance,
            )
        return ObstacleGeometry(
            gamma.reshape(*batch, k),
            normal.reshape(*batch, k, n),
            ref_dir.reshape(*batch, k, n),
            distance.reshape(*batch, k),
        )

    def gamma(self, x: Any) -> np.ndarray:
        """Gamma of every obstacle (eq:distance_function), shape ``(..., K)``."""
        return self.evaluate(x).gamma

    def normal(self, x: Any) -> np.ndarray:
        """Unit outward normals ``grad Gamma / |grad Gamma|``, shape ``(..., K, N)``."""
        return self.evaluate(x).normal

    def reference_direction(self, x: Any) -> np.ndarray:
        """Unit directions from each reference point, shape ``(..., K, N)``."""
        return self.evaluate(x).reference_direction

    def distance(self, x: Any) -> np.ndarray:
        """Signed distance to each inflated surface [m], shape ``(..., K)``."""
        return self.evaluate(x).distance

    def min_gamma(self, x: Any) -> np.ndarray:
        """``min_o Gamma_o`` (eq:weight_function), shape ``(...)``; ``+inf`` if empty."""
        return np.min(self.evaluate(x).gamma, axis=-1, initial=np.inf)

    def min_distance(self, x: Any) -> np.ndarray:
        """Signed distance to the closest inflated surface [m]; ``+inf`` if empty."""
        return np.min(self.evaluate(x).distance, axis=-1, initial=np.inf)

    def velocity(self, x: Any) -> np.ndarray:
        """Velocity of each obstacle's body at ``x`` [m/s], shape ``(..., K, N)``.

        ``v_o + omega_o x (x - c_o)`` (2-D: ``omega (-dy, dx)``).
        """
        points = as_points(x, "x", self._dimension)
        return self._velocity(points)

    def _velocity(self, points: np.ndarray) -> np.ndarray:
        k, n = len(self._obstacles), self._dimension
        out = np.zeros((*points.shape[:-1], k, n))
        for index, obstacle in enumerate(self._obstacles):
            if not obstacle.is_moving:
                continue
            out[..., index, :] = obstacle._linear_velocity
            omega = obstacle._angular_velocity
            if omega.size and np.any(omega):
                rel = points - obstacle._center
                if n == 2:
                    out[..., index, 0] -= omega[0] * rel[..., 1]
                    out[..., index, 1] += omega[0] * rel[..., 0]
                else:
                    out[..., index, :] += np.cross(omega, rel)
        return out

    # -- motion ------------------------------------------------------------------------
    def step(self, dt: float) -> None:
        """Advance every moving obstacle by its velocity over ``dt`` seconds."""
        dt = as_scalar(dt, "dt", nonnegative=True)
        for index, obstacle in enumerate(self._obstacles):
            if obstacle.is_moving:
                self._store_pose(index, *obstacle._advanced_pose(dt))

    def set_pose(self, index: int, center: Any = None, rotation: Any = None) -> None:
        """Move obstacle ``index`` to a new pose (``None`` keeps that part)."""
        obstacle = self._obstacles[index]
        new_center = (
            obstacle._center if center is None else as_vector(center, "center", self.dimension)
        )
        new_rotation = (
            obstacle._rotation if rotation is None else rotation_matrix(rotation, self.dimension)
        )
        self._store_pose(index, new_center, new_rotation)

    def _store_pose(self, index: int, center: np.ndarray, rotation: np.ndarray) -> None:
        self._obstacles[index]._set_pose(center, rotation)
        self._centers[index] = center
        self._rotations[index] = rotation
