/* One closed-loop step of one point-mass agent (paper sec. V, the authors' loop).
 *
 * Obstacle geometry once (shared by the avoidance velocity, the damping and the recorded
 * distance), desired velocity (eq:modulated_ds), control force (eq:control_command),
 * disturbances, plant update (eq:discrete_time_dynamics). Every equation is the per-point
 * function of its own header; this file only chains them.
 */
#ifndef PASSIVE_AVOID_CLOSED_LOOP_H
#define PASSIVE_AVOID_CLOSED_LOOP_H

#include "damping.h"
#include "fields.h"
#include "modulation.h"
#include "point_mass.h"
#include "shapes.h"

/* Everything one closed-loop step reads and writes; arrays are (M, N) unless noted. */
typedef struct {
    int64_t m, n, k, stride;
    const double *x, *xdot, *seen;       /* state; `seen`: the velocity the controller
                                            measures (xdot without measurement noise) */
    const int64_t *kinds;                /* (K) */
    const double *params;                /* (K, stride) packed obstacles */
    int modulate, aware, moving, tail_effect;
    int64_t base_kind;
    const double *base_params, *base_given;
    const double *controller;            /* (PA_N_PARAMETERS) */
    const double *impulse;               /* one-step forces, NULL when unused */
    const double *noise_v, *sigma_v;     /* standard normals (M, N) and levels (M), */
    const double *noise_x, *sigma_x;     /* NULL when unused */
    const double *inverse_mass;          /* (N, N) */
    double dt;
    int64_t scheme;
    double *desired, *force, *total;     /* `total`: scratch for the total force */
    double *force_norm, *gamma_min, *distance_min; /* (M) */
    double *x_out, *xdot_out;
} pa_closed_loop;

/* Per-chunk scratch of the closed loop, carved out of one allocation. */
typedef struct {
    double *geometry, *gamma, *normal, *ref_dir, *distance, *weights, *velocity, *work,
        *basis;
} pa_closed_loop_scratch;

PA_INLINE int64_t pa_closed_loop_scratch_size(int64_t k, int64_t n) {
    return PA_WORK_ROWS * n + 4 * k + 3 * k * n + (k + 3) * n + 3 * n;
}

PA_INLINE pa_closed_loop_scratch pa_closed_loop_scratch_at(double *buffer, int64_t k,
                                                           int64_t n) {
    pa_closed_loop_scratch s;
    s.geometry = buffer;
    s.gamma = s.geometry + PA_WORK_ROWS * n;
    s.distance = s.gamma + k;
    s.weights = s.distance + k;
    s.normal = s.weights + k;
    s.ref_dir = s.normal + k * n;
    s.velocity = s.ref_dir + k * n;
    s.work = s.velocity + k * n;
    s.basis = s.work + (k + 3) * n;
    return s;
}

/* Advance agent p by one step; see passive_avoid.simulate for the order. Writes the
 * desired velocity, the control force and its norm, min Gamma and the minimum distance
 * at the current state, and the next state. */
PA_INLINE void pa_closed_loop_point(const pa_closed_loop *a, pa_closed_loop_scratch *s,
                                    int64_t p, int64_t n) {
    const int64_t k = a->k;
    const double *x = a->x + p * n;
    double *desired = a->desired + p * n;
    double *force = a->force + p * n;
    double *total = a->total + p * n;
    double *x_out = a->x_out + p * n;
    double *xdot_out = a->xdot_out + p * n;
    pa_evaluate_point(x, a->kinds, a->params, a->stride, k, s->geometry, s->gamma, s->normal,
                      s->ref_dir, s->distance, 0.0, n);
    double g_min = INFINITY;
    double d_min = INFINITY;
    for (int64_t o = 0; o < k; o++) {
        g_min = pa_min(g_min, s->gamma[o]);
        d_min = pa_min(d_min, s->distance[o]);
    }
    a->gamma_min[p] = g_min;
    a->distance_min[p] = d_min;
    /* desired velocity */
    double *base = PA_ROW(s->work, k + 2, n);
    if (a->base_kind == PA_GIVEN) {
        for (int64_t i = 0; i < n; i++) base[i] = a->base_given[p * n + i];
    } else {
        pa_base_velocity(a->base_kind, a->base_params, x, base, n);
    }
    if (a->modulate) {
        if (a->moving) {
            for (int64_t o = 0; o < k; o++) {
                pa_body_velocity(x, a->params + o * a->stride, PA_ROW(s->velocity, o, n), n);
            }
        }
        pa_modulate_point(s->gamma, s->normal, s->ref_dir, s->velocity, a->moving,
                          a->tail_effect, k, s->weights, s->work, desired, n);
    } else {
        for (int64_t i = 0; i < n; i++) desired[i] = base[i];
    }
    /* control force on the measured velocity */
    pa_damping_force(s->gamma, s->normal, a->aware ? k : 0, desired, a->seen + p * n,
                     a->controller, s->weights, s->basis, force, n);
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) norm2 += force[i] * force[i];
    a->force_norm[p] = sqrt(norm2);
    /* disturbances change the true state, then the plant integrates (in place) */
    for (int64_t i = 0; i < n; i++) {
        total[i] = force[i] + (a->impulse ? a->impulse[p * n + i] : 0.0);
        x_out[i] = x[i] + (a->noise_x ? a->sigma_x[p] * a->noise_x[p * n + i] : 0.0);
        xdot_out[i] =
            a->xdot[p * n + i] + (a->noise_v ? a->sigma_v[p] * a->noise_v[p * n + i] : 0.0);
    }
    pa_integrate_point(x_out, xdot_out, total, a->inverse_mass, a->dt, a->scheme, x_out,
                       xdot_out, n);
}

#endif
