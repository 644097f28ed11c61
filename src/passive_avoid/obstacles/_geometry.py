"""Per-point helpers shared by every star-shaped obstacle (JIT-compiled).

The kernels keep per-point vectors in the rows of one scratch array ``work (WORK_ROWS, N)``
and index arrays directly instead of slicing them: slices are reference-counted views,
and numba cannot prune those counts in branchy code (it made the geometry ten times
slower). Row names:
"""

from __future__ import annotations

import numpy as np

from .._jit import jit

#: Rows of the per-point scratch array ``work``; the world-frame results of an obstacle
#: evaluation are left in ``NORMAL`` and ``DIRECTION``.
LOCAL, U, G, G_LOCAL, POINT, OFFSET, NORMAL, DIRECTION = range(8)
WORK_ROWS = 8


@jit
def ray_gamma(work, distance, rho, scaling):
    """Gamma of eq:distance_function from the ray geometry; unit normal -> ``work[G_LOCAL]``.

    Reads the unit ray direction ``u = work[U]`` and the surface gradient ``g = work[G]``
    at the boundary point. Outside (``distance >= rho``): ``Gamma = 1 + (distance - rho)
    / R0`` with gradient ``(1 - rho/d) u + (rho/d) g / <g, u>``; inside: ``Gamma = d / rho``
    with gradient along ``g``. Both equal the surface normal on the surface, so the normal
    is continuous across it.
    """
    n = work.shape[1]
    gu = 0.0
    for i in range(n):
        gu += work[G, i] * work[U, i]
    if distance >= rho:
        gamma = 1.0 + (distance - rho) / scaling
        radial = 1.0 - rho / distance
        tangential = rho / (distance * gu)
        for i in range(n):
            work[G_LOCAL, i] = radial * work[U, i] + tangential * work[G, i]
    else:
        gamma = distance / rho
        for i in range(n):
            work[G_LOCAL, i] = work[G, i]
    normalize_row(work, G_LOCAL)
    return gamma


@jit
def normalize_row(array, row):
    """Scale ``array[row]`` to unit length in place (unchanged if it is zero)."""
    n = array.shape[1]
    norm2 = 0.0
    for i in range(n):
        norm2 += array[row, i] * array[row, i]
    if norm2 > 0.0:
        scale = 1.0 / np.sqrt(norm2)
        for i in range(n):
            array[row, i] *= scale
