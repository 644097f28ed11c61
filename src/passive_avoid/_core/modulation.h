/* Modulation of a velocity around K obstacles (eq:modulated_ds, eq:eigenvalues).
 *
 * Per obstacle: f_o = E diag(lambda_r, lambda_e, ...) E^{-1} (f_b - v_o) + v_o with
 * E = [r, e_1 .. e_{N-1}], e_i spanning the plane normal to n. No basis is built:
 * f_b - v_o = alpha r + t with t . n = 0 gives alpha = (f . n) / (r . n), so
 * f_o = lambda_r alpha r + lambda_e t + v_o in any dimension.
 *
 * Several obstacles are combined as in Huber et al. 2019 (the paper's
 * [huber2019avoidance]): weights w_o ~ 1 / (Gamma_o - 1) (all weight on obstacles with
 * Gamma <= 1), magnitude sum w_o |f_o|, direction the weighted mean in direction space
 * (log map at f_b's direction, weighted sum, exp map).
 */
#ifndef PASSIVE_AVOID_MODULATION_H
#define PASSIVE_AVOID_MODULATION_H

#include "geometry.h"

/* Smallest admitted r . n (positive for any star shape; guards round-off). */
#define PA_MIN_REFERENCE_NORMAL 1e-12

/* Weights 1 / (Gamma_o - 1) normalised (eq:averaged_normal, also the combination weights
 * of the modulation); returns how many obstacles have Gamma_o <= 1.
 *
 * Any obstacle with Gamma_o <= 1 (on or inside the surface) takes all the weight, shared
 * equally with the others that are. */
PA_INLINE int64_t pa_obstacle_weights(const double *gamma, int64_t k, double *weights) {
    int64_t inside = 0;
    for (int64_t o = 0; o < k; o++) {
        if (gamma[o] <= 1.0) inside += 1;
    }
    double total = 0.0;
    for (int64_t o = 0; o < k; o++) {
        if (inside > 0) {
            weights[o] = gamma[o] <= 1.0 ? 1.0 : 0.0;
        } else {
            weights[o] = 1.0 / (gamma[o] - 1.0);
        }
        total += weights[o];
    }
    if (total > 0.0) {
        double scale = 1.0 / total;
        for (int64_t o = 0; o < k; o++) weights[o] *= scale;
    }
    return inside;
}

/* (lambda_r, lambda_e) of eq:eigenvalues with our readings.
 *
 * Reading (inside): Gamma <= 1 gives (0, 2), the limit on the surface, so the output
 * never points into an obstacle and is never NaN.
 * Reading (tail effect): unless `tail_effect`, a velocity already leaving the obstacle
 * (alpha > 0) keeps its radial part (lambda_r = 1): it is not slowed down behind it. */
PA_INLINE void pa_eigenvalues(double gamma, double alpha, int tail_effect, double *lambda_r,
                              double *lambda_e) {
    if (gamma <= 1.0) {
        *lambda_r = 0.0;
        *lambda_e = 2.0;
    } else {
        double inverse = 1.0 / gamma;
        *lambda_r = 1.0 - inverse;
        *lambda_e = 1.0 + inverse;
    }
    if (alpha > 0.0 && !tail_effect) *lambda_r = 1.0;
}

/* target: a unit vector orthogonal to source (Gram-Schmidt on the coordinate axis least
 * aligned with it). */
PA_INLINE void pa_perpendicular(const double *source, double *target, int64_t n) {
    int64_t axis = 0;
    for (int64_t i = 0; i < n; i++) {
        if (fabs(source[i]) < fabs(source[axis])) axis = i;
    }
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) norm2 += source[i] * source[i];
    for (int64_t i = 0; i < n; i++) {
        target[i] = norm2 > 0.0 ? -source[axis] * source[i] / norm2 : 0.0;
    }
    target[axis] += 1.0;
    pa_normalize(target, n);
}

/* target = E diag(lambda) E^{-1} source for one obstacle (eq:modulated_ds), with
 * `normal` and `ref_dir` its unit normal and reference direction. */
PA_INLINE void pa_modulate_single(double gamma, const double *normal, const double *ref_dir,
                                  const double *source, int tail_effect, double *target,
                                  int64_t n) {
    double vn = 0.0;
    double rn = 0.0;
    for (int64_t i = 0; i < n; i++) {
        vn += source[i] * normal[i];
        rn += ref_dir[i] * normal[i];
    }
    double alpha = vn / pa_max(rn, PA_MIN_REFERENCE_NORMAL);
    double lambda_r, lambda_e;
    pa_eigenvalues(gamma, alpha, tail_effect, &lambda_r, &lambda_e);
    for (int64_t i = 0; i < n; i++) {
        double tangent = source[i] - alpha * ref_dir[i];
        target[i] = lambda_r * alpha * ref_dir[i] + lambda_e * tangent;
    }
}

/* Avoidance velocity at one point around K obstacles -> out.
 *
 * Inputs per obstacle: gamma (K), normal (K, N), ref_dir (K, N) and, if `moving`, the
 * obstacles' body velocities velocity (K, N) (moving obstacles are avoided in their own
 * frame: the velocity relative to the obstacle is modulated, then the obstacle's velocity
 * added back). `work (K + 3, N)` holds the base velocity in row K + 2 on entry; rows
 * 0..K-1 receive the per-obstacle velocities f_o. `w (K)` is scratch for the weights.
 * The output is continuous and bounded, |f| <= 2 |f_b| / min(r . n). */
PA_INLINE void pa_modulate_point(const double *gamma, const double *normal,
                                 const double *ref_dir, const double *velocity, int moving,
                                 int tail_effect, int64_t k, double *w, double *work,
                                 double *out, int64_t n) {
    double *total = PA_ROW(work, k, n);
    double *relative = PA_ROW(work, k + 1, n);
    const double *base = PA_ROW(work, k + 2, n);
    if (k == 0) {
        for (int64_t i = 0; i < n; i++) out[i] = base[i];
        return;
    }
    pa_obstacle_weights(gamma, k, w);

    double base_norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) base_norm2 += base[i] * base[i];
    double base_norm = sqrt(base_norm2);
    double inverse_base = base_norm > 0.0 ? 1.0 / base_norm : 0.0;

    int64_t single = -1;
    for (int64_t o = 0; o < k; o++) {
        if (w[o] == 1.0) single = o;
    }
    double magnitude = 0.0;
    for (int64_t i = 0; i < n; i++) total[i] = 0.0;
    for (int64_t o = 0; o < k; o++) {
        if (w[o] == 0.0) continue;
        double *f_o = PA_ROW(work, o, n);
        const double *v_o = moving ? PA_ROW(velocity, o, n) : NULL;
        for (int64_t i = 0; i < n; i++) relative[i] = moving ? base[i] - v_o[i] : base[i];
        pa_modulate_single(gamma[o], PA_ROW(normal, o, n), PA_ROW(ref_dir, o, n), relative,
                           tail_effect, f_o, n);
        if (moving) {
            for (int64_t i = 0; i < n; i++) f_o[i] += v_o[i];
        }
        double norm2 = 0.0;
        for (int64_t i = 0; i < n; i++) norm2 += f_o[i] * f_o[i];
        double norm = sqrt(norm2);
        magnitude += w[o] * norm;
        if (base_norm == 0.0 || norm == 0.0 || single >= 0) continue;
        /* log map of f_o / |f_o| at b = f_b / |f_b|, accumulated in `total` */
        double inverse_norm = 1.0 / norm;
        double cos_angle = 0.0;
        for (int64_t i = 0; i < n; i++) cos_angle += f_o[i] * base[i];
        cos_angle *= inverse_norm * inverse_base;
        double perp2 = 0.0;
        for (int64_t i = 0; i < n; i++) {
            double perp = f_o[i] * inverse_norm - cos_angle * base[i] * inverse_base;
            relative[i] = perp;
            perp2 += perp * perp;
        }
        double perp_norm = sqrt(perp2);
        double angle = atan2(perp_norm, cos_angle);
        if (perp_norm == 0.0 && cos_angle < 0.0) {
            /* exactly antipodal (e.g. on the symmetry line of a moving obstacle): every
             * tangent of length pi maps to -b; take one perpendicular to b */
            pa_perpendicular(base, relative, n);
            perp_norm = 1.0;
        }
        if (perp_norm > 0.0) {
            double scale = w[o] * angle / perp_norm;
            for (int64_t i = 0; i < n; i++) total[i] += scale * relative[i];
        }
    }

    if (single >= 0) {
        /* one obstacle carries all the weight: the combination is exactly f_o */
        const double *f_single = PA_ROW(work, single, n);
        for (int64_t i = 0; i < n; i++) out[i] = f_single[i];
        return;
    }
    if (base_norm == 0.0) {
        /* no reference direction: plain weighted sum (zero for static obstacles) */
        for (int64_t i = 0; i < n; i++) {
            double acc = 0.0;
            for (int64_t o = 0; o < k; o++) {
                if (w[o] != 0.0) acc += w[o] * work[o * n + i];
            }
            out[i] = acc;
        }
        return;
    }
    double angle2 = 0.0;
    for (int64_t i = 0; i < n; i++) angle2 += total[i] * total[i];
    double angle = sqrt(angle2);
    double along = cos(angle) * inverse_base;
    double across = angle > 0.0 ? sin(angle) / angle : 0.0;
    for (int64_t i = 0; i < n; i++) out[i] = magnitude * (along * base[i] + across * total[i]);
}

#endif
