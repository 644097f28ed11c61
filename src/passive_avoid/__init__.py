"""passive-avoid: passive obstacle-aware control to follow desired velocities.

Implements Huber, Trinca, Slotine, Billard, *Passive Obstacle-Aware Control to Follow
Desired Velocities*, RA-L 2024, for batches of agents in any dimension N >= 2. The package
layout follows the paper's block diagram: ``obstacles`` -> ``avoidance`` (desired velocity)
-> ``control`` (damping controllers) -> ``plants`` (the point mass, the ``Plant`` protocol)
and ``robots`` (the Franka Panda in MuJoCo); ``analysis`` holds the paper's guarantees as
functions and ``simulation`` closes the loop. The paper's experiments, the reports and the
command line live in ``passive_avoid.experiments``, which the library never imports.
"""

from importlib.metadata import PackageNotFoundError, version

from . import analysis, avoidance, control, exceptions, obstacles, plants, robots
from .analysis import check_discrete_stability, recommended_gains
from .avoidance import (
    ConstantVelocity,
    LinearAttractor,
    ModulationAvoider,
    RotatedLinear,
    VelocityField,
)
from .control import (
    DampingDiagnostics,
    ObstacleAwareController,
    VelocityPreservingController,
    orthonormal_basis,
)
from .exceptions import UnstableGainsError
from .obstacles import (
    Boundary,
    Capsule,
    Cuboid,
    Cylinder,
    Ellipsoid,
    HalfSpace,
    Obstacle,
    ObstacleGeometry,
    ObstacleSet,
    PointCloud,
    StarShape,
)
from .plants import PlantState, PointMass
from .simulation import Impulse, Trajectory, simulate

try:
    __version__ = version("passive-avoid")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+unknown"

__all__ = [
    "Boundary",
    "Capsule",
    "ConstantVelocity",
    "Cuboid",
    "Cylinder",
    "DampingDiagnostics",
    "Ellipsoid",
    "HalfSpace",
    "Impulse",
    "LinearAttractor",
    "ModulationAvoider",
    "Obstacle",
    "ObstacleAwareController",
    "ObstacleGeometry",
    "ObstacleSet",
    "PlantState",
    "PointCloud",
    "PointMass",
    "RotatedLinear",
    "StarShape",
    "Trajectory",
    "UnstableGainsError",
    "VelocityField",
    "VelocityPreservingController",
    "__version__",
    "analysis",
    "avoidance",
    "check_discrete_stability",
    "control",
    "exceptions",
    "obstacles",
    "orthonormal_basis",
    "plants",
    "recommended_gains",
    "robots",
    "simulate",
]
