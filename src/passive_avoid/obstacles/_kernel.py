"""The geometry kernel: Gamma, normal, reference direction and distance of K obstacles.

One compiled loop evaluates every obstacle of an :class:`ObstacleSet` at every point; the
shape-specific ray geometry lives in each shape's module and is selected by the shape code
(``Obstacle.kind``).
"""

from __future__ import annotations

import numpy as np

from .._jit import batch_kernel, jit, prange
from ._geometry import normalize, ray_gamma
from .cuboid import CUBOID, rounded_box_boundary, rounded_box_distance, rounded_box_gradient
from .ellipsoid import ELLIPSOID, ellipsoid_boundary
from .star_shape import star_boundary

#: Rows of per-point scratch space used by :func:`evaluate_obstacle`.
WORK_ROWS = 6


@jit
def evaluate_obstacle(x, kind, center, rotation, reference, shape, scaling, work, normal, ref_dir):
    """Evaluate one obstacle at one point; returns ``(gamma, distance)``.

    Writes the unit outward normal ``grad Gamma / |grad Gamma|`` and the unit reference
    direction ``(x - x_r) / |x - x_r|`` (eq:modulated_ds) in world coordinates. At the
    reference point itself (``Gamma = 0``) the direction is the local first axis.
    """
    n = x.shape[0]
    local = work[0]
    u = work[1]
    g = work[2]
    g_local = work[3]
    point = work[4]
    offset = work[5]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += rotation[j, i] * (x[j] - center[j])
        local[i] = acc
    dist2 = 0.0
    for i in range(n):
        u[i] = local[i] - reference[i]
        dist2 += u[i] * u[i]
    dist = np.sqrt(dist2)
    if dist > 0.0:
        for i in range(n):
            u[i] /= dist
    else:
        for i in range(n):
            u[i] = 0.0
        u[0] = 1.0

    half = shape[:n]
    if kind == ELLIPSOID:
        rho = ellipsoid_boundary(u, reference, half, g)
    elif kind == CUBOID:
        rho = rounded_box_boundary(u, reference, half, shape[n], point, offset, g)
    else:
        rho = star_boundary(u, shape, g)

    if kind == CUBOID:
        signed = rounded_box_distance(local, half, shape[n], offset)
        if shape[n + 1] > 0.0 and signed > 0.0:
            gamma = 1.0 + signed / scaling
            rounded_box_gradient(local, half, offset, g_local)
        else:
            gamma = ray_gamma(dist, rho, u, g, scaling, g_local)
    else:
        signed = dist - rho
        gamma = ray_gamma(dist, rho, u, g, scaling, g_local)

    for i in range(n):
        acc_n = 0.0
        acc_r = 0.0
        for j in range(n):
            acc_n += rotation[i, j] * g_local[j]
            acc_r += rotation[i, j] * u[j]
        normal[i] = acc_n
        ref_dir[i] = acc_r
    normalize(normal)
    return gamma, signed


@batch_kernel
def evaluate_obstacles(
    points,
    kinds,
    centers,
    rotations,
    references,
    shapes,
    scalings,
    gamma,
    normal,
    ref_dir,
    distance,
):
    """Fill ``gamma (M, K)``, ``normal (M, K, N)``, ``ref_dir (M, K, N)``, ``distance``."""
    m, n = points.shape
    work = np.empty((m, WORK_ROWS, n))
    for p in prange(m):
        for k in range(kinds.shape[0]):
            gamma[p, k], distance[p, k] = evaluate_obstacle(
                points[p],
                kinds[k],
                centers[k],
                rotations[k],
                references[k],
                shapes[k],
                scalings[k],
                work[p],
                normal[p, k],
                ref_dir[p, k],
            )
