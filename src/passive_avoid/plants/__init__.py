"""Plants the controllers act on (paper sec. II-C, eq:robot_dynamics)."""

from .point_mass import INTEGRATORS, PlantState, PointMass

__all__ = ["INTEGRATORS", "PlantState", "PointMass"]
