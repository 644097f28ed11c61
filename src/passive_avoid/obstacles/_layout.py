"""Packed layout of one obstacle's parameters (one row of ``ObstacleSet`` parameters).

``[center (N) | rotation (N*N, row-major) | reference (N, local) | shape (N + 2) |
R0 (1) | linear velocity (N) | angular velocity (3; 2-D uses the first)]``.
Kernels receive all obstacles as ``kinds (K,)`` and ``parameters (K, P)``.
"""

from __future__ import annotations

from .._jit import jit


@jit
def layout(n):
    """Offsets ``(rotation, reference, shape, scaling, linear, angular, size)`` for N = n."""
    rotation = n
    reference = rotation + n * n
    shape = reference + n
    scaling = shape + n + 2
    linear = scaling + 1
    angular = linear + n
    return rotation, reference, shape, scaling, linear, angular, angular + 3


@jit
def to_local(points, p, params, k, rotation_at, work, row):
    """``work[row] = R^T (x - c)`` for the point ``points[p]`` and obstacle ``k``."""
    n = work.shape[1]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += params[k, rotation_at + j * n + i] * (points[p, j] - params[k, j])
        work[row, i] = acc


@jit
def to_world(work, row, params, k, rotation_at, out, out_row):
    """``out[out_row] = R work[row]`` (a direction from obstacle ``k``'s frame to world)."""
    n = work.shape[1]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += params[k, rotation_at + i * n + j] * work[row, j]
        out[out_row, i] = acc


@jit
def body_velocity(points, p, params, k, out, out_row):
    """Velocity of obstacle ``k``'s body at ``x = points[p]``: ``v + omega x (x - c)``."""
    n = out.shape[1]
    _, _, _, _, linear, angular, _ = layout(n)
    for i in range(n):
        out[out_row, i] = params[k, linear + i]
    if n == 2:
        omega = params[k, angular]
        out[out_row, 0] -= omega * (points[p, 1] - params[k, 1])
        out[out_row, 1] += omega * (points[p, 0] - params[k, 0])
    elif n == 3:
        wx, wy, wz = params[k, angular], params[k, angular + 1], params[k, angular + 2]
        rx = points[p, 0] - params[k, 0]
        ry = points[p, 1] - params[k, 1]
        rz = points[p, 2] - params[k, 2]
        out[out_row, 0] += wy * rz - wz * ry
        out[out_row, 1] += wz * rx - wx * rz
        out[out_row, 2] += wx * ry - wy * rx
