"""Analysis: energy and passivity, discrete-time bound, collision bound (paper sec. III-V),
and the bound of the desired velocity around moving obstacles."""

from .collision import collision_free_impact_speed, stopping_distance
from .desired_velocity import desired_speed_bound
from .discrete import (
    DiscreteStability,
    RecommendedGains,
    check_discrete_stability,
    discrete_stability,
    discrete_stability_bound,
    recommended_gains,
    smallest_mass,
    velocity_error_eigenvalues,
)
from .energy import (
    NonPassiveRegion,
    energy_rate,
    kinetic_energy,
    non_passive_region,
    passivity_margin,
)

__all__ = [
    "DiscreteStability",
    "NonPassiveRegion",
    "RecommendedGains",
    "check_discrete_stability",
    "collision_free_impact_speed",
    "desired_speed_bound",
    "discrete_stability",
    "discrete_stability_bound",
    "energy_rate",
    "kinetic_energy",
    "non_passive_region",
    "passivity_margin",
    "recommended_gains",
    "smallest_mass",
    "stopping_distance",
    "velocity_error_eigenvalues",
]
