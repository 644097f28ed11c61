"""Modulation of a velocity around K obstacles (eq:modulated_ds, eq:eigenvalues).

Per obstacle: ``f_o = E diag(lambda_r, lambda_e, ...) E^{-1} (f_b - v_o) + v_o`` with
``E = [r, e_1 .. e_{N-1}]``, ``e_i`` spanning the plane normal to ``n``. No basis is built:
``f_b - v_o = alpha r + t`` with ``t . n = 0`` gives ``alpha = (f . n) / (r . n)``, so
``f_o = lambda_r alpha r + lambda_e t + v_o`` in any dimension.

Several obstacles are combined as in Huber et al. 2019 (the paper's [huber2019avoidance]):
weights ``w_o ∝ 1 / (Gamma_o - 1)`` (all weight on obstacles with ``Gamma <= 1``), magnitude
``sum w_o |f_o|``, direction the weighted mean in direction space (log map at ``f_b``'s
direction, weighted sum, exp map).
"""

from __future__ import annotations

import numpy as np

from .._jit import batch_kernel, jit, prange
from ..obstacles._geometry import normalize

#: Smallest admitted ``r . n`` (positive for any star shape; guards round-off).
_MIN_REFERENCE_NORMAL = 1e-12


@jit
def obstacle_weights(gamma, weights):
    """Weights ``1 / (Gamma_o - 1)`` normalised (eq:averaged_normal); returns their count.

    Any obstacle with ``Gamma_o <= 1`` (on or inside the surface) takes all the weight,
    shared equally with the others that are.
    """
    k = gamma.shape[0]
    inside = 0
    for o in range(k):
        if gamma[o] <= 1.0:
            inside += 1
    total = 0.0
    for o in range(k):
        if inside > 0:
            weights[o] = 1.0 if gamma[o] <= 1.0 else 0.0
        else:
            weights[o] = 1.0 / (gamma[o] - 1.0)
        total += weights[o]
    if total > 0.0:
        for o in range(k):
            weights[o] /= total
    return inside


@jit
def eigenvalues(gamma, alpha, tail_effect):
    """``(lambda_r, lambda_e)`` of eq:eigenvalues with our readings.

    **Reading (inside):** ``Gamma <= 1`` gives ``(0, 2)``, the limit on the surface.
    **Reading (tail effect):** unless ``tail_effect``, a velocity already leaving the
    obstacle (``alpha > 0``) keeps its radial part (``lambda_r = 1``).
    """
    if gamma <= 1.0:
        lambda_r, lambda_e = 0.0, 2.0
    else:
        lambda_r, lambda_e = 1.0 - 1.0 / gamma, 1.0 + 1.0 / gamma
    if alpha > 0.0 and not tail_effect:
        lambda_r = 1.0
    return lambda_r, lambda_e


@jit
def perpendicular(vector, out):
    """A unit vector orthogonal to ``vector`` (Gram-Schmidt on its least aligned axis)."""
    n = vector.shape[0]
    axis = 0
    for i in range(n):
        if abs(vector[i]) < abs(vector[axis]):
            axis = i
    norm2 = 0.0
    for i in range(n):
        norm2 += vector[i] * vector[i]
    for i in range(n):
        out[i] = -vector[axis] * vector[i] / norm2 if norm2 > 0.0 else 0.0
    out[axis] += 1.0
    normalize(out)


@jit
def modulate_single(gamma, normal, ref_dir, velocity, tail_effect, out):
    """``out = E diag(lambda) E^{-1} velocity`` for one obstacle (eq:modulated_ds)."""
    n = velocity.shape[0]
    vn = 0.0
    rn = 0.0
    for i in range(n):
        vn += velocity[i] * normal[i]
        rn += ref_dir[i] * normal[i]
    alpha = vn / max(rn, _MIN_REFERENCE_NORMAL)
    lambda_r, lambda_e = eigenvalues(gamma, alpha, tail_effect)
    for i in range(n):
        tangent = velocity[i] - alpha * ref_dir[i]
        out[i] = lambda_r * alpha * ref_dir[i] + lambda_e * tangent


@jit
def modulate_point(gamma, normal, ref_dir, base, obstacle_velocity, tail_effect, w, work, out):
    """Avoidance velocity at one point around K obstacles; result in ``out``.

    ``obstacle_velocity`` is ``(K, N)`` (the obstacles' body velocities at the point) or
    ``(0, N)`` for static obstacles. ``w (K,)`` and ``work (K + 2, N)`` are scratch.
    """
    k = gamma.shape[0]
    n = base.shape[0]
    if k == 0:
        for i in range(n):
            out[i] = base[i]
        return
    moving = obstacle_velocity.shape[0] == k
    relative = work[k + 1]
    tangent_sum = work[k]
    obstacle_weights(gamma, w)

    base_norm2 = 0.0
    for i in range(n):
        base_norm2 += base[i] * base[i]
    base_norm = np.sqrt(base_norm2)

    single = -1
    for o in range(k):
        if w[o] == 1.0:
            single = o
    magnitude = 0.0
    for i in range(n):
        tangent_sum[i] = 0.0
    for o in range(k):
        f_o = work[o]
        if w[o] == 0.0:
            continue
        for i in range(n):
            relative[i] = base[i] - obstacle_velocity[o, i] if moving else base[i]
        modulate_single(gamma[o], normal[o], ref_dir[o], relative, tail_effect, f_o)
        if moving:
            for i in range(n):
                f_o[i] += obstacle_velocity[o, i]
        norm2 = 0.0
        for i in range(n):
            norm2 += f_o[i] * f_o[i]
        norm = np.sqrt(norm2)
        magnitude += w[o] * norm
        if base_norm == 0.0 or norm == 0.0 or single >= 0:
            continue
        # log map of f_o / |f_o| at b = f_b / |f_b|
        cos_angle = 0.0
        for i in range(n):
            cos_angle += f_o[i] * base[i]
        cos_angle /= norm * base_norm
        perp2 = 0.0
        for i in range(n):
            perp = f_o[i] / norm - cos_angle * base[i] / base_norm
            relative[i] = perp
            perp2 += perp * perp
        perp_norm = np.sqrt(perp2)
        angle = np.arctan2(perp_norm, cos_angle)
        if perp_norm == 0.0 and cos_angle < 0.0:
            # exactly antipodal (e.g. on the symmetry line of a moving obstacle): every
            # tangent of length pi maps to -b; take one perpendicular to b
            perpendicular(base, relative)
            perp_norm = 1.0
        if perp_norm > 0.0:
            scale = w[o] * angle / perp_norm
            for i in range(n):
                tangent_sum[i] += scale * relative[i]

    if single >= 0:
        # one obstacle carries all the weight: the combination is exactly f_o
        for i in range(n):
            out[i] = work[single, i]
        return
    if base_norm == 0.0:
        # no reference direction: plain weighted sum (zero for static obstacles)
        for i in range(n):
            out[i] = 0.0
            for o in range(k):
                if w[o] != 0.0:
                    out[i] += w[o] * work[o, i]
        return
    angle2 = 0.0
    for i in range(n):
        angle2 += tangent_sum[i] * tangent_sum[i]
    angle = np.sqrt(angle2)
    along = np.cos(angle) / base_norm
    across = np.sin(angle) / angle if angle > 0.0 else 0.0
    for i in range(n):
        out[i] = magnitude * (along * base[i] + across * tangent_sum[i])


@batch_kernel
def modulate(gamma, normal, ref_dir, base, obstacle_velocity, tail_effect, out):
    """Batch of :func:`modulate_point`: ``out (M, N)`` from ``base (M, N)``."""
    m, n = base.shape
    k = gamma.shape[1]
    weights = np.empty((m, k))
    work = np.empty((m, k + 2, n))
    for p in prange(m):
        modulate_point(
            gamma[p],
            normal[p],
            ref_dir[p],
            base[p],
            obstacle_velocity[p],
            tail_effect,
            weights[p],
            work[p],
            out[p],
        )
