"""A set of obstacles evaluated together on batches of points."""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from typing import Any, NamedTuple

import numpy as np

from .._core import (
    MAX_MAGNITUDE,
    evaluate_obstacles,
    layout,
    obstacle_velocities,
    set_rows,
)
from .._validation import (
    MAX_DIMENSION,
    as_count,
    as_flag,
    as_float_array,
    as_points,
    as_scalar,
    as_vector,
    behaved,
    check_finite,
    describe,
    flat,
    read_only,
)
from ..exceptions import InvalidParameterError, NonFiniteError, ShapeError
from .obstacle import MAX_LENGTH, Obstacle, packed_row
from .point_cloud import PointCloud
from .rotation import rotation_matrix


def as_inflation(value: Any, batch: tuple[int, ...]) -> np.ndarray:
    """Per-point inflation radii [m] for points of batch shape ``batch``: a scalar or an
    array of shape ``batch``, finite, >= 0; returned flat ``(M,)``, behaved float64."""
    radii = as_float_array(value, "inflation")
    if radii.shape != batch:
        if radii.ndim != 0:
            raise ShapeError(
                f"inflation: expected a scalar or shape {batch} (one radius per point), got "
                f"{tuple(radii.shape)}"
            )
        radii = np.broadcast_to(radii, batch)
    radii = behaved(radii.reshape(-1))
    if not np.all((radii >= 0.0) & (radii <= MAX_LENGTH)):
        if not np.all(np.isfinite(radii)):
            raise NonFiniteError("inflation: contains NaN or infinite values")
        raise InvalidParameterError(
            f"inflation: radii must lie in [0, {MAX_LENGTH:.0e}] m, got min "
            f"{radii.min():.3g}, max {radii.max():.3g}"
        )
    return radii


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


class CompiledObstacles(NamedTuple):
    """An :class:`ObstacleSet` in the form the compiled kernels read.

    Attributes:
        kinds: Shape code of each obstacle (``Obstacle.kind``), shape ``(K,)``, int64.
        parameters: One packed row per obstacle, shape ``(K, P)``: ``[center (N) |
            rotation (N*N, row-major) | reference point (N, local) | shape (N + 2) | R0 |
            linear velocity (N) | angular velocity (3)]`` [m, m/s, rad/s]; the shape block
            is the shape's own (``Obstacle._shape_parameters``), margins applied.
        moving: Whether any obstacle has a velocity (the modulation then works in the
            obstacles' frames).
        dimension: N.
    """

    kinds: np.ndarray
    parameters: np.ndarray
    moving: bool
    dimension: int


class ObstacleSet:
    """K obstacles of one dimension N, evaluated all at once.

    An empty set is legal (pass ``dimension``): Gamma is then ``+inf`` everywhere
    (:meth:`min_gamma`) and there are no normals.

    Obstacle poses change only through :meth:`step` (integrate velocities) and
    :meth:`set_pose` (e.g. from motion capture), which keep the packed arrays that the
    kernels read in sync with the :class:`Obstacle` objects.
    """

    def __init__(
        self,
        obstacles: Iterable[Obstacle] = (),
        *,
        dimension: int | None = None,
        moving: bool | None = None,
    ):
        if isinstance(obstacles, Obstacle) or not isinstance(obstacles, Iterable):
            raise InvalidParameterError(
                f"obstacles: expected a sequence of Obstacle objects, got {describe(obstacles)}"
            )
        self._obstacles = list(obstacles)
        for index, obstacle in enumerate(self._obstacles):
            if not isinstance(obstacle, Obstacle):
                raise InvalidParameterError(
                    f"obstacles[{index}]: expected an Obstacle, got {type(obstacle).__name__}"
                )
        dims = {obstacle.dimension for obstacle in self._obstacles}
        if dimension is not None:
            dims.add(as_count(dimension, "dimension", minimum=None))
        if len(dims) > 1:
            raise ShapeError(f"obstacles: all obstacles must share one dimension, got {dims}")
        if not dims:
            raise ShapeError("dimension: an empty ObstacleSet needs dimension=N")
        self._dimension = dims.pop()
        if not 2 <= self._dimension <= MAX_DIMENSION:
            raise ShapeError(
                f"dimension: must be >= 2 and <= {MAX_DIMENSION}, got {self._dimension}"
            )
        for obstacle in self._obstacles:  # the clock starts at 0: paths at their start
            if obstacle.motion is not None:
                obstacle._set_pose(obstacle.center_at(0.0), obstacle._rotation)
                obstacle._linear_velocity = obstacle.motion.velocity(0.0)
        self._kinds = np.array([o.kind for o in self._obstacles], dtype=np.int64)
        size = layout(self._dimension)[-1]
        self._params = np.zeros((len(self._obstacles), size))
        for index, obstacle in enumerate(self._obstacles):
            self._pack(index, obstacle)
        self._moving = any(o.is_moving for o in self._obstacles)
        if moving is not None:
            self._moving = self._moving or as_flag(moving, "moving")
        self._linked: set[int] = set()  # obstacles whose pose arrays view their rows
        self._time = 0.0
        self._clouds = [(i, o) for i, o in enumerate(self._obstacles) if isinstance(o, PointCloud)]
        self._packed = np.array(
            [i for i, o in enumerate(self._obstacles) if not isinstance(o, PointCloud)],
            dtype=np.int64,
        )
        self._compiled = (
            None
            if self._clouds
            else CompiledObstacles(
                read_only(self._kinds), read_only(self._params), self._moving, self._dimension
            )
        )

    def _pack(self, index: int, obstacle: Obstacle) -> None:
        """Write ``obstacle`` into row ``index`` of the kernels' parameter array."""
        packed_row(obstacle, self._params[index])

    @property
    def compiled(self) -> CompiledObstacles | None:
        """The obstacles as the compiled kernels read them: read-only views of the set's own
        arrays, which :meth:`step`, :meth:`set_pose`, :meth:`set_poses` and
        :meth:`update_from_mujoco` update in place (one object for the set's lifetime: two
        parts share obstacles iff their forms are the same). ``None`` for a set with a
        :class:`~passive_avoid.obstacles.PointCloud` (evaluated with its k-d tree; the
        avoidance and the controllers then work on :meth:`evaluate`'s geometry)."""
        return self._compiled

    # -- container protocol ------------------------------------------------------------
    def __len__(self) -> int:
        return len(self._obstacles)

    def __iter__(self) -> Iterator[Obstacle]:
        return iter(self._obstacles)

    def __getitem__(self, index: int) -> Obstacle:
        return self._obstacles[index]

    def _index(self, index: Any) -> int:
        count = len(self._obstacles)
        position = as_count(index, "index", minimum=-count)
        if position >= count:
            raise InvalidParameterError(
                f"index: must be in -{count}..{count - 1} for {count} obstacles, got {position}"
            )
        return position % count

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
    def evaluate(self, x: Any, *, check: bool = True, inflation: Any = None) -> ObstacleGeometry:
        """Gamma, normals, reference directions and distances of all obstacles at ``x``.

        Args:
            x: Points, shape ``(..., N)`` [m].
            check: Kept for compatibility: shapes and dtypes are always validated, and the
                compiled kernel scans ``x`` for NaN/inf in the same pass (a comparison per
                value), so ``False`` no longer changes anything.
            inflation: Optional radius per point [m], shape ``(...)`` (or a scalar), >= 0:
                every obstacle is evaluated grown by the point's radius, i.e. for a sphere
                of that radius around the point (whole-arm control points). Exact for
                boxes, capsules, cylinders, half-spaces and point clouds (the distance
                minus the radius); ellipsoids and star shapes grow their semi-axes /
                radius by it (their margin's reading); a boundary's free space shrinks by
                it (see ``docs/obstacles.md``).
        """
        points = as_points(x, "x", self._dimension, check=False)
        radii = None if inflation is None else as_inflation(inflation, points.shape[:-1])
        return self._evaluate(points, radii)

    def _evaluate(
        self, points: np.ndarray, inflation: np.ndarray | None = None
    ) -> ObstacleGeometry:
        """``evaluate`` on validated points; ``inflation``: validated ``(M,)`` radii."""
        batch = points.shape[:-1]
        xs = flat(points)
        m, n, k = xs.shape[0], self._dimension, len(self._obstacles)
        gamma = np.empty((m, k))
        normal = np.empty((m, k, n))
        ref_dir = np.empty((m, k, n))
        distance = np.empty((m, k))
        if self._clouds and m:
            self._evaluate_mixed(xs, inflation, gamma, normal, ref_dir, distance)
        elif k and m:
            bad = evaluate_obstacles(m, xs, self._kinds, self._params, gamma, normal, ref_dir,
                                     distance, inflation)  # fmt: skip
            if bad >= 0:
                check_finite(points, "x")
        elif m:
            check_finite(xs, "x")  # no kernel runs: scan here
        return ObstacleGeometry(
            gamma.reshape(*batch, k),
            normal.reshape(*batch, k, n),
            ref_dir.reshape(*batch, k, n),
            distance.reshape(*batch, k),
        )

    def _evaluate_mixed(self, xs, inflation, gamma, normal, ref_dir, distance) -> None:
        """Compiled shapes by the kernel, point clouds by their k-d trees, in set order."""
        check_finite(xs, "x")
        packed = self._packed
        if packed.size:
            m, n = xs.shape
            part = [np.empty((m, packed.size)), np.empty((m, packed.size, n))]
            part += [np.empty((m, packed.size, n)), np.empty((m, packed.size))]
            evaluate_obstacles(m, xs, self._kinds[packed], self._params[packed], part[0],
                               part[1], part[2], part[3], inflation)  # fmt: skip
            gamma[:, packed], normal[:, packed] = part[0], part[1]
            ref_dir[:, packed], distance[:, packed] = part[2], part[3]
        for index, cloud in self._clouds:
            cloud._write_geometry(xs, inflation, index, gamma, normal, ref_dir, distance)

    def _geometry_rows(
        self, geometry: Any, batch: tuple[int, ...], check: bool
    ) -> ObstacleGeometry:
        """A caller's ``geometry`` (``self.evaluate(x)`` for ``x`` of batch shape ``batch``)
        validated and flattened to behaved float64 ``(M, K)`` and ``(M, K, N)`` arrays."""
        k, n = len(self._obstacles), self._dimension
        m = math.prod(batch)
        rows = []
        for label, tail in (("gamma", (k,)), ("normal", (k, n)), ("reference_direction", (k, n))):
            value = getattr(geometry, label, None)
            if value is None:
                raise ShapeError(
                    "geometry: expected the ObstacleGeometry of obstacles.evaluate(x), got "
                    f"{describe(geometry)}"
                )
            array = as_float_array(value, f"geometry.{label}")
            if array.shape != (*batch, *tail):
                raise ShapeError(
                    f"geometry.{label}: expected shape {(*batch, *tail)} for x of batch shape "
                    f"{batch} and {k} obstacles in {n}-D, got {tuple(array.shape)}"
                )
            if check and array.size and not np.isfinite(array).all():
                raise NonFiniteError(f"geometry.{label}: contains NaN or infinite values")
            rows.append(behaved(array.reshape(m, *tail)))
        return ObstacleGeometry(rows[0], rows[1], rows[2], getattr(geometry, "distance", None))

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
    @property
    def time(self) -> float:
        """The set's clock [s]: the sum of the ``dt`` of every :meth:`step` (0 at
        construction). Obstacles with a :attr:`~Obstacle.motion` sit on their path at this
        time."""
        return self._time

    def step(self, dt: float) -> None:
        """Advance the clock by ``dt`` seconds and every moving obstacle with it: an
        obstacle with a :attr:`~Obstacle.motion` to its path's pose and velocity at the new
        time (exact), any other by its velocity (explicit Euler); rotations by the angular
        velocities. Poses set in between (:meth:`set_pose`) are overridden by a path."""
        dt = as_scalar(dt, "dt", nonnegative=True)
        time = self._time + dt
        poses = {}
        for index, obstacle in enumerate(self._obstacles):
            if obstacle.is_moving:
                center, rotation = obstacle._advanced_pose(dt, time)
                if not np.all(np.abs(center) <= MAX_MAGNITUDE):
                    raise NonFiniteError(
                        f"dt: advancing obstacle {index} by dt = {dt:.3g} s moves its center "
                        f"beyond the supported magnitude {MAX_MAGNITUDE:.0e}"
                    )
                poses[index] = center, rotation
        for index, (center, rotation) in poses.items():  # all or nothing
            motion = self._obstacles[index].motion
            if motion is not None:
                self._obstacles[index]._linear_velocity = motion.velocity(time)
            self._store_pose(index, center, rotation)
        self._time = time

    def set_pose(self, index: int, center: Any = None, rotation: Any = None) -> None:
        """Move obstacle ``index`` to a new pose (``None`` keeps that part)."""
        index = self._index(index)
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
        self._linked.discard(index)
        self._pack(index, self._obstacles[index])

    def set_poses(
        self,
        indices: Any,
        centers: Any,
        rotations: Any = None,
        linear_velocities: Any = None,
        angular_velocities: Any = None,
    ) -> None:
        """Set the poses (and velocities) of several obstacles at once, for a tracker
        (motion capture, perception) that streams poses each control step.

        Only shapes and finiteness are checked, not the geometry (each shape was validated
        at construction and a pose cannot make it degenerate): rotations must be proper
        rotation matrices (not re-checked). The obstacle objects see the new poses.

        Args:
            indices: Obstacle indices, shape ``(R,)``.
            centers: New centers (frame origins) [m], ``(R, N)``.
            rotations: New rotation matrices ``(R, N, N)`` (``None``: unchanged).
            linear_velocities: ``(R, N)`` [m/s] (``None``: unchanged). Velocities are used
                by the kernels only if the set is moving (``is_moving``; pass
                ``moving=True`` at construction for a set whose velocities come later).
            angular_velocities: ``(R, 1)`` in 2-D, ``(R, 3)`` in 3-D [rad/s].
        """
        n = self._dimension
        rows = np.asarray(indices)
        if rows.ndim != 1 or rows.dtype.kind not in "iu":
            raise ShapeError(
                f"indices: expected a 1-D array of obstacle indices, got {describe(indices)}"
            )
        count = len(self._obstacles)
        if rows.size and (rows.min() < -count or rows.max() >= count):
            raise InvalidParameterError(f"indices: must be in -{count}..{count - 1}")
        rows = np.ascontiguousarray(rows % max(count, 1), dtype=np.int64)
        r = rows.size
        parts = []
        for value, name, tail in (
            (centers, "centers", (n,)),
            (rotations, "rotations", (n, n)),
            (linear_velocities, "linear_velocities", (n,)),
            (angular_velocities, "angular_velocities", (1 if n == 2 else 3,)),
        ):
            if value is None:
                parts.append(np.zeros((0, int(np.prod(tail)))))
                continue
            array = as_float_array(value, name)
            if array.shape != (r, *tail):
                raise ShapeError(f"{name}: expected shape {(r, *tail)}, got {tuple(array.shape)}")
            check_finite(array, name)
            parts.append(behaved(array.reshape(r, -1)))
        if angular_velocities is not None and n > 3:
            raise InvalidParameterError("angular_velocities: only supported in 2-D and 3-D")
        self._link_rows(rows)
        set_rows(self._params, rows, *parts)

    def _link_rows(self, rows: np.ndarray) -> None:
        """Make the obstacles of ``rows`` read their pose and velocities from the packed rows
        (views), so that poses written into the rows are theirs without a copy."""
        linked = self._linked
        n = self._dimension
        rotation, reference, _, _, linear, angular, _ = layout(n)
        for index in rows.tolist():
            if index in linked:
                continue
            obstacle, row = self._obstacles[index], self._params[index]
            obstacle._center = row[:n]
            obstacle._rotation = row[rotation:reference].reshape(n, n)
            obstacle._linear_velocity = row[linear:angular]
            obstacle._angular_velocity = row[angular : angular + obstacle._angular_velocity.size]
            linked.add(index)

    @classmethod
    def from_mujoco(
        cls,
        model: Any,
        data: Any,
        *,
        geoms: Any = None,
        bodies: Any = None,
        robot: str | None = None,
        margin: float = 0.0,
        distance_scaling: float = 1.0,
    ) -> ObstacleSet:
        """Obstacles from the geoms of a MuJoCo scene at their current poses; see
        :func:`passive_avoid.obstacles.mujoco.from_mujoco` (imports MuJoCo only when
        called)."""
        from .mujoco import from_mujoco

        return from_mujoco(
            model, data, geoms=geoms, bodies=bodies, robot=robot, margin=margin,
            distance_scaling=distance_scaling,
        )  # fmt: skip

    def update_from_mujoco(self, data: Any) -> None:
        """Refresh the poses and velocities of the moving geoms of a set made by
        :meth:`from_mujoco` from MuJoCo's ``data`` (after ``mj_forward``/``mj_step1``):
        one compiled call, no re-validation."""
        source = getattr(self, "_mujoco", None)
        if source is None:
            raise InvalidParameterError(
                "obstacles: update_from_mujoco needs a set made by ObstacleSet.from_mujoco"
            )
        source.update(self, data)
