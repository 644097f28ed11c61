"""Obstacles: distance function Gamma, normals and reference directions (paper sec. II-A),
and the shapes of real scenes (capsules, cylinders, half-spaces, boundaries, point clouds,
MuJoCo geoms; see ``docs/obstacles.md``) and their prescribed motion (``motion``: paths
that :meth:`ObstacleSet.step` follows; see ``docs/moving_obstacles.md``)."""

from .boundary import Boundary
from .capsule import Capsule
from .cuboid import Cuboid
from .cylinder import Cylinder
from .ellipsoid import Ellipsoid
from .half_space import HalfSpace
from .motion import LinearMotion, Motion, SinusoidalMotion, WaypointMotion
from .obstacle import Obstacle
from .obstacle_set import CompiledObstacles, ObstacleGeometry, ObstacleSet
from .point_cloud import PointCloud
from .rotation import rotation_matrix
from .star_shape import StarShape

__all__ = [
    "Boundary",
    "Capsule",
    "CompiledObstacles",
    "Cuboid",
    "Cylinder",
    "Ellipsoid",
    "HalfSpace",
    "LinearMotion",
    "Motion",
    "Obstacle",
    "ObstacleGeometry",
    "ObstacleSet",
    "PointCloud",
    "SinusoidalMotion",
    "StarShape",
    "WaypointMotion",
    "rotation_matrix",
]
