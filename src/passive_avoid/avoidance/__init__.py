"""Avoidance dynamical system: base velocity fields and their modulation (paper sec. II-B)."""

from .._core import CONSTANT, LINEAR, ROTATED
from .base import (
    BuiltinField,
    CallableField,
    CompiledField,
    ConstantVelocity,
    LinearAttractor,
    RotatedLinear,
    VelocityField,
    as_velocity_field,
)
from .modulation import ModulationAvoider

__all__ = [
    "CONSTANT",
    "LINEAR",
    "ROTATED",
    "BuiltinField",
    "CallableField",
    "CompiledField",
    "ConstantVelocity",
    "LinearAttractor",
    "ModulationAvoider",
    "RotatedLinear",
    "VelocityField",
    "as_velocity_field",
]
