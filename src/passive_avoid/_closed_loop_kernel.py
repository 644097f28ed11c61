"""One closed-loop step of many point-mass agents in a single compiled loop.

Per agent: obstacle geometry once (shared by the avoidance velocity, the damping and the
recorded distance), desired velocity (eq:modulated_ds), control force
(eq:control_command), disturbances, plant update (eq:discrete_time_dynamics). Every
equation is the per-point function of its own module; this file only chains them.
"""

from __future__ import annotations

import numpy as np

from ._jit import CHUNK, STATIC_DIMENSION, chunks, prange, specialised_kernel
from .avoidance._base_kernel import GIVEN, base_velocity
from .avoidance._modulation_kernel import modulate_point
from .control._damping_kernel import damping_force
from .obstacles._kernel import evaluate_point, geometry_scratch
from .obstacles._layout import body_velocity
from .plants._point_mass_kernel import integrate_point


@specialised_kernel
def closed_loop_step(
    x, xdot, seen, kinds, params, modulate, aware, moving, base_kind, base_params,
    base_given, tail_effect, controller, impulse, noise_v, sigma_v, noise_x, sigma_x,
    inverse_mass, dt, scheme, desired, force, total, force_norm, gamma_min, distance_min,
    x_out, xdot_out,
):  # fmt: skip
    """Advance every agent by one step; see :func:`passive_avoid.simulate` for the order.

    ``seen`` is the velocity the controller measures (``xdot`` without measurement
    noise). Optional inputs are ``(0, N)`` arrays when unused: ``impulse`` (one-step
    forces) and ``noise_v`` / ``noise_x`` (standard normals of the velocity / position
    noise, scaled per agent by ``sigma_v`` / ``sigma_x``). Writes the desired velocity, the
    control force and its norm, ``min Gamma`` and the minimum distance at the current
    state, and the next state; ``total`` is scratch for the total force.
    """
    m, n = x.shape
    if STATIC_DIMENSION:
        if n != STATIC_DIMENSION:
            raise ValueError("closed_loop_step: this copy is compiled for another dimension")
        n = STATIC_DIMENSION
    k = kinds.shape[0]
    kicked = impulse.shape[0] > 0
    velocity_noise = noise_v.shape[0] > 0
    position_noise = noise_x.shape[0] > 0
    for c in prange(chunks(m)):
        geometry, gamma, normal, ref_dir, distance, weights = geometry_scratch(n, k)
        velocity = np.empty((k, n))
        work = np.empty((k + 3, n))
        basis = np.empty((3, n))
        no_gamma = gamma[:0]
        no_normal = normal[:0]
        for p in range(c * CHUNK, min(m, (c + 1) * CHUNK)):
            evaluate_point(x, p, kinds, params, geometry, gamma, normal, ref_dir, distance)
            g_min = np.inf
            d_min = np.inf
            for o in range(k):
                g_min = min(g_min, gamma[o])
                d_min = min(d_min, distance[o])
            gamma_min[p] = g_min
            distance_min[p] = d_min
            # desired velocity
            if base_kind == GIVEN:
                for i in range(n):
                    work[k + 2, i] = base_given[p, i]
            else:
                base_velocity(base_kind, base_params, x, p, work, k + 2)
            if modulate:
                if moving:
                    for o in range(k):
                        body_velocity(x, p, params, o, velocity, o)
                modulate_point(gamma, normal, ref_dir, velocity, moving, tail_effect, weights,
                               work, desired, p)  # fmt: skip
            else:
                for i in range(n):
                    desired[p, i] = work[k + 2, i]
            # control force on the measured velocity
            if aware:
                damping_force(gamma, normal, desired, seen, p, controller, weights, basis, force)
            else:
                damping_force(no_gamma, no_normal, desired, seen, p, controller, weights, basis,
                              force)  # fmt: skip
            norm2 = 0.0
            for i in range(n):
                norm2 += force[p, i] * force[p, i]
            force_norm[p] = np.sqrt(norm2)
            # disturbances change the true state, then the plant integrates (in place)
            for i in range(n):
                total[p, i] = force[p, i] + (impulse[p, i] if kicked else 0.0)
                x_out[p, i] = x[p, i] + (sigma_x[p] * noise_x[p, i] if position_noise else 0.0)
                xdot_out[p, i] = xdot[p, i] + (
                    sigma_v[p] * noise_v[p, i] if velocity_noise else 0.0
                )
            integrate_point(n, x_out, xdot_out, total, p, inverse_mass, dt, scheme, x_out,
                            xdot_out)  # fmt: skip
