/* Batch kernels: loops over chunks of PA_CHUNK points around the per-point functions.
 *
 * Every kernel works on C-contiguous float64 arrays and returns a status: the (flat)
 * index of the first bad input value, or which input holds one (0, 1, 2), or -1 when all
 * is well, or PA_NO_MEMORY if scratch could not be allocated. Batches of at least
 * PA_PARALLEL_THRESHOLD points are split over OpenMP threads, a dynamic schedule handing
 * out PA_DYNAMIC_CHUNKS chunks at a time; smaller batches run serially without entering
 * OpenMP at all. (An `if(m >= 256)` clause on the parallel loop would still build a
 * one-thread team through libgomp: ~0.6 us per call measured on the 2-core VM, a fifth of
 * a single-agent force call.) Scratch is allocated once per chunk, never per point;
 * chunks are independent (each point writes only its own rows), so the threads give
 * bit-identical results to the serial loop.
 */
#ifndef PASSIVE_AVOID_KERNELS_H
#define PASSIVE_AVOID_KERNELS_H

#include "cloud.h"
#include "closed_loop.h"
#include "damping.h"
#include "fields.h"
#include "geometry.h"
#include "modulation.h"
#include "point_mass.h"
#include "shapes.h"
#include "whole_arm.h"

#ifdef _OPENMP
#define PA_OPENMP 1
#else
#define PA_OPENMP 0
#endif

#ifdef _OPENMP
#define PA_PARALLEL_FOR                                                                    \
    _Pragma("omp parallel for schedule(dynamic, 2) reduction(| : pa_failed)")
#else
#define PA_PARALLEL_FOR
#endif

/* Run BODY (which sees the chunk index `c` and may set `pa_failed = 1`) for every chunk
 * of `m` points, multi-threaded from PA_PARALLEL_THRESHOLD points on (the schedule's 2 is
 * PA_DYNAMIC_CHUNKS). */
#define PA_FOR_CHUNKS(m, ...)                                                              \
    do {                                                                                   \
        const int64_t pa_count_ = pa_chunks(m);                                            \
        if ((m) >= PA_PARALLEL_THRESHOLD) {                                                \
            PA_PARALLEL_FOR                                                                \
            for (int64_t c = 0; c < pa_count_; c++) { __VA_ARGS__ }                        \
        } else {                                                                           \
            for (int64_t c = 0; c < pa_count_; c++) { __VA_ARGS__ }                        \
        }                                                                                  \
    } while (0)

#define PA_FIRST(c) ((c) * PA_CHUNK)
#define PA_LAST(c, m) ((c) * PA_CHUNK + PA_CHUNK < (m) ? (c) * PA_CHUNK + PA_CHUNK : (m))

/* Scratch of `count` doubles (at least one), or NULL. */
PA_INLINE double *pa_scratch(int64_t count) {
    return (double *)malloc((size_t)(count > 0 ? count : 1) * sizeof(double));
}

/* 0, 1 or 2 for the first of x, xdot, f (each m * n values) holding a bad value, or -1. */
static int64_t pa_first_bad_state(const double *x, const double *xdot, const double *f,
                                  int64_t count) {
    if (pa_first_bad(x, count) >= 0) return 0;
    if (pa_first_bad(xdot, count) >= 0) return 1;
    if (pa_first_bad(f, count) >= 0) return 2;
    return -1;
}

/* Dimensions up to which per-point scratch lives on the stack. */
#define PA_MAX_STACK_DIMENSION 16

/* Inflation radius of point p: inflation[p], or 0 without per-point radii (NULL). */
#define PA_INFLATION(inflation, p) ((inflation) ? (inflation)[p] : 0.0)

/* Geometry of K obstacles at M points: gamma (M, K), normal (M, K, N), ref_dir
 * (M, K, N), distance (M, K); `inflation (M)` per-point radii [m] or NULL. Returns the
 * index of the first bad coordinate, or -1. */
static int64_t pa_evaluate_obstacles(int64_t m, int64_t n, int64_t k, int64_t stride,
                                     const double *points, const int64_t *kinds,
                                     const double *params, const double *inflation,
                                     double *gamma, double *normal, double *ref_dir,
                                     double *distance) {
    int64_t bad = pa_first_bad(points, m * n);
    if (bad >= 0) return bad;
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *work = pa_scratch(PA_WORK_ROWS * n);
        if (!work) {
            pa_failed |= 1;
            continue;
        }
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_evaluate_point(points + p * n, kinds, params, stride, k, work, gamma + p * k,
                              normal + p * k * n, ref_dir + p * k * n, distance + p * k,
                              PA_INFLATION(inflation, p), n);
        }
        free(work);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Body velocity of every obstacle at every point: out (M, K, N). */
static int64_t pa_obstacle_velocities(int64_t m, int64_t n, int64_t k, int64_t stride,
                                      const double *points, const double *params,
                                      double *out) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            for (int64_t o = 0; o < k; o++) {
                pa_body_velocity(points + p * n, params + o * stride, out + (p * k + o) * n,
                                 n);
            }
        }
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Base velocity field `kind` at M points -> out (M, N); with `check`, returns the index
 * of the first bad coordinate, else -1. */
static int64_t pa_base_velocities(int64_t m, int64_t n, int64_t kind, const double *params,
                                  const double *points, int check, double *out) {
    if (check) {
        int64_t bad = pa_first_bad(points, m * n);
        if (bad >= 0) return bad;
    }
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_base_velocity(kind, params, points + p * n, out + p * n, n);
        }
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Modulation on precomputed geometry gamma (M, K), normal and ref_dir (M, K, N) of the
 * base velocities `base (M, N)`; `velocity (M, K, N)` the obstacles' body velocities, or
 * NULL for static obstacles. */
static int64_t pa_modulate(int64_t m, int64_t n, int64_t k, const double *gamma,
                           const double *normal, const double *ref_dir, const double *base,
                           const double *velocity, int tail_effect, double *out) {
    int moving = velocity != NULL && k > 0;
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *w = pa_scratch(k + (k + 3) * n);
        if (!w) {
            pa_failed |= 1;
            continue;
        }
        double *work = w + k;
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            for (int64_t i = 0; i < n; i++) work[(k + 2) * n + i] = base[p * n + i];
            pa_modulate_point(gamma + p * k, normal + p * k * n, ref_dir + p * k * n,
                              moving ? velocity + p * k * n : NULL, moving, tail_effect, k, w,
                              work, out + p * n, n);
        }
        free(w);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Scratch doubles of pa_avoid_point for K obstacles in N dimensions. */
#define PA_AVOID_SCRATCH(k, n) (PA_WORK_ROWS * (n) + 3 * (k) + 3 * (k) * (n) + ((k) + 3) * (n))

/* The rows of a pa_avoid_point scratch: the geometry work rows, then per obstacle Gamma,
 * distance, weight, normal, reference direction and body velocity, then the modulation's
 * work rows (the base velocity in row k + 2). */
typedef struct {
    double *gamma, *distance, *weights, *normal, *ref_dir, *velocity, *work, *base;
} pa_avoid_rows;

PA_INLINE pa_avoid_rows pa_avoid_rows_of(double *scratch, int64_t k, int64_t n) {
    pa_avoid_rows r;
    r.gamma = scratch + PA_WORK_ROWS * n;
    r.distance = r.gamma + k;
    r.weights = r.distance + k;
    r.normal = r.weights + k;
    r.ref_dir = r.normal + k * n;
    r.velocity = r.ref_dir + k * n;
    r.work = r.velocity + k * n;
    r.base = r.work + (k + 2) * n;
    return r;
}

/* The avoiding velocity at x (eq:modulated_ds; in the obstacles' frames when `moving`) of
 * the base velocity already in r->base, into f_out; the geometry of the obstacles grown by
 * `inflation` [m] is left in r's rows. */
PA_INLINE void pa_avoid_point(const double *x, const int64_t *kinds, const double *params,
                              int64_t stride, int64_t k, int moving, int tail_effect,
                              double inflation, double *scratch, const pa_avoid_rows *r,
                              double *f_out, int64_t n) {
    pa_evaluate_point(x, kinds, params, stride, k, scratch, r->gamma, r->normal, r->ref_dir,
                      r->distance, inflation, n);
    if (moving) {
        for (int64_t o = 0; o < k; o++) {
            pa_body_velocity(x, params + o * stride, r->velocity + o * n, n);
        }
    }
    pa_modulate_point(r->gamma, r->normal, r->ref_dir, r->velocity, moving, tail_effect, k,
                      r->weights, r->work, f_out, n);
}

/* Fused geometry + base field + modulation: the avoidance velocity at each point.
 * `base_kind` selects a compiled base field or PA_GIVEN (read the base velocities from
 * base_given (M, N)); `inflation (M)` per-point radii [m] or NULL. With `check`, returns
 * the index of the first bad coordinate. */
static int64_t pa_avoid(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                        const int64_t *kinds, const double *params,
                        const double *inflation, int moving,
                        int64_t base_kind, const double *base_params, const double *base_given,
                        int tail_effect, int check, double *out) {
    if (check) {
        int64_t bad = pa_first_bad(points, m * n);
        if (bad >= 0) return bad;
    }
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *geometry = pa_scratch(PA_AVOID_SCRATCH(k, n));
        if (!geometry) {
            pa_failed |= 1;
            continue;
        }
        pa_avoid_rows r = pa_avoid_rows_of(geometry, k, n);
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            const double *x = points + p * n;
            if (base_kind == PA_GIVEN) {
                for (int64_t i = 0; i < n; i++) r.base[i] = base_given[p * n + i];
            } else {
                pa_base_velocity(base_kind, base_params, x, r.base, n);
            }
            pa_avoid_point(x, kinds, params, stride, k, moving, tail_effect,
                           PA_INFLATION(inflation, p), geometry, &r, out + p * n, n);
        }
        free(geometry);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Fused geometry + damping design + force (eq:control_command) at each state;
 * `inflation (M)` per-point radii [m] or NULL. With `check`, returns the index (0 x,
 * 1 xdot, 2 f) of an input with bad values, else -1. */
static int64_t pa_forces(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                         const double *xdot, const double *f, const int64_t *kinds,
                         const double *params, const double *inflation,
                         const double *controller, int check, double *out) {
    if (check) {
        int64_t bad = pa_first_bad_state(points, xdot, f, m * n);
        if (bad >= 0) return bad;
    }
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *geometry = pa_scratch(PA_WORK_ROWS * n + 3 * k + 2 * k * n + 3 * n);
        if (!geometry) {
            pa_failed |= 1;
            continue;
        }
        double *gamma = geometry + PA_WORK_ROWS * n;
        double *distance = gamma + k;
        double *weights = distance + k;
        double *normal = weights + k;
        double *ref_dir = normal + k * n;
        double *basis = ref_dir + k * n;
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_evaluate_point(points + p * n, kinds, params, stride, k, geometry, gamma, normal,
                              ref_dir, distance, PA_INFLATION(inflation, p), n);
            pa_damping_force(gamma, normal, k, f + p * n, xdot + p * n, controller, weights,
                             basis, out + p * n, n);
        }
        free(geometry);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Scratch doubles of pa_body_point for K obstacles in N dimensions. */
#define PA_BODY_SCRATCH(k, n) (PA_AVOID_SCRATCH(k, n) + 3 * (n))

/* One whole-arm control point (a body sphere of radius `radius` at x moving at xdot): the
 * geometry of the obstacles grown by the radius, the modulation (eq:modulated_ds, in the
 * obstacles' frames when `moving`) of its nominal velocity into the avoiding velocity f
 * (f_out), and the obstacle damping force w D_o (f - xdot) (out). Writes Gamma into
 * *gamma_min and returns w. `scratch` holds PA_BODY_SCRATCH(k, n) doubles. */
PA_INLINE double pa_body_point(const double *x, const double *xdot, const double *nominal,
                               double radius, const int64_t *kinds, const double *params,
                               int64_t stride, int64_t k, int moving, int tail_effect,
                               const double *controller, double *scratch, double *f_out,
                               double *out, double *gamma_min, int64_t n) {
    pa_avoid_rows r = pa_avoid_rows_of(scratch, k, n);
    double *basis = r.work + (k + 3) * n;
    for (int64_t i = 0; i < n; i++) r.base[i] = nominal[i];
    pa_avoid_point(x, kinds, params, stride, k, moving, tail_effect, radius, scratch, &r, f_out,
                   n);
    return pa_obstacle_damping_force(r.gamma, r.normal, k, f_out, xdot, controller, r.weights,
                                     basis, out, gamma_min, n);
}

/* pa_body_point at M points (`inflation (M)` their radii); scalars (M, 2) = w, Gamma. With
 * `check`, returns the index (0 x, 1 xdot, 2 nominal) of an input with bad values, else -1. */
static int64_t pa_body_forces(int64_t m, int64_t n, int64_t k, int64_t stride,
                              const double *points, const double *xdot, const double *nominal,
                              const int64_t *kinds, const double *params,
                              const double *inflation, int moving, int tail_effect,
                              const double *controller, int check, double *f_out,
                              double *out, double *scalars) {
    if (check) {
        int64_t bad = pa_first_bad_state(points, xdot, nominal, m * n);
        if (bad >= 0) return bad;
    }
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *scratch = pa_scratch(PA_BODY_SCRATCH(k, n));
        if (!scratch) {
            pa_failed |= 1;
            continue;
        }
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            scalars[2 * p] = pa_body_point(points + p * n, xdot + p * n, nominal + p * n,
                                           PA_INFLATION(inflation, p), kinds, params, stride, k,
                                           moving, tail_effect, controller, scratch,
                                           f_out + p * n, out + p * n, scalars + 2 * p + 1, n);
        }
        free(scratch);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* The whole-arm body term at one arm state (see whole_arm.h): S spheres with radii
 * `radii (S)` and link groups `links (S)` (values 0..S-1), the joint velocities qdot (J)
 * and nominal joint velocities qdot_d (J). Outputs: position, velocity, nominal, f, force
 * (S, 3) (force = c_i F_i), scalars (S, 3) = w, Gamma, c; jacobian (S, 3, J); torque (J).
 * Returns PA_NO_MEMORY if scratch could not be allocated, else -1 (inputs are not scanned:
 * they come from the simulator). */
static int64_t pa_whole_arm(int64_t s, int64_t j, int64_t k, int64_t stride,
                            const int64_t *bodies, const double *centers, const double *radii,
                            const int64_t *links, const double *xpos, const double *xmat,
                            const int64_t *joints, const double *axis, const double *anchor,
                            const double *mask, const double *qdot, const double *qdot_d,
                            const int64_t *kinds, const double *params, int moving,
                            int tail_effect, const double *controller, int average,
                            double *position, double *velocity, double *nominal, double *f,
                            double *force, double *scalars, double *jacobian, double *torque) {
    double *scratch = pa_scratch(PA_BODY_SCRATCH(k, 3) + s);
    if (!scratch) return PA_NO_MEMORY;
    double *link_weight = scratch + PA_BODY_SCRATCH(k, 3);
    pa_sphere_kinematics(s, j, bodies, centers, xpos, xmat, joints, axis, anchor, mask,
                         position, jacobian);
    for (int64_t i = 0; i < s; i++) link_weight[i] = 0.0;
    for (int64_t i = 0; i < s; i++) {
        const double *jac = jacobian + 3 * j * i;
        for (int64_t a = 0; a < 3; a++) {
            double v = 0.0, u = 0.0;
            for (int64_t q = 0; q < j; q++) {
                v += jac[a * j + q] * qdot[q];
                u += jac[a * j + q] * qdot_d[q];
            }
            velocity[3 * i + a] = v;
            nominal[3 * i + a] = u;
        }
        double w = pa_body_point(position + 3 * i, velocity + 3 * i, nominal + 3 * i, radii[i],
                                 kinds, params, stride, k, moving, tail_effect, controller,
                                 scratch, f + 3 * i, force + 3 * i, scalars + 3 * i + 1, 3);
        scalars[3 * i] = w;
        link_weight[links[i]] += w;
    }
    for (int64_t q = 0; q < j; q++) torque[q] = 0.0;
    for (int64_t i = 0; i < s; i++) {
        double total = link_weight[links[i]];
        double share = average ? (total > 0.0 ? scalars[3 * i] / total : 0.0) : 1.0;
        scalars[3 * i + 2] = share;
        double *F = force + 3 * i;
        for (int64_t a = 0; a < 3; a++) F[a] *= share;
        const double *jac = jacobian + 3 * j * i;
        for (int64_t q = 0; q < j; q++) torque[q] += jac[q] * F[0] + jac[j + q] * F[1] + jac[2 * j + q] * F[2];
    }
    free(scratch);
    return -1;
}

/* pa_damping_force on precomputed geometry gamma (M, K), normal (M, K, N). */
static int64_t pa_forces_from_geometry(int64_t m, int64_t n, int64_t k, const double *gamma,
                                       const double *normal, const double *f,
                                       const double *xdot, const double *controller,
                                       double *out) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *weights = pa_scratch(k + 3 * n);
        if (!weights) {
            pa_failed |= 1;
            continue;
        }
        double *basis = weights + k;
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_damping_force(gamma + p * k, normal + p * k * n, k, f + p * n, xdot + p * n,
                             controller, weights, basis, out + p * n, n);
        }
        free(weights);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Damping matrices D (eq:damping_summation) on precomputed geometry: out (M, 1, N, N). */
static int64_t pa_damping_matrices(int64_t m, int64_t n, int64_t k, const double *gamma,
                                   const double *normal, const double *f, const double *xdot,
                                   const double *params, double *out) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *weights = pa_scratch(k + 3 * n);
        if (!weights) {
            pa_failed |= 1;
            continue;
        }
        double *basis = weights + k;
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_damping r = pa_damping_coefficients(gamma + p * k, normal + p * k * n, k,
                                                   f + p * n, xdot + p * n, params, weights,
                                                   basis, n);
            pa_assemble(r.a, r.b, r.c, r.d, basis, out + p * n * n, n);
        }
        free(weights);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* Intermediate terms: matrices (M, 3, N, N) = D_f, D_o, D; vectors (M, 3, N) = n, q_f,
 * q_1; scalars (M, 6) = w, w_p, Gamma, |n|, S_1, s_c'. */
static int64_t pa_diagnostics(int64_t m, int64_t n, int64_t k, const double *gamma,
                              const double *normal, const double *f, const double *xdot,
                              const double *params, double *matrices, double *vectors,
                              double *scalars) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double *weights = pa_scratch(k + 3 * n);
        if (!weights) {
            pa_failed |= 1;
            continue;
        }
        double *basis = weights + k;
        const double *q_f = basis + PA_QF * n;
        const double *q_1 = basis + PA_Q1 * n;
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_damping r = pa_damping_coefficients(gamma + p * k, normal + p * k * n, k,
                                                   f + p * n, xdot + p * n, params, weights,
                                                   basis, n);
            double *mat = matrices + p * 3 * n * n;
            pa_assemble(r.a_f, r.b_f, 0.0, 0.0, basis, mat, n);
            pa_assemble(r.s_cb, 0.0, r.c_o, r.d_o, basis, mat + n * n, n);
            pa_assemble(r.a, r.b, r.c, r.d, basis, mat + 2 * n * n, n);
            double *vec = vectors + p * 3 * n;
            for (int64_t i = 0; i < n; i++) {
                vec[i] = r.n_norm * q_1[i];
                vec[n + i] = q_f[i];
                vec[2 * n + i] = q_1[i];
            }
            double *sc = scalars + p * 6;
            sc[0] = r.w;
            sc[1] = r.w_p;
            sc[2] = r.gamma_min;
            sc[3] = r.n_norm;
            sc[4] = r.s_1;
            sc[5] = r.s_cb;
        }
        free(weights);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* One point cloud (column `column` of K obstacles) at M world points: writes
 * gamma (M, K), normal (M, K, N), ref_dir (M, K, N), distance (M, K) in that column (see
 * pa_cloud_point); `inflation (M)` per-point radii or NULL. The points are finite (the
 * caller scans them). */
static int64_t pa_cloud_geometry(int64_t m, int64_t n, int64_t k, int64_t column,
                                 int64_t count, const double *cloud, const int64_t *split,
                                 const double *center, const double *rotation,
                                 const double *reference, double size, double scaling,
                                 const double *inflation, const double *points,
                                 double *gamma, double *normal, double *ref_dir,
                                 double *distance) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        double local[PA_MAX_STACK_DIMENSION];
        double *scratch = n <= PA_MAX_STACK_DIMENSION ? local : pa_scratch(n);
        if (!scratch) {
            pa_failed |= 1;
            continue;
        }
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            int64_t at = p * k + column;
            gamma[at] = pa_cloud_point(cloud, split, count, center, rotation, reference,
                                       size + PA_INFLATION(inflation, p), scaling,
                                       points + p * n, scratch, normal + at * n,
                                       ref_dir + at * n, distance + at, n);
        }
        if (scratch != local) free(scratch);
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* pa_integrate_point for every agent; with `check`, returns the index (0 x, 1 xdot,
 * 2 force) of an input with bad values, else -1. */
static int64_t pa_integrate(int64_t m, int64_t n, const double *x, const double *xdot,
                            const double *force, const double *inverse_mass, double dt,
                            int64_t scheme, int check, double *x_out, double *xdot_out) {
    if (check) {
        int64_t bad = pa_first_bad_state(x, xdot, force, m * n);
        if (bad >= 0) return bad;
    }
    int pa_failed = 0;
    PA_FOR_CHUNKS(m, {
        for (int64_t p = PA_FIRST(c); p < PA_LAST(c, m); p++) {
            pa_integrate_point(x + p * n, xdot + p * n, force + p * n, inverse_mass, dt, scheme,
                               x_out + p * n, xdot_out + p * n, n);
        }
    });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* One chunk of the closed-loop step for N = n; returns 1 if its scratch could not be
 * allocated. Inlined twice below, into a function with the run-time dimension and into one
 * with a literal 2, for which gcc folds every length-N loop and row offset (the paper's
 * Monte-Carlo scenes are 2-D). The constant has to be in the function the parallel loop
 * calls: a dimension passed into the OpenMP region would be a run-time value there. */
PA_INLINE int pa_closed_loop_chunk(const pa_closed_loop *a, int64_t c, int64_t n) {
    double *buffer = pa_scratch(pa_closed_loop_scratch_size(a->k, n));
    if (!buffer) return 1;
    pa_closed_loop_scratch s = pa_closed_loop_scratch_at(buffer, a->k, n);
    for (int64_t p = PA_FIRST(c); p < PA_LAST(c, a->m); p++) pa_closed_loop_point(a, &s, p, n);
    free(buffer);
    return 0;
}

static int pa_closed_loop_chunk_any(const pa_closed_loop *a, int64_t c) {
    return pa_closed_loop_chunk(a, c, a->n);
}

static int pa_closed_loop_chunk_2d(const pa_closed_loop *a, int64_t c) {
    return pa_closed_loop_chunk(a, c, 2);
}

/* The closed-loop step of all agents (general dimension). */
static int64_t pa_closed_loop_any(const pa_closed_loop *a) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(a->m, { pa_failed |= pa_closed_loop_chunk_any(a, c); });
    return pa_failed ? PA_NO_MEMORY : -1;
}

/* The closed-loop step of all agents, N = 2 (the caller checks a->n == 2). */
static int64_t pa_closed_loop_2d(const pa_closed_loop *a) {
    int pa_failed = 0;
    PA_FOR_CHUNKS(a->m, { pa_failed |= pa_closed_loop_chunk_2d(a, c); });
    return pa_failed ? PA_NO_MEMORY : -1;
}

#endif
