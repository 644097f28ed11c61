"""Point-cloud obstacles (a depth-camera scan, a lidar sweep, a sampled mesh)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._core import cloud_build, cloud_geometry
from .._validation import MAX_DIMENSION, as_float_array, as_scalar, as_vector
from ..exceptions import InvalidGeometryError, ShapeError
from .obstacle import MAX_LENGTH, Obstacle, check_lengths

#: Shape code of a point cloud: it has no packed shape block and is evaluated with its
#: k-d tree (`_core/cloud.h`), not by the per-shape geometry kernel.
CLOUD = -1


class PointCloud(Obstacle):
    """The union of balls of ``radius`` around ``points``, inflated by ``margin``.

    **Reading (point clouds).** With ``p*`` the nearest cloud point (a k-d tree of the
    compiled core, built once per scan; exact) and
    ``d = |x - p*| - radius - margin``: ``Gamma = 1 + d / R0`` outside (``d >= 0``) and
    ``1 / (1 - d / R0)`` inside a point's ball (continuous, positive, as for half-spaces);
    the normal is the direction from ``p*`` to ``x`` (from the reference point where
    ``x = p*``); ``distance`` is ``d``; the reference point is the cloud's centroid unless
    given. Gamma is continuous; the normal turns where the nearest point changes (by about
    the point spacing over the distance). The modulation needs ``r . n > 0``, which holds
    where the cloud is star-shaped about its reference point (as for every obstacle).

    The cloud moves rigidly with its pose (:meth:`ObstacleSet.set_pose`, velocities);
    :meth:`update` replaces the scan.

    Args:
        points: Cloud points [m], shape ``(P, N)``, P >= 1, finite.
        radius: Radius of each point's ball [m], >= 0.
        margin: Safety margin [m] (``radius + margin >= 0``).
        reference_point: In world coordinates [m] (default: the centroid).
        distance_scaling: ``R0`` [m].
        **kwargs: ``linear_velocity``, ``angular_velocity``.
    """

    kind = CLOUD

    def __init__(
        self,
        points: Any,
        *,
        radius: float = 0.0,
        margin: float = 0.0,
        reference_point: Any = None,
        distance_scaling: float = 1.0,
        **kwargs: Any,
    ) -> None:
        cloud = self._checked_points(points, None)
        if kwargs.pop("rotation", None) is not None:
            raise InvalidGeometryError("rotation: a point cloud is given in world coordinates")
        self._radius = as_scalar(radius, "radius", nonnegative=True)
        if self._radius > MAX_LENGTH:
            raise InvalidGeometryError(f"radius: must be <= {MAX_LENGTH:.0e} m")
        centroid = cloud.mean(axis=0)
        local_reference = None
        if reference_point is not None:
            local_reference = as_vector(reference_point, "reference_point", cloud.shape[1])
            local_reference = local_reference - centroid
        super().__init__(
            centroid,
            margin=margin,
            reference_point=local_reference,
            distance_scaling=distance_scaling,
            **kwargs,
        )
        if not self._radius + self.margin >= 0:
            raise InvalidGeometryError(
                f"margin: {self.margin} makes the points' balls empty (radius + margin < 0)"
            )
        self._given_reference = reference_point is not None
        self._set_points(cloud - centroid)

    @staticmethod
    def _checked_points(points: Any, dimension: int | None) -> np.ndarray:
        cloud = as_float_array(points, "points")
        if cloud.ndim != 2 or cloud.shape[0] == 0:
            raise InvalidGeometryError(
                f"points: expected a non-empty (P, N) array of points, got shape "
                f"{tuple(cloud.shape)}"
            )
        if not 2 <= cloud.shape[1] <= MAX_DIMENSION or dimension not in (None, cloud.shape[1]):
            raise ShapeError(
                f"points: expected points of dimension {dimension or '2..'}, got {cloud.shape[1]}"
            )
        if not np.all(np.abs(cloud) <= 1e150):
            raise InvalidGeometryError("points: contain NaN, infinite or huge values")
        return np.ascontiguousarray(cloud, dtype=np.float64)

    def _set_points(self, local: np.ndarray) -> None:
        tree = np.array(local, dtype=np.float64, order="C")
        self._split = np.empty(tree.shape[0], dtype=np.int64)
        cloud_build(tree, self._split)  # reorders the points into the tree
        self._points = tree
        self._extent = float(np.max(np.linalg.norm(local, axis=1)))
        check_lengths(max(self._extent, 1e-50), "points", "extent of the cloud")

    def update(self, points: Any) -> None:
        """Replace the scan by ``points`` (world coordinates, at the current pose): rebuilds
        the k-d tree; the reference point follows the new centroid unless one was given."""
        cloud = self._checked_points(points, self.dimension)
        local = (cloud - self._center) @ self._rotation
        if not self._given_reference:
            shift = local.mean(axis=0)
            self._center = self._center + self._rotation @ shift
            local = local - shift
        self._set_points(np.ascontiguousarray(local))

    @property
    def points(self) -> np.ndarray:
        """The cloud's points at the current pose (world coordinates) [m]."""
        return self._points @ self._rotation.T + self._center

    @property
    def radius(self) -> float:
        """Radius of each point's ball without margin [m]."""
        return self._radius

    @property
    def bounding_radius(self) -> float:
        return self._extent + self._radius + max(self.margin, 0.0)

    def _shape_parameters(self) -> np.ndarray:
        return np.zeros(self.dimension + 2)  # evaluated with the k-d tree, not packed

    def _write_geometry(self, xs, inflation, column, gamma, normal, ref_dir, distance) -> None:
        """Column ``column`` of a set's ``gamma (M, K)``, ``normal``, ``ref_dir`` ``(M, K,
        N)`` and ``distance (M, K)`` at the finite points ``xs (M, N)``; ``inflation``:
        ``(M,)`` radii or ``None``."""
        cloud_geometry(xs.shape[0], xs, self._points, self._split, self._center,
                       self._rotation, self._reference, self._radius + self.margin,
                       self._distance_scaling, column, gamma, normal, ref_dir, distance,
                       inflation)  # fmt: skip

    def __repr__(self) -> str:
        return (
            f"PointCloud({self._points.shape[0]} points, radius={self._radius}, "
            f"margin={self.margin})"
        )
