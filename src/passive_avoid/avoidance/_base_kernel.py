"""Built-in base velocity fields as compiled per-point functions.

One implementation serves the fields' own ``evaluate`` and the fused avoidance kernel.
Parameter vectors (``params``):

* ``LINEAR``: ``[attractor (N), gain, max_speed (inf: uncapped)]``;
* ``CONSTANT``: ``[velocity (N)]``;
* ``ROTATED`` (2-D): ``[attractor (2), R00, R01, R10, R11, gain, speed (inf: none), radius]``.
"""

from __future__ import annotations

import numpy as np

from .._jit import batch_kernel, first_bad, jit, prange

#: The base velocity is given per point by the caller (any Python callable).
GIVEN = -1
LINEAR = 0
CONSTANT = 1
ROTATED = 2


@jit
def base_velocity(kind, params, points, p, out, row):
    """Write the base velocity ``f_b(x)`` [m/s] at ``x = points[p]`` into ``out[row]``."""
    n = out.shape[1]
    if kind == LINEAR:
        gain = params[n]
        cap = params[n + 1]
        norm2 = 0.0
        for i in range(n):
            out[row, i] = gain * (params[i] - points[p, i])
            norm2 += out[row, i] * out[row, i]
        if norm2 > cap * cap:
            scale = cap / np.sqrt(norm2)
            for i in range(n):
                out[row, i] *= scale
    elif kind == CONSTANT:
        for i in range(n):
            out[row, i] = params[i]
    else:
        dx = params[0] - points[p, 0]
        dy = params[1] - points[p, 1]
        gain = params[6]
        vx = gain * (params[2] * dx + params[3] * dy)
        vy = gain * (params[4] * dx + params[5] * dy)
        speed = params[7]
        if speed < np.inf:
            norm = np.sqrt(vx * vx + vy * vy)
            target = speed * min(np.sqrt(dx * dx + dy * dy) / params[8], 1.0)
            scale = target / norm if norm > 0.0 else 0.0
            vx *= scale
            vy *= scale
        out[row, 0] = vx
        out[row, 1] = vy


@batch_kernel
def base_velocities(kind, params, points, check, out):
    """Batch of :func:`base_velocity`; returns the first bad input index or -1."""
    if check:
        bad = first_bad(points)
        if bad >= 0:
            return bad
    for p in prange(points.shape[0]):
        base_velocity(kind, params, points, p, out, p)
    return -1
