"""Compiled point-mass update (eq:discrete_time_dynamics and two alternatives)."""

from __future__ import annotations

from .._jit import batch_kernel, first_bad, jit, prange

EULER = 0
SEMI_IMPLICIT = 1
TRAPEZOID = 2


@jit
def integrate_point(n, x, xdot, force, p, inverse_mass, dt, scheme, x_out, xdot_out):
    """One step of ``M xddot = force`` for agent ``p`` (rows of the ``(M, n)`` arrays; ``n``
    is passed so that a kernel compiled for one dimension can make it a constant).

    * ``EULER``: ``x += dt xdot_t``, ``xdot += dt M^{-1} force`` (eq:discrete_time_dynamics);
    * ``SEMI_IMPLICIT``: velocity first, then ``x += dt xdot_{t+1}``;
    * ``TRAPEZOID``: ``x += dt (xdot_t + xdot_{t+1}) / 2`` (the authors' scripts).
    """
    for i in range(n):
        acceleration = 0.0
        for j in range(n):
            acceleration += inverse_mass[i, j] * force[p, j]
        new_velocity = xdot[p, i] + dt * acceleration
        if scheme == EULER:
            x_out[p, i] = x[p, i] + dt * xdot[p, i]
        elif scheme == SEMI_IMPLICIT:
            x_out[p, i] = x[p, i] + dt * new_velocity
        else:
            x_out[p, i] = x[p, i] + 0.5 * dt * (xdot[p, i] + new_velocity)
        xdot_out[p, i] = new_velocity


@batch_kernel
def integrate(x, xdot, force, inverse_mass, dt, scheme, check, x_out, xdot_out):
    """:func:`integrate_point` for every agent; returns the index (0 ``x``, 1 ``xdot``,
    2 ``force``) of a non-finite input when ``check`` is set, or -1."""
    if check:
        if first_bad(x) >= 0:
            return 0
        if first_bad(xdot) >= 0:
            return 1
        if first_bad(force) >= 0:
            return 2
    for p in prange(x.shape[0]):
        integrate_point(x.shape[1], x, xdot, force, p, inverse_mass, dt, scheme, x_out, xdot_out)
    return -1
