/* Shared definitions and per-point geometry helpers of the compiled core.
 *
 * Every equation of the paper is one per-point function in these headers, shared by the
 * single-agent path and the batched (multi-threaded) path. All of them are always inlined
 * into the batch loops of kernels.h: with a literal dimension (the 2-D copy of the closed
 * loop) gcc then folds every length-N loop and every row offset.
 *
 * Conventions:
 * - arrays are C-contiguous float64; a point is a pointer to its N coordinates;
 * - per-point vectors live in the rows of one scratch array `work (WORK_ROWS, N)`
 *   (row r of an array with N columns starts at `a + r * n`);
 * - the formulas keep the order of operations of the original implementation (Python
 *   left-to-right evaluation, no reassociation, no fused multiply-add: the build passes
 *   -ffp-contract=off), so results agree to the last bit where the libm calls agree.
 */
#ifndef PASSIVE_AVOID_GEOMETRY_H
#define PASSIVE_AVOID_GEOMETRY_H

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#if defined(__GNUC__) || defined(__clang__)
#define PA_INLINE static inline __attribute__((always_inline))
#else
#define PA_INLINE static inline
#endif

/* Largest accepted magnitude of any input coordinate [m, m/s, N]: beyond it squares
 * overflow float64 inside norms; no robot workspace comes near it. */
#define PA_MAX_MAGNITUDE 1e150
#define PA_PI 3.14159265358979323846

/* Points per work chunk: scratch memory is allocated once per chunk, never per point. */
#define PA_CHUNK 128

/* Batches at least this large run multi-threaded (OpenMP); smaller ones serially, with
 * no thread start-up (the single-agent control-loop path). */
#define PA_PARALLEL_THRESHOLD 256

/* Chunks a thread takes at a time in the parallel loop (dynamic scheduling: on shared,
 * virtual cores a static split makes every step wait for the slowest thread). */
#define PA_DYNAMIC_CHUNKS 2

/* Status returned by a kernel whose scratch allocation failed. */
#define PA_NO_MEMORY (-2)

/* Python's min(a, b) / max(a, b) for floats: `b` only if it compares smaller / larger
 * (so a NaN in `b` is ignored, a NaN in `a` kept), as the original implementation. */
PA_INLINE double pa_min(double a, double b) { return b < a ? b : a; }
PA_INLINE double pa_max(double a, double b) { return b > a ? b : a; }

/* Number of PA_CHUNK-sized chunks covering `count` points. */
PA_INLINE int64_t pa_chunks(int64_t count) { return (count + PA_CHUNK - 1) / PA_CHUNK; }

/* Flat index of the first of `count` values that is NaN, infinite or larger than
 * PA_MAX_MAGNITUDE in magnitude, or -1 (the cheap scan done inside the kernels: one
 * comparison per value). */
static int64_t pa_first_bad(const double *values, int64_t count) {
    for (int64_t i = 0; i < count; i++) {
        if (!(fabs(values[i]) <= PA_MAX_MAGNITUDE)) return i;
    }
    return -1;
}

/* ---- packed layout of one obstacle's parameters -------------------------------------
 * One row of `params (K, P)`:
 * [center (N) | rotation (N*N, row-major) | reference (N, local) | shape (N + 2) |
 *  R0 (1) | linear velocity (N) | angular velocity (3; 2-D uses the first)].
 */
typedef struct {
    int64_t rotation, reference, shape, scaling, linear, angular, size;
} pa_layout;

/* Offsets of the parts of a parameter row for N = n. */
PA_INLINE pa_layout pa_layout_of(int64_t n) {
    pa_layout l;
    l.rotation = n;
    l.reference = l.rotation + n * n;
    l.shape = l.reference + n;
    l.scaling = l.shape + n + 2;
    l.linear = l.scaling + 1;
    l.angular = l.linear + n;
    l.size = l.angular + 3;
    return l;
}

/* Rotation vector (world frame) [rad] of the turn T = now before^T between two 3 x 3
 * rotation matrices (row-major): the logarithm of T, angle in [0, pi]. Away from a half
 * turn theta vee(T - T^T) / |vee(T - T^T)| with theta = atan2(|vee| / 2, cos theta) (the
 * series theta / (2 sin theta) ~ 1/2 + theta^2 / 12 for small angles); near one, the axis
 * from the symmetric part, (T + T^T) / 2 = cos(theta) I + (1 - cos(theta)) n n^T, with the
 * sign of vee(T - T^T). Continuous in T. */
PA_INLINE void pa_rotation_vector(const double *now, const double *before, double *out) {
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            t[3 * i + k] = now[3 * i] * before[3 * k] + now[3 * i + 1] * before[3 * k + 1]
                           + now[3 * i + 2] * before[3 * k + 2];
    double skew[3] = {t[7] - t[5], t[2] - t[6], t[3] - t[1]};
    double c = 0.5 * (t[0] + t[4] + t[8] - 1.0);
    double s = 0.5 * sqrt(skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2]);
    double angle = atan2(s, c);  /* accurate at every angle, unlike acos(c) near pi */
    if (angle < 1e-6) {
        double scale = 0.5 + angle * angle / 12.0;
        for (int i = 0; i < 3; i++) out[i] = scale * skew[i];
    } else if (angle < PA_PI - 1e-3) {
        for (int i = 0; i < 3; i++) out[i] = angle * skew[i] / (2.0 * s);
    } else {
        int k = 0;  /* the largest diagonal of n n^T gives the best-conditioned column */
        for (int i = 1; i < 3; i++)
            if (t[4 * i] > t[4 * k]) k = i;
        double axis[3], norm = 0.0, dot = 0.0;
        for (int i = 0; i < 3; i++) {
            axis[i] = 0.5 * (t[3 * i + k] + t[3 * k + i]) - (i == k ? c : 0.0);
            norm += axis[i] * axis[i];
        }
        norm = sqrt(norm);
        for (int i = 0; i < 3; i++) dot += axis[i] * skew[i];
        double sign = dot < 0.0 ? -1.0 : 1.0;
        for (int i = 0; i < 3; i++) out[i] = norm > 0.0 ? sign * angle * axis[i] / norm : 0.0;
    }
}

/* Rows of the per-point geometry scratch `work (PA_WORK_ROWS, N)`; the world-frame
 * results of an obstacle evaluation are left in NORMAL and DIRECTION. */
enum { PA_LOCAL, PA_U, PA_G, PA_G_LOCAL, PA_POINT, PA_OFFSET, PA_NORMAL, PA_DIRECTION,
       PA_SHAPE, PA_SHAPE_END, PA_WORK_ROWS };
/* Rows PA_SHAPE..PA_SHAPE_END hold the shape block (N + 2 values <= 2 N) of the obstacle
 * being evaluated, adjusted for a per-point inflation radius. */

#define PA_ROW(array, r, n) ((array) + (r) * (n))

/* out = R^T (x - c): the point x in obstacle `prm`'s frame. */
PA_INLINE void pa_to_local(const double *x, const double *prm, int64_t rotation_at,
                           double *out, int64_t n) {
    for (int64_t i = 0; i < n; i++) {
        double acc = 0.0;
        for (int64_t j = 0; j < n; j++) acc += prm[rotation_at + j * n + i] * (x[j] - prm[j]);
        out[i] = acc;
    }
}

/* out = R v: a direction from obstacle `prm`'s frame to world coordinates. */
PA_INLINE void pa_to_world(const double *v, const double *prm, int64_t rotation_at,
                           double *out, int64_t n) {
    for (int64_t i = 0; i < n; i++) {
        double acc = 0.0;
        for (int64_t j = 0; j < n; j++) acc += prm[rotation_at + i * n + j] * v[j];
        out[i] = acc;
    }
}

/* Velocity of obstacle `prm`'s body at x: v + omega x (x - c) (2-D: omega (-dy, dx)). */
PA_INLINE void pa_body_velocity(const double *x, const double *prm, double *out, int64_t n) {
    pa_layout l = pa_layout_of(n);
    for (int64_t i = 0; i < n; i++) out[i] = prm[l.linear + i];
    if (n == 2) {
        double omega = prm[l.angular];
        out[0] -= omega * (x[1] - prm[1]);
        out[1] += omega * (x[0] - prm[0]);
    } else if (n == 3) {
        double wx = prm[l.angular], wy = prm[l.angular + 1], wz = prm[l.angular + 2];
        double rx = x[0] - prm[0];
        double ry = x[1] - prm[1];
        double rz = x[2] - prm[2];
        out[0] += wy * rz - wz * ry;
        out[1] += wz * rx - wx * rz;
        out[2] += wx * ry - wy * rx;
    }
}

/* Scale v to unit length in place (unchanged if it is zero). */
PA_INLINE void pa_normalize(double *v, int64_t n) {
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) norm2 += v[i] * v[i];
    if (norm2 > 0.0) {
        double scale = 1.0 / sqrt(norm2);
        for (int64_t i = 0; i < n; i++) v[i] *= scale;
    }
}

/* Gamma of eq:distance_function from the ray geometry; unit normal -> work[G_LOCAL].
 *
 * Reads the unit ray direction u = work[U] and the surface gradient g = work[G] at the
 * boundary point. Outside (distance >= rho): Gamma = 1 + (distance - rho) / R0 with
 * gradient (1 - rho/d) u + (rho/d) g / <g, u>; inside: Gamma = d / rho with gradient
 * along g. Both equal the surface normal on the surface, so the normal is continuous
 * across it. */
PA_INLINE double pa_ray_gamma(double *work, double distance, double rho, double scaling,
                              int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    const double *g = PA_ROW(work, PA_G, n);
    double *normal = PA_ROW(work, PA_G_LOCAL, n);
    double gu = 0.0;
    for (int64_t i = 0; i < n; i++) gu += g[i] * u[i];
    double gamma;
    if (distance >= rho) {
        gamma = 1.0 + (distance - rho) / scaling;
        double radial = 1.0 - rho / distance;
        double tangential = rho / (distance * gu);
        for (int64_t i = 0; i < n; i++) normal[i] = radial * u[i] + tangential * g[i];
    } else {
        gamma = distance / rho;
        for (int64_t i = 0; i < n; i++) normal[i] = g[i];
    }
    pa_normalize(normal, n);
    return gamma;
}

#endif
