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

from .._jit import CHUNK, batch_kernel, chunks, first_bad, jit, prange
from ..obstacles._geometry import normalize_row
from ..obstacles._kernel import evaluate_point, geometry_scratch
from ..obstacles._layout import body_velocity
from ._base_kernel import GIVEN, base_velocity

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
        scale = 1.0 / total
        for o in range(k):
            weights[o] *= scale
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
        inverse = 1.0 / gamma
        lambda_r, lambda_e = 1.0 - inverse, 1.0 + inverse
    if alpha > 0.0 and not tail_effect:
        lambda_r = 1.0
    return lambda_r, lambda_e


@jit
def perpendicular(work, source, target):
    """``work[target]``: a unit vector orthogonal to ``work[source]`` (Gram-Schmidt on the
    coordinate axis least aligned with it)."""
    n = work.shape[1]
    axis = 0
    for i in range(n):
        if abs(work[source, i]) < abs(work[source, axis]):
            axis = i
    norm2 = 0.0
    for i in range(n):
        norm2 += work[source, i] * work[source, i]
    for i in range(n):
        work[target, i] = -work[source, axis] * work[source, i] / norm2 if norm2 > 0.0 else 0.0
    work[target, axis] += 1.0
    normalize_row(work, target)


@jit
def modulate_single(gamma, normal, ref_dir, o, work, source, tail_effect, target):
    """``work[target] = E diag(lambda) E^{-1} work[source]`` for obstacle ``o``
    (eq:modulated_ds), with ``normal[o]``, ``ref_dir[o]`` its normal and reference direction.
    """
    n = work.shape[1]
    vn = 0.0
    rn = 0.0
    for i in range(n):
        vn += work[source, i] * normal[o, i]
        rn += ref_dir[o, i] * normal[o, i]
    alpha = vn / max(rn, _MIN_REFERENCE_NORMAL)
    lambda_r, lambda_e = eigenvalues(gamma, alpha, tail_effect)
    for i in range(n):
        tangent = work[source, i] - alpha * ref_dir[o, i]
        work[target, i] = lambda_r * alpha * ref_dir[o, i] + lambda_e * tangent


@jit
def modulate_point(gamma, normal, ref_dir, velocity, moving, tail_effect, w, work, out, row):
    """Avoidance velocity at one point around K obstacles -> ``out[row]``.

    Inputs per obstacle: ``gamma (K)``, ``normal (K, N)``, ``ref_dir (K, N)`` and, if
    ``moving``, the obstacles' body velocities ``velocity (K, N)``. ``work (K + 3, N)``
    holds the base velocity in row ``K + 2`` on entry; rows ``0..K-1`` receive the
    per-obstacle velocities ``f_o``. ``w (K,)`` is scratch for the weights.
    """
    k = gamma.shape[0]
    n = work.shape[1]
    total = k
    relative = k + 1
    base = k + 2
    if k == 0:
        for i in range(n):
            out[row, i] = work[base, i]
        return
    obstacle_weights(gamma, w)

    base_norm2 = 0.0
    for i in range(n):
        base_norm2 += work[base, i] * work[base, i]
    base_norm = np.sqrt(base_norm2)
    inverse_base = 1.0 / base_norm if base_norm > 0.0 else 0.0

    single = -1
    for o in range(k):
        if w[o] == 1.0:
            single = o
    magnitude = 0.0
    for i in range(n):
        work[total, i] = 0.0
    for o in range(k):
        if w[o] == 0.0:
            continue
        for i in range(n):
            work[relative, i] = work[base, i] - velocity[o, i] if moving else work[base, i]
        modulate_single(gamma[o], normal, ref_dir, o, work, relative, tail_effect, o)
        if moving:
            for i in range(n):
                work[o, i] += velocity[o, i]
        norm2 = 0.0
        for i in range(n):
            norm2 += work[o, i] * work[o, i]
        norm = np.sqrt(norm2)
        magnitude += w[o] * norm
        if base_norm == 0.0 or norm == 0.0 or single >= 0:
            continue
        # log map of f_o / |f_o| at b = f_b / |f_b|, accumulated in work[total]
        inverse_norm = 1.0 / norm
        cos_angle = 0.0
        for i in range(n):
            cos_angle += work[o, i] * work[base, i]
        cos_angle *= inverse_norm * inverse_base
        perp2 = 0.0
        for i in range(n):
            perp = work[o, i] * inverse_norm - cos_angle * work[base, i] * inverse_base
            work[relative, i] = perp
            perp2 += perp * perp
        perp_norm = np.sqrt(perp2)
        angle = np.arctan2(perp_norm, cos_angle)
        if perp_norm == 0.0 and cos_angle < 0.0:
            # exactly antipodal (e.g. on the symmetry line of a moving obstacle): every
            # tangent of length pi maps to -b; take one perpendicular to b
            perpendicular(work, base, relative)
            perp_norm = 1.0
        if perp_norm > 0.0:
            scale = w[o] * angle / perp_norm
            for i in range(n):
                work[total, i] += scale * work[relative, i]

    if single >= 0:
        # one obstacle carries all the weight: the combination is exactly f_o
        for i in range(n):
            out[row, i] = work[single, i]
        return
    if base_norm == 0.0:
        # no reference direction: plain weighted sum (zero for static obstacles)
        for i in range(n):
            acc = 0.0
            for o in range(k):
                if w[o] != 0.0:
                    acc += w[o] * work[o, i]
            out[row, i] = acc
        return
    angle2 = 0.0
    for i in range(n):
        angle2 += work[total, i] * work[total, i]
    angle = np.sqrt(angle2)
    along = np.cos(angle) * inverse_base
    across = np.sin(angle) / angle if angle > 0.0 else 0.0
    for i in range(n):
        out[row, i] = magnitude * (along * work[base, i] + across * work[total, i])


@batch_kernel
def modulate(gamma, normal, ref_dir, base, obstacle_velocity, tail_effect, out):
    """:func:`modulate_point` on precomputed geometry ``(M, K)``, ``(M, K, N)``; velocities
    ``obstacle_velocity (M, K, N)`` or ``(M, 0, N)`` for static obstacles."""
    m, n = base.shape
    k = gamma.shape[1]
    moving = obstacle_velocity.shape[1] == k and k > 0
    for c in prange(chunks(m)):
        g = np.empty(k)
        w = np.empty(k)
        nrm = np.empty((k, n))
        ref = np.empty((k, n))
        vel = np.empty((k, n))
        work = np.empty((k + 3, n))
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            for o in range(k):
                g[o] = gamma[p, o]
                for i in range(n):
                    nrm[o, i] = normal[p, o, i]
                    ref[o, i] = ref_dir[p, o, i]
                    vel[o, i] = obstacle_velocity[p, o, i] if moving else 0.0
            for i in range(n):
                work[k + 2, i] = base[p, i]
            modulate_point(g, nrm, ref, vel, moving, tail_effect, w, work, out, p)


@batch_kernel
def avoid(points, kinds, params, moving, base_kind, base_params, base_given, tail_effect,
          check, out):  # fmt: skip
    """Fused geometry + base field + modulation: the avoidance velocity at each point.

    ``base_kind`` selects a compiled base field (``_base_kernel``) or ``GIVEN`` (read the
    base velocities from ``base_given (M, N)``). Returns the first bad index or -1.
    """
    if check:
        bad = first_bad(points)
        if bad >= 0:
            return bad
    m, n = points.shape
    k = kinds.shape[0]
    for c in prange(chunks(m)):
        geometry, gamma, normal, ref_dir, distance, weights = geometry_scratch(n, k)
        velocity = np.empty((k, n))
        work = np.empty((k + 3, n))
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            if base_kind == GIVEN:
                for i in range(n):
                    work[k + 2, i] = base_given[p, i]
            else:
                base_velocity(base_kind, base_params, points, p, work, k + 2)
            evaluate_point(points, p, kinds, params, geometry, gamma, normal, ref_dir, distance)
            if moving:
                for o in range(k):
                    body_velocity(points, p, params, o, velocity, o)
            modulate_point(gamma, normal, ref_dir, velocity, moving, tail_effect, weights, work,
                           out, p)  # fmt: skip
    return -1
