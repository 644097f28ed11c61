"""Damping matrices of both passive controllers (eq:damping_matrix .. eq:velocity_damping).

Every damping matrix here has the form ``D = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T``
(``q_f = f/|f|``, ``q_1 = n/|n|``, ``h = q_f - p q_1``, ``p = <q_1, q_f>``), so no
orthonormal basis is ever built and D cannot depend on its arbitrary part:

* ``D_f = Q_f S_f Q_f^T`` with ``S_f = w_p s_o + (1 - w_p) diag(s_f, s_c', ...)``
  (eq:velocity_damping) is ``(w_p s_o + (1 - w_p) s_c') I + (1 - w_p)(s_f - s_c') q_f q_f^T``.
* ``D_o = Q_o S_o Q_o^T`` with ``S_o = diag(S_1, |p| s_c' + (1 - |p|) s_f, s_c', ...)``
  (eq:obstacle_damping_values) is
  ``s_c' I + (S_1 - s_c') q_1 q_1^T + (S_2 - s_c') q_2 q_2^T``; with
  ``q_2 = h / |h|``, ``|h|^2 = 1 - p^2`` and ``S_2 - s_c' = (1 - |p|)(s_f - s_c')`` the last
  term is ``(s_f - s_c') / (1 + |p|) h h^T``: continuous, also at ``|p| = 1``.
* ``D = (1 - w) D_f + w D_o`` (eq:damping_summation).

The velocity-preserving baseline (Kronander & Billard 2015) is the same with no obstacles
(``w = w_p = 0``).
"""

from __future__ import annotations

import numpy as np

from .._jit import CHUNK, batch_kernel, chunks, first_bad, jit, prange
from ..avoidance._modulation_kernel import obstacle_weights
from ..obstacles._kernel import evaluate_point, geometry_scratch

# Layout of the parameter vector passed to the kernels.
S_OBSTACLE, S_FOLLOW, S_COMPLIANT, GAMMA_CRITICAL, SPEED_CRITICAL, MAX_FORCE = range(6)
N_PARAMETERS = 6


#: Rows of the ``basis (3, N)`` scratch: ``q_f``, ``q_1`` and ``h = q_f - p q_1``.
QF, Q1, H = 0, 1, 2


@jit
def damping_coefficients(gamma, normal, f, xdot, p, params, weights, basis):
    """Coefficients of ``D = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T`` at state ``p``.

    ``f (M, N)`` and ``xdot (M, N)`` hold the desired and measured velocities; ``gamma
    (K)`` and ``normal (K, N)`` the obstacles at the state. Writes ``q_f``, ``q_1`` (the unit
    averaged normal, zero if ``|n| = 0``) and ``h`` into the rows of ``basis``; returns
    ``(a, b, c, d, w, w_p, gamma_min, n_norm, s_1, s_c_blend)``.
    """
    n = basis.shape[1]
    k = gamma.shape[0]
    s_o = params[S_OBSTACLE]
    s_f = params[S_FOLLOW]
    s_c = params[S_COMPLIANT]
    gamma_crit = params[GAMMA_CRITICAL]

    # Reading (zero desired velocity): blend s_c toward s_f below speed_critical.
    f_norm2 = 0.0
    for i in range(n):
        f_norm2 += f[p, i] * f[p, i]
    f_norm = np.sqrt(f_norm2)
    blend = max(0.0, 1.0 - f_norm / params[SPEED_CRITICAL])
    s_cb = s_c + blend * (s_f - s_c)
    inv_f = 1.0 / f_norm if f_norm > 0.0 else 0.0
    for i in range(n):
        basis[QF, i] = f[p, i] * inv_f

    # averaged normal (eq:averaged_normal) and danger weight (eq:weight_function)
    gamma_min = np.inf
    for o in range(k):
        gamma_min = min(gamma_min, gamma[o])
    for i in range(n):
        basis[Q1, i] = 0.0
    if k > 0:
        obstacle_weights(gamma, weights)
        for o in range(k):
            for i in range(n):
                basis[Q1, i] += weights[o] * normal[o, i]
    n_norm2 = 0.0
    for i in range(n):
        n_norm2 += basis[Q1, i] * basis[Q1, i]
    n_length = np.sqrt(n_norm2)
    n_norm = min(n_length, 1.0)
    d_gamma = min(max((gamma_crit - gamma_min) / (gamma_crit - 1.0), 0.0), 1.0)
    w = d_gamma * n_norm
    # Reading (w_p): narrow-passage weight dGamma^2 (1 - |n|^2), see the class docstring.
    w_p = d_gamma * d_gamma * (1.0 - n_norm * n_norm)

    a = (1.0 - w) * (w_p * s_o + (1.0 - w_p) * s_cb) + w * s_cb
    b = (1.0 - w) * (1.0 - w_p) * (s_f - s_cb)
    c = 0.0
    d = 0.0
    s_1 = s_cb
    p_dot = 0.0
    if n_norm > 0.0:
        inv_n = 1.0 / n_length
        leaving = 0.0
        for i in range(n):
            basis[Q1, i] *= inv_n
            p_dot += basis[Q1, i] * basis[QF, i]
            leaving += (f[p, i] - xdot[p, i]) * basis[Q1, i]
        # eq:leaving_compliance: stiff only when pushed toward the obstacle
        s_1 = s_o if leaving > 0.0 else s_cb
        c = w * (s_1 - s_cb)
        d = w * (s_f - s_cb) / (1.0 + abs(p_dot))
    for i in range(n):
        basis[H, i] = basis[QF, i] - p_dot * basis[Q1, i]
    return a, b, c, d, w, w_p, gamma_min, n_norm, s_1, s_cb


@jit
def damping_force(gamma, normal, f, xdot, p, params, weights, basis, out):
    """Control force ``D (f - xdot)`` at state ``p`` (eq:control_command, no gravity),
    norm-capped at ``params[MAX_FORCE]``, written into ``out[p]``."""
    n = basis.shape[1]
    a, b, c, d, _, _, _, _, _, _ = damping_coefficients(
        gamma, normal, f, xdot, p, params, weights, basis
    )
    ef = 0.0
    e1 = 0.0
    eh = 0.0
    for i in range(n):
        e = f[p, i] - xdot[p, i]
        ef += basis[QF, i] * e
        e1 += basis[Q1, i] * e
        eh += basis[H, i] * e
    norm2 = 0.0
    for i in range(n):
        value = (a * (f[p, i] - xdot[p, i]) + b * ef * basis[QF, i] + c * e1 * basis[Q1, i]
                 + d * eh * basis[H, i])  # fmt: skip
        out[p, i] = value
        norm2 += value * value
    cap = params[MAX_FORCE]
    if norm2 > cap * cap:
        scale = cap / np.sqrt(norm2)
        for i in range(n):
            out[p, i] *= scale


@jit
def assemble(a, b, c, d, basis, out, p, slot):
    """``out[p, slot] = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T``."""
    n = basis.shape[1]
    for i in range(n):
        for j in range(n):
            out[p, slot, i, j] = (b * basis[QF, i] * basis[QF, j] + c * basis[Q1, i] * basis[Q1, j]
                                  + d * basis[H, i] * basis[H, j])  # fmt: skip
        out[p, slot, i, i] += a


@jit
def first_bad_state(x, xdot, f):
    """0, 1 or 2 for the first of ``x``, ``xdot``, ``f`` holding a bad value, else -1."""
    if first_bad(x) >= 0:
        return 0
    if first_bad(xdot) >= 0:
        return 1
    if first_bad(f) >= 0:
        return 2
    return -1


@batch_kernel
def forces(points, xdot, f, kinds, params, controller, check, out):
    """Fused geometry + damping design + force (eq:control_command) at each state.

    Returns the index (0 ``x``, 1 ``xdot``, 2 ``f``) of an input with non-finite values
    when ``check`` is set, else -1.
    """
    if check:
        bad = first_bad_state(points, xdot, f)
        if bad >= 0:
            return bad
    m, n = f.shape
    k = kinds.shape[0]
    for c in prange(chunks(m)):
        work, gamma, normal, ref_dir, distance, weights = geometry_scratch(n, k)
        basis = np.empty((3, n))
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            evaluate_point(points, p, kinds, params, work, gamma, normal, ref_dir, distance)
            damping_force(gamma, normal, f, xdot, p, controller, weights, basis, out)
    return -1


@jit
def copy_geometry(gamma, normal, p, g, nrm):
    """Copy state ``p`` of ``gamma (M, K)``, ``normal (M, K, N)`` into ``g``, ``nrm``."""
    k, n = nrm.shape
    for o in range(k):
        g[o] = gamma[p, o]
        for i in range(n):
            nrm[o, i] = normal[p, o, i]


@jit
def state_scratch(k, n):
    """Scratch for one state on precomputed geometry: ``(gamma (K), weights (K),
    normal (K, N), basis (3, N))``."""
    return np.empty(k), np.empty(k), np.empty((k, n)), np.empty((3, n))


@batch_kernel
def forces_from_geometry(gamma, normal, f, xdot, controller, out):
    """:func:`damping_force` on precomputed geometry ``gamma (M, K)``, ``normal (M, K, N)``."""
    m, n = f.shape
    k = gamma.shape[1]
    for c in prange(chunks(m)):
        g, weights, nrm, basis = state_scratch(k, n)
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            copy_geometry(gamma, normal, p, g, nrm)
            damping_force(g, nrm, f, xdot, p, controller, weights, basis, out)


@batch_kernel
def damping_matrices(gamma, normal, f, xdot, params, out):
    """Batch of damping matrices ``D``: ``out (M, 1, N, N)``."""
    m, n = f.shape
    k = gamma.shape[1]
    for c in prange(chunks(m)):
        g, weights, nrm, basis = state_scratch(k, n)
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            copy_geometry(gamma, normal, p, g, nrm)
            a, b, cc, d, _, _, _, _, _, _ = damping_coefficients(
                g, nrm, f, xdot, p, params, weights, basis
            )
            assemble(a, b, cc, d, basis, out, p, 0)


@batch_kernel
def diagnostics(gamma, normal, f, xdot, params, matrices, vectors, scalars):
    """Intermediate terms: ``matrices (M, 3, N, N)`` = ``D_f, D_o, D``; ``vectors
    (M, 3, N)`` = ``n, q_f, q_1``; ``scalars (M, 6)`` = ``w, w_p, Gamma, |n|, S_1, s_c'``.
    """
    m, n = f.shape
    k = gamma.shape[1]
    for c in prange(chunks(m)):
        g, weights, nrm, basis = state_scratch(k, n)
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            copy_geometry(gamma, normal, p, g, nrm)
            a, b, cc, d, w, w_p, g_min, n_norm, s_1, s_cb = damping_coefficients(
                g, nrm, f, xdot, p, params, weights, basis
            )
            s_o = params[S_OBSTACLE]
            s_f = params[S_FOLLOW]
            p_abs = 0.0
            for i in range(n):
                p_abs += basis[Q1, i] * basis[QF, i]
            p_abs = abs(p_abs)
            assemble(w_p * s_o + (1.0 - w_p) * s_cb, (1.0 - w_p) * (s_f - s_cb), 0.0, 0.0,
                     basis, matrices, p, 0)  # fmt: skip
            assemble(s_cb, 0.0, s_1 - s_cb, (s_f - s_cb) / (1.0 + p_abs), basis, matrices, p, 1)
            assemble(a, b, cc, d, basis, matrices, p, 2)
            for i in range(n):
                vectors[p, 0, i] = n_norm * basis[Q1, i]
                vectors[p, 1, i] = basis[QF, i]
                vectors[p, 2, i] = basis[Q1, i]
            scalars[p, 0] = w
            scalars[p, 1] = w_p
            scalars[p, 2] = g_min
            scalars[p, 3] = n_norm
            scalars[p, 4] = s_1
            scalars[p, 5] = s_cb
