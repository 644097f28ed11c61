"""Passive damping controllers (paper sec. II-C and III)."""

from .basis import orthonormal_basis
from .controller import DampingController, DampingDiagnostics
from .obstacle_aware import ObstacleAwareController
from .velocity_preserving import VelocityPreservingController

__all__ = [
    "DampingController",
    "DampingDiagnostics",
    "ObstacleAwareController",
    "VelocityPreservingController",
    "orthonormal_basis",
]
