/* Point-mass update M xddot = force (eq:discrete_time_dynamics and two alternatives). */
#ifndef PASSIVE_AVOID_POINT_MASS_H
#define PASSIVE_AVOID_POINT_MASS_H

#include "geometry.h"

/* Integration schemes (PointMass.integrator). */
#define PA_EULER 0
#define PA_SEMI_IMPLICIT 1
#define PA_TRAPEZOID 2

/* One step of M xddot = force for one agent (`inverse_mass` is M^{-1}, N x N):
 * - PA_EULER: x += dt xdot_t, xdot += dt M^{-1} force (eq:discrete_time_dynamics: both
 *   right-hand sides at step t);
 * - PA_SEMI_IMPLICIT: velocity first, then x += dt xdot_{t+1};
 * - PA_TRAPEZOID: x += dt (xdot_t + xdot_{t+1}) / 2 (the authors' scripts).
 * The outputs may be the inputs (update in place): coordinate i is read before it is
 * written. */
PA_INLINE void pa_integrate_point(const double *x, const double *xdot, const double *force,
                                  const double *inverse_mass, double dt, int64_t scheme,
                                  double *x_out, double *xdot_out, int64_t n) {
    for (int64_t i = 0; i < n; i++) {
        double acceleration = 0.0;
        for (int64_t j = 0; j < n; j++) acceleration += inverse_mass[i * n + j] * force[j];
        double new_velocity = xdot[i] + dt * acceleration;
        if (scheme == PA_EULER) {
            x_out[i] = x[i] + dt * xdot[i];
        } else if (scheme == PA_SEMI_IMPLICIT) {
            x_out[i] = x[i] + dt * new_velocity;
        } else {
            x_out[i] = x[i] + 0.5 * dt * (xdot[i] + new_velocity);
        }
        xdot_out[i] = new_velocity;
    }
}

#endif
