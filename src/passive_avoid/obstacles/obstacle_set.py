"""A set of obstacles evaluated together on batches of points."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Any, NamedTuple

import numpy as np

from .._validation import as_points, as_scalar, as_vector, check_finite, flat
from ..exceptions import InvalidParameterError, ShapeError
from ._kernel import evaluate_obstacles, obstacle_velocities
from ._layout import layout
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
        self._kinds = np.array([o.kind for o in self._obstacles], dtype=np.int64)
        size = layout(self._dimension)[-1]
        self._params = np.zeros((len(self._obstacles), size))
        for index, obstacle in enumerate(self._obstacles):
            self._pack(index, obstacle)
        self._moving = any(o.is_moving for o in self._obstacles)

    def _pack(self, index: int, obstacle: Obstacle) -> None:
        """Write ``obstacle`` into row ``index`` of the kernels' parameter array."""
        n = self._dimension
        rotation, reference, shape, scaling, linear, angular, _ = layout(n)
        row = self._params[index]
        row[:n] = obstacle._center
        row[rotation:reference] = obstacle._rotation.reshape(-1)
        row[reference:shape] = obstacle._reference
        row[shape:scaling] = obstacle._shape_parameters()
        row[scaling] = obstacle.distance_scaling
        row[linear:angular] = obstacle._linear_velocity
        row[angular : angular + obstacle._angular_velocity.size] = obstacle._angular_velocity

    @property
    def kernel_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(kinds (K,), parameters (K, P))`` as read by the compiled kernels."""
        return self._kinds, self._params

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
            bad = evaluate_obstacles(m, xs, self._kinds, self._params, gamma, normal, ref_dir,
                                     distance)  # fmt: skip
            if bad >= 0:
                check_finite(points, "x")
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
        xs = flat(points)
        out = np.zeros((xs.shape[0], k, n))
        if self._moving and xs.shape[0]:
            obstacle_velocities(xs.shape[0], xs, self._params, out)
        return out.reshape(*points.shape[:-1], k, n)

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
        self._pack(index, self._obstacles[index])
