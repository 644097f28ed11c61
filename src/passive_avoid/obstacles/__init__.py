"""Obstacles: distance function Gamma, normals and reference directions (paper sec. II-A)."""

from .cuboid import Cuboid
from .ellipsoid import Ellipsoid
from .obstacle import Obstacle
from .obstacle_set import CompiledObstacles, ObstacleGeometry, ObstacleSet
from .rotation import rotation_matrix
from .star_shape import StarShape

__all__ = [
    "CompiledObstacles",
    "Cuboid",
    "Ellipsoid",
    "Obstacle",
    "ObstacleGeometry",
    "ObstacleSet",
    "StarShape",
    "rotation_matrix",
]
