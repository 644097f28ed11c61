"""Point-cloud obstacles (a depth-camera scan, a lidar sweep, a sampled mesh)."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from .._core import PARALLEL_THRESHOLD
from .._validation import MAX_DIMENSION, as_float_array, as_scalar, as_vector
from ..exceptions import InvalidGeometryError, ShapeError
from .obstacle import MAX_LENGTH, Obstacle, check_lengths

#: Shape code of a point cloud: it has no packed shape block and is evaluated with its
#: KD-tree, not by the compiled geometry kernel.
CLOUD = -1


class PointCloud(Obstacle):
    """The union of balls of ``radius`` around ``points``, inflated by ``margin``.

    **Reading (point clouds).** With ``p*`` the nearest cloud point (a KD-tree,
    :class:`scipy.spatial.cKDTree`, built once per scan) and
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
        self._points = local
        self._tree = cKDTree(local)
        self._extent = float(np.max(np.linalg.norm(local, axis=1)))
        check_lengths(max(self._extent, 1e-50), "points", "extent of the cloud")

    def update(self, points: Any) -> None:
        """Replace the scan by ``points`` (world coordinates, at the current pose): rebuilds
        the KD-tree; the reference point follows the new centroid unless one was given."""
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
        return np.zeros(self.dimension + 2)  # evaluated with the KD-tree, not packed

    def _geometry(
        self, xs: np.ndarray, inflation: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(gamma (M,), normal (M, N), reference_direction (M, N), distance (M,))``."""
        local = xs - self._center
        if not self._rotation_is_identity():
            local = local @ self._rotation
        workers = -1 if xs.shape[0] >= PARALLEL_THRESHOLD else 1
        nearest, index = self._tree.query(local, workers=workers)
        offset = local - self._points[index]
        reference = local - self._reference
        ref_norm = np.sqrt(np.einsum("ij,ij->i", reference, reference))
        ref_dir = _unit_rows(reference, ref_norm)
        normal = np.where((nearest > 0.0)[:, None], offset, ref_dir)
        normal = _unit_rows(normal, np.where(nearest > 0.0, nearest, 1.0))
        distance = nearest - (self._radius + self.margin)
        if inflation is not None:
            distance = distance - inflation
        scaled = distance / self._distance_scaling
        gamma = np.where(scaled >= 0.0, 1.0 + scaled, 1.0 / (1.0 - np.minimum(scaled, 0.0)))
        if not self._rotation_is_identity():
            normal = normal @ self._rotation.T
            ref_dir = ref_dir @ self._rotation.T
        return gamma, normal, ref_dir, distance

    def _rotation_is_identity(self) -> bool:
        return bool(np.array_equal(self._rotation, np.eye(self.dimension)))

    def __repr__(self) -> str:
        return (
            f"PointCloud({self._points.shape[0]} points, radius={self._radius}, "
            f"margin={self.margin})"
        )


def _unit_rows(vectors: np.ndarray, norms: np.ndarray) -> np.ndarray:
    """Rows divided by their norms; a zero row becomes the first axis."""
    out = np.divide(vectors, norms[:, None], out=np.zeros_like(vectors), where=norms[:, None] > 0)
    out[norms == 0, 0] = 1.0
    return out
