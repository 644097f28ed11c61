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

from .._jit import batch_kernel, jit, prange
from ..avoidance._modulation_kernel import obstacle_weights

# Layout of the parameter vector passed to the kernels.
S_OBSTACLE, S_FOLLOW, S_COMPLIANT, GAMMA_CRITICAL, SPEED_CRITICAL, MAX_FORCE = range(6)
N_PARAMETERS = 6


@jit
def damping_coefficients(gamma, normal, f, xdot, params, weights, q_f, q_1, h):
    """Coefficients of ``D = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T`` at one state.

    Writes ``q_f``, ``q_1`` (the unit averaged normal, zero if ``|n| = 0``) and ``h``;
    returns ``(a, b, c, d, w, w_p, gamma_min, n_norm, s_1, s_c_blend)``.
    """
    n = f.shape[0]
    k = gamma.shape[0]
    s_o = params[S_OBSTACLE]
    s_f = params[S_FOLLOW]
    s_c = params[S_COMPLIANT]
    gamma_crit = params[GAMMA_CRITICAL]

    # Reading (zero desired velocity): blend s_c toward s_f below speed_critical.
    f_norm2 = 0.0
    for i in range(n):
        f_norm2 += f[i] * f[i]
    f_norm = np.sqrt(f_norm2)
    blend = max(0.0, 1.0 - f_norm / params[SPEED_CRITICAL])
    s_cb = s_c + blend * (s_f - s_c)
    inv_f = 1.0 / f_norm if f_norm > 0.0 else 0.0
    for i in range(n):
        q_f[i] = f[i] * inv_f

    # averaged normal (eq:averaged_normal) and danger weight (eq:weight_function)
    gamma_min = np.inf
    for o in range(k):
        gamma_min = min(gamma_min, gamma[o])
    for i in range(n):
        q_1[i] = 0.0
    if k > 0:
        obstacle_weights(gamma, weights)
        for o in range(k):
            for i in range(n):
                q_1[i] += weights[o] * normal[o, i]
    n_norm2 = 0.0
    for i in range(n):
        n_norm2 += q_1[i] * q_1[i]
    n_norm = min(np.sqrt(n_norm2), 1.0)
    d_gamma = min(max((gamma_crit - gamma_min) / (gamma_crit - 1.0), 0.0), 1.0)
    w = d_gamma * n_norm
    # Reading (w_p): narrow-passage weight dGamma^2 (1 - |n|^2), see the class docstring.
    w_p = d_gamma * d_gamma * (1.0 - n_norm * n_norm)

    a = (1.0 - w) * (w_p * s_o + (1.0 - w_p) * s_cb) + w * s_cb
    b = (1.0 - w) * (1.0 - w_p) * (s_f - s_cb)
    c = 0.0
    d = 0.0
    s_1 = s_cb
    p = 0.0
    if n_norm > 0.0:
        inv_n = 1.0 / np.sqrt(n_norm2)
        leaving = 0.0
        for i in range(n):
            q_1[i] *= inv_n
            p += q_1[i] * q_f[i]
            leaving += (f[i] - xdot[i]) * q_1[i]
        # eq:leaving_compliance: stiff only when pushed toward the obstacle
        s_1 = s_o if leaving > 0.0 else s_cb
        c = w * (s_1 - s_cb)
        d = w * (s_f - s_cb) / (1.0 + abs(p))
    for i in range(n):
        h[i] = q_f[i] - p * q_1[i]
    return a, b, c, d, w, w_p, gamma_min, n_norm, s_1, s_cb


@jit
def damping_force(gamma, normal, f, xdot, params, weights, work, out):
    """Control force ``D (f - xdot)`` (eq:control_command, no gravity), norm-capped."""
    n = f.shape[0]
    q_f = work[0]
    q_1 = work[1]
    h = work[2]
    a, b, c, d, _, _, _, _, _, _ = damping_coefficients(
        gamma, normal, f, xdot, params, weights, q_f, q_1, h
    )
    ef = 0.0
    e1 = 0.0
    eh = 0.0
    for i in range(n):
        e = f[i] - xdot[i]
        ef += q_f[i] * e
        e1 += q_1[i] * e
        eh += h[i] * e
    norm2 = 0.0
    for i in range(n):
        out[i] = a * (f[i] - xdot[i]) + b * ef * q_f[i] + c * e1 * q_1[i] + d * eh * h[i]
        norm2 += out[i] * out[i]
    cap = params[MAX_FORCE]
    if norm2 > cap * cap:
        scale = cap / np.sqrt(norm2)
        for i in range(n):
            out[i] *= scale


@jit
def assemble(a, b, c, d, q_f, q_1, h, out):
    """``out = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T``."""
    n = q_f.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] = b * q_f[i] * q_f[j] + c * q_1[i] * q_1[j] + d * h[i] * h[j]
        out[i, i] += a


@batch_kernel
def forces(gamma, normal, f, xdot, params, out):
    """Batch of :func:`damping_force`: ``out (M, N)``."""
    m, n = f.shape
    weights = np.empty((m, gamma.shape[1]))
    work = np.empty((m, 3, n))
    for p in prange(m):
        damping_force(gamma[p], normal[p], f[p], xdot[p], params, weights[p], work[p], out[p])


@batch_kernel
def damping_matrices(gamma, normal, f, xdot, params, out):
    """Batch of damping matrices ``D``: ``out (M, N, N)``."""
    m, n = f.shape
    weights = np.empty((m, gamma.shape[1]))
    work = np.empty((m, 3, n))
    for p in prange(m):
        q_f, q_1, h = work[p, 0], work[p, 1], work[p, 2]
        a, b, c, d, _, _, _, _, _, _ = damping_coefficients(
            gamma[p], normal[p], f[p], xdot[p], params, weights[p], q_f, q_1, h
        )
        assemble(a, b, c, d, q_f, q_1, h, out[p])


@batch_kernel
def diagnostics(gamma, normal, f, xdot, params, matrices, vectors, scalars):
    """Intermediate terms: ``matrices (M, 3, N, N)`` = ``D_f, D_o, D``; ``vectors
    (M, 3, N)`` = ``n, q_f, q_1``; ``scalars (M, 6)`` = ``w, w_p, Gamma, |n|, S_1, s_c'``.
    """
    m, n = f.shape
    weights = np.empty((m, gamma.shape[1]))
    work = np.empty((m, 3, n))
    for p in prange(m):
        q_f, q_1, h = work[p, 0], work[p, 1], work[p, 2]
        a, b, c, d, w, w_p, g_min, n_norm, s_1, s_cb = damping_coefficients(
            gamma[p], normal[p], f[p], xdot[p], params, weights[p], q_f, q_1, h
        )
        s_o = params[S_OBSTACLE]
        s_f = params[S_FOLLOW]
        p_abs = 0.0
        for i in range(n):
            p_abs += q_1[i] * q_f[i]
        p_abs = abs(p_abs)
        assemble(
            w_p * s_o + (1.0 - w_p) * s_cb,
            (1.0 - w_p) * (s_f - s_cb),
            0.0,
            0.0,
            q_f,
            q_1,
            h,
            matrices[p, 0],
        )
        assemble(s_cb, 0.0, s_1 - s_cb, (s_f - s_cb) / (1.0 + p_abs), q_f, q_1, h, matrices[p, 1])
        assemble(a, b, c, d, q_f, q_1, h, matrices[p, 2])
        for i in range(n):
            vectors[p, 0, i] = n_norm * q_1[i]
            vectors[p, 1, i] = q_f[i]
            vectors[p, 2, i] = q_1[i]
        scalars[p, 0] = w
        scalars[p, 1] = w_p
        scalars[p, 2] = g_min
        scalars[p, 3] = n_norm
        scalars[p, 4] = s_1
        scalars[p, 5] = s_cb
