/* Built-in base velocity fields f_b(x) as per-point functions.
 *
 * One implementation serves the fields' own `evaluate` and the fused avoidance kernel.
 * Parameter vectors (`params`):
 * - PA_LINEAR: [attractor (N), gain, max_speed (inf: uncapped)]: f_b = gain (x_a - x),
 *   norm capped at max_speed;
 * - PA_CONSTANT: [velocity (N)];
 * - PA_ROTATED (2-D): [attractor (2), R00, R01, R10, R11, gain, speed (inf: none), radius]:
 *   gain R (x_a - x), optionally with speed `speed` wherever |x_a - x| >= radius and
 *   speed |x_a - x| / radius inside (the authors' LinearSystem).
 */
#ifndef PASSIVE_AVOID_FIELDS_H
#define PASSIVE_AVOID_FIELDS_H

#include "geometry.h"

/* The base velocity is given per point by the caller (any Python callable). */
#define PA_GIVEN (-1)
#define PA_LINEAR 0
#define PA_CONSTANT 1
#define PA_ROTATED 2

/* Write the base velocity f_b(x) [m/s] at the point x into out. */
PA_INLINE void pa_base_velocity(int64_t kind, const double *params, const double *x,
                                double *out, int64_t n) {
    if (kind == PA_LINEAR) {
        double gain = params[n];
        double cap = params[n + 1];
        double norm2 = 0.0;
        for (int64_t i = 0; i < n; i++) {
            out[i] = gain * (params[i] - x[i]);
            norm2 += out[i] * out[i];
        }
        if (norm2 > cap * cap) {
            double scale = cap / sqrt(norm2);
            for (int64_t i = 0; i < n; i++) out[i] *= scale;
        }
    } else if (kind == PA_CONSTANT) {
        for (int64_t i = 0; i < n; i++) out[i] = params[i];
    } else {
        double dx = params[0] - x[0];
        double dy = params[1] - x[1];
        double gain = params[6];
        double vx = gain * (params[2] * dx + params[3] * dy);
        double vy = gain * (params[4] * dx + params[5] * dy);
        double speed = params[7];
        if (speed < INFINITY) {
            double norm = sqrt(vx * vx + vy * vy);
            double target = speed * pa_min(sqrt(dx * dx + dy * dy) / params[8], 1.0);
            double scale = norm > 0.0 ? target / norm : 0.0;
            vx *= scale;
            vy *= scale;
        }
        out[0] = vx;
        out[1] = vy;
    }
}

#endif
