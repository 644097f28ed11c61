"""Avoidance dynamical system: base velocity fields and their modulation (paper sec. II-B)."""

from .base import (
    CallableField,
    ConstantVelocity,
    LinearAttractor,
    RotatedLinear,
    VelocityField,
    as_velocity_field,
)
from .modulation import ModulationAvoider

__all__ = [
    "CallableField",
    "ConstantVelocity",
    "LinearAttractor",
    "ModulationAvoider",
    "RotatedLinear",
    "VelocityField",
    "as_velocity_field",
]
