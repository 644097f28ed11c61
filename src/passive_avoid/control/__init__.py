"""Passive damping controllers (paper sec. II-C and III)."""

from .basis import orthonormal_basis
from .cbf import CBFDiagnostics, CBFSafetyFilter, CBFStatus
from .controller import DampingController, DampingDiagnostics
from .energy_tank import EnergyTankController, TankDiagnostics
from .obstacle_aware import ObstacleAwareController
from .velocity_preserving import VelocityPreservingController

__all__ = [
    "CBFDiagnostics",
    "CBFSafetyFilter",
    "CBFStatus",
    "DampingController",
    "DampingDiagnostics",
    "EnergyTankController",
    "ObstacleAwareController",
    "TankDiagnostics",
    "VelocityPreservingController",
    "orthonormal_basis",
]
