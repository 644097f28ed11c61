"""The geometry kernel: Gamma, normal, reference direction and distance of K obstacles.

:func:`evaluate_obstacle` is the single implementation of eq:distance_function and of the
normals for every shape; the shape-specific ray geometry lives in each shape's module and
is selected by the shape code (``Obstacle.kind``). The avoidance and controller kernels
call :func:`evaluate_point` directly (fused, no intermediate arrays).
"""

from __future__ import annotations

import numpy as np

from .._jit import CHUNK, batch_kernel, chunks, first_bad, jit, prange
from ._geometry import DIRECTION, G_LOCAL, LOCAL, NORMAL, OFFSET, WORK_ROWS, U, ray_gamma
from ._layout import body_velocity, layout, to_local, to_world
from .cuboid import CUBOID, rounded_box_boundary, rounded_box_distance
from .ellipsoid import ELLIPSOID, ellipsoid_boundary
from .star_shape import star_boundary


@jit
def evaluate_obstacle(points, p, kind, params, k, work, normal, normal_row, ref_dir, ref_row):
    """Evaluate obstacle ``k`` at the point ``points[p]``; returns ``(gamma, distance)``.

    Writes the unit outward normal ``grad Gamma / |grad Gamma|`` into
    ``normal[normal_row]`` and the unit reference direction
    ``(x - x_r) / |x - x_r|`` (eq:modulated_ds) into ``ref_dir[ref_row]``, in world
    coordinates. At the reference point itself
    (``Gamma = 0``) the direction is the local first axis. ``work`` is scratch
    ``(WORK_ROWS, N)``.
    """
    n = work.shape[1]
    rotation_at, reference_at, shape_at, scaling_at, _, _, _ = layout(n)
    scaling = params[k, scaling_at]
    to_local(points, p, params, k, rotation_at, work, LOCAL)
    dist2 = 0.0
    for i in range(n):
        work[U, i] = work[LOCAL, i] - params[k, reference_at + i]
        dist2 += work[U, i] * work[U, i]
    dist = np.sqrt(dist2)
    if dist > 0.0:
        inverse = 1.0 / dist
        for i in range(n):
            work[U, i] *= inverse
    else:
        for i in range(n):
            work[U, i] = 0.0
        work[U, 0] = 1.0

    if kind == CUBOID:
        signed = rounded_box_distance(work, LOCAL, params, k, shape_at)
        radius = params[k, shape_at + n]
        if params[k, shape_at + n + 1] > 0.0 and signed > 0.0:
            # Euclidean box outside: no ray geometry; the gradient is offset / |offset|
            # and |offset| = signed + radius (the point is outside the core box)
            gamma = 1.0 + signed / scaling
            inverse = 1.0 / (signed + radius)
            for i in range(n):
                work[G_LOCAL, i] = work[OFFSET, i] * inverse
        else:
            rho = rounded_box_boundary(work, params, k, reference_at, shape_at)
            gamma = ray_gamma(work, dist, rho, scaling)
    else:
        if kind == ELLIPSOID:
            rho = ellipsoid_boundary(work, params, k, reference_at, shape_at)
        else:
            rho = star_boundary(work, params, k, shape_at)
        signed = dist - rho
        gamma = ray_gamma(work, dist, rho, scaling)

    # both rows are unit vectors and R is orthonormal: no renormalisation needed
    to_world(work, G_LOCAL, params, k, rotation_at, normal, normal_row)
    to_world(work, U, params, k, rotation_at, ref_dir, ref_row)
    return gamma, signed


@jit
def geometry_scratch(n, k):
    """Scratch for :func:`evaluate_point`: ``(work, gamma, normal, ref_dir, distance,
    weights)``.

    The kernels allocate scratch once per chunk of points, each array on its own: the
    strides of a fresh ``(rows, n)`` array are known to the compiler (those of a reshaped
    view are not), which matters when ``n`` is a compile-time constant."""
    return (
        np.empty((WORK_ROWS, n)),
        np.empty(k),
        np.empty((k, n)),
        np.empty((k, n)),
        np.empty(k),
        np.empty(k),
    )


@jit
def evaluate_point(points, p, kinds, params, work, gamma, normal, ref_dir, distance):
    """All K obstacles at ``points[p]``: fills ``gamma (K)``, ``normal (K, N)``,
    ``ref_dir (K, N)`` and ``distance (K)``."""
    for k in range(kinds.shape[0]):
        gamma[k], distance[k] = evaluate_obstacle(
            points, p, kinds[k], params, k, work, normal, k, ref_dir, k
        )


@batch_kernel
def evaluate_obstacles(points, kinds, params, gamma, normal, ref_dir, distance):
    """Fill ``gamma (M, K)``, ``normal (M, K, N)``, ``ref_dir (M, K, N)``, ``distance``.

    Returns the index of the first non-finite coordinate of ``points``, or -1.
    """
    bad = first_bad(points)
    if bad >= 0:
        return bad
    m, n = points.shape
    for c in prange(chunks(m)):
        work = np.empty((WORK_ROWS, n))
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            for k in range(kinds.shape[0]):
                gamma[p, k], distance[p, k] = evaluate_obstacle(
                    points, p, kinds[k], params, k, work, work, NORMAL, work, DIRECTION
                )
                for i in range(n):
                    normal[p, k, i] = work[NORMAL, i]
                    ref_dir[p, k, i] = work[DIRECTION, i]
    return -1


@batch_kernel
def obstacle_velocities(points, params, out):
    """Body velocity of every obstacle at every point: ``out (M, K, N)``."""
    m, n = points.shape
    for c in prange(chunks(m)):
        velocity = np.empty((params.shape[0], n))
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            for k in range(params.shape[0]):
                body_velocity(points, p, params, k, velocity, k)
                for i in range(n):
                    out[p, k, i] = velocity[k, i]
