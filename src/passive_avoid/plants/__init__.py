"""Plants the controllers act on (paper sec. II-C, eq:robot_dynamics)."""

from .point_mass import INTEGRATORS, PlantState, PointMass
from .protocol import POINT_MASS, CompiledPlant, Plant

__all__ = ["INTEGRATORS", "POINT_MASS", "CompiledPlant", "Plant", "PlantState", "PointMass"]
