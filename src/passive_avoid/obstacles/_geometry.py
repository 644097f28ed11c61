"""Per-point helpers shared by every star-shaped obstacle (JIT-compiled).

``rho`` is the distance from the reference point to the inflated surface along the unit
direction ``u``; ``g`` an outward (not necessarily unit) surface gradient at that boundary
point, expressed in the obstacle's local frame.
"""

from __future__ import annotations

import numpy as np

from .._jit import jit


@jit
def ray_gamma(distance, rho, u, g, scaling, normal):
    """Gamma and unit normal of eq:distance_function from the ray geometry.

    Outside (``distance >= rho``): ``Gamma = 1 + (distance - rho) / R0`` with gradient
    ``(1 - rho/d) u + (rho/d) g / <g, u>``; inside: ``Gamma = d / rho`` with gradient
    along ``g``. Both gradients equal the surface normal on the surface, so the normal
    is continuous across it. Writes the unit normal into ``normal``; returns Gamma.
    """
    n = u.shape[0]
    gu = 0.0
    for i in range(n):
        gu += g[i] * u[i]
    if distance >= rho:
        gamma = 1.0 + (distance - rho) / scaling
        radial = 1.0 - rho / distance
        tangential = rho / (distance * gu)
        for i in range(n):
            normal[i] = radial * u[i] + tangential * g[i]
    else:
        gamma = distance / rho
        for i in range(n):
            normal[i] = g[i]
    normalize(normal)
    return gamma


@jit
def normalize(vector):
    """Scale ``vector`` to unit length in place (left unchanged if it is zero)."""
    norm2 = 0.0
    for i in range(vector.shape[0]):
        norm2 += vector[i] * vector[i]
    if norm2 > 0.0:
        scale = 1.0 / np.sqrt(norm2)
        for i in range(vector.shape[0]):
            vector[i] *= scale
