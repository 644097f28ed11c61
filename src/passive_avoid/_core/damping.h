/* Damping matrices of both passive controllers (eq:damping_summation ..
 * eq:velocity_damping) and the control force (eq:control_command).
 *
 * Every damping matrix here has the form D = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T
 * (q_f = f/|f|, q_1 = n/|n|, h = q_f - p q_1, p = <q_1, q_f>), so no orthonormal basis is
 * ever built and D cannot depend on its arbitrary part:
 * - D_f = Q_f S_f Q_f^T with S_f = w_p s_o + (1 - w_p) diag(s_f, s_c', ...)
 *   (eq:velocity_damping) is (w_p s_o + (1 - w_p) s_c') I + (1 - w_p)(s_f - s_c') q_f q_f^T.
 * - D_o = Q_o S_o Q_o^T with S_o = diag(S_1, |p| s_c' + (1 - |p|) s_f, s_c', ...)
 *   (eq:obstacle_damping_values) is s_c' I + (S_1 - s_c') q_1 q_1^T + (S_2 - s_c') q_2 q_2^T;
 *   with q_2 = h / |h|, |h|^2 = 1 - p^2 and S_2 - s_c' = (1 - |p|)(s_f - s_c') the last term
 *   is (s_f - s_c') / (1 + |p|) h h^T: continuous, also at |p| = 1.
 * - D = (1 - w) D_f + w D_o (eq:damping_summation).
 *
 * The velocity-preserving baseline (Kronander & Billard 2015) is the same with no
 * obstacles (w = w_p = 0).
 *
 * Control laws (params[PA_LAW]): PA_LAW_DAMPING is the paper's text with our readings;
 * PA_LAW_AUTHORS is the formula of the authors' published code, which differs in two
 * places only (docs/paper-mapping.md, "The authors' code, point by point"):
 * - w = dGamma, without the |n| factor of eq:weight_function;
 * - D_f = s_f q_f q_f^T + lambda_perp (I - q_f q_f^T) with lambda_perp = (1 - v)(wt s_c +
 *   (1 - wt) s_o) + v s_f, wt = min(1, |n - (q_f . n) q_f|^2 + sqrt(dGamma)) (n the
 *   averaged normal, not normalised; v the zero-speed blend), i.e. a_f = lambda_perp,
 *   b_f = s_f - lambda_perp.
 * Everything else (q_f, n, dGamma, D_o with its leaving compliance, the blend, the cap)
 * is shared.
 */
#ifndef PASSIVE_AVOID_DAMPING_H
#define PASSIVE_AVOID_DAMPING_H

#include "geometry.h"
#include "modulation.h"

/* Layout of the controller parameter vector; PA_LAW holds the control law (as a double). */
enum { PA_S_OBSTACLE, PA_S_FOLLOW, PA_S_COMPLIANT, PA_GAMMA_CRITICAL, PA_SPEED_CRITICAL,
       PA_MAX_FORCE, PA_LAW, PA_N_PARAMETERS };

/* Control laws: the paper's damping (our readings) and the authors' published formula. */
enum { PA_LAW_DAMPING = 0, PA_LAW_AUTHORS = 1 };

/* Rows of the `basis (3, N)` scratch: q_f, q_1 and h = q_f - p q_1. */
enum { PA_QF, PA_Q1, PA_H };

/* Coefficients of D and the intermediate terms of the design at one state. */
/* a, b, c, d: D; a_f, b_f: D_f = a_f I + b_f q_f q_f^T; c_o, d_o: D_o = s_cb I + c_o q_1
 * q_1^T + d_o h h^T; w_p: the weight of s_o in D_f (across f for the authors' law,
 * 1 - wt). D is assembled from D_f and D_o here and nowhere else. */
typedef struct {
    double a, b, c, d, a_f, b_f, c_o, d_o, w, w_p, gamma_min, n_norm, s_1, s_cb;
} pa_damping;

/* Coefficients of D = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T at the state with desired
 * velocity f and measured velocity xdot; gamma (K) and normal (K, N) are the obstacles at
 * the state. Writes q_f, q_1 (the unit averaged normal, zero if |n| = 0) and h into the
 * rows of `basis`; `weights (K)` is scratch. */
PA_INLINE pa_damping pa_damping_coefficients(const double *gamma, const double *normal,
                                             int64_t k, const double *f, const double *xdot,
                                             const double *params, double *weights,
                                             double *basis, int64_t n) {
    double *q_f = PA_ROW(basis, PA_QF, n);
    double *q_1 = PA_ROW(basis, PA_Q1, n);
    double *h = PA_ROW(basis, PA_H, n);
    double s_o = params[PA_S_OBSTACLE];
    double s_f = params[PA_S_FOLLOW];
    double s_c = params[PA_S_COMPLIANT];
    double gamma_crit = params[PA_GAMMA_CRITICAL];
    pa_damping r;

    /* Reading (zero desired velocity): below speed_critical the compliant damping is
     * blended toward s_f, s_c' = s_c + v (s_f - s_c) with v = max(0, 1 - |f| / speed), so
     * that D is isotropic and continuous at f = 0. */
    double f_norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) f_norm2 += f[i] * f[i];
    double f_norm = sqrt(f_norm2);
    double blend = pa_max(0.0, 1.0 - f_norm / params[PA_SPEED_CRITICAL]);
    double s_cb = s_c + blend * (s_f - s_c);
    double inv_f = f_norm > 0.0 ? 1.0 / f_norm : 0.0;
    for (int64_t i = 0; i < n; i++) q_f[i] = f[i] * inv_f;

    /* averaged normal (eq:averaged_normal) and danger weight (eq:weight_function) */
    double gamma_min = INFINITY;
    for (int64_t o = 0; o < k; o++) gamma_min = pa_min(gamma_min, gamma[o]);
    for (int64_t i = 0; i < n; i++) q_1[i] = 0.0;
    if (k > 0) {
        pa_obstacle_weights(gamma, k, weights);
        for (int64_t o = 0; o < k; o++) {
            for (int64_t i = 0; i < n; i++) q_1[i] += weights[o] * normal[o * n + i];
        }
    }
    double n_norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) n_norm2 += q_1[i] * q_1[i];
    double n_length = sqrt(n_norm2);
    double n_norm = pa_min(n_length, 1.0);
    double d_gamma = pa_min(pa_max((gamma_crit - gamma_min) / (gamma_crit - 1.0), 0.0), 1.0);
    double w, w_p, a_f, b_f;
    if (params[PA_LAW] == PA_LAW_AUTHORS) {
        /* the authors' code: no |n| in w; one value across f, stiff unless f runs along the
         * obstacle surface far from it */
        w = d_gamma;
        double along = 0.0;
        for (int64_t i = 0; i < n; i++) along += q_f[i] * q_1[i];
        double wt = pa_min(1.0, pa_max(n_norm2 - along * along, 0.0) + sqrt(d_gamma));
        double lambda_perp = (1.0 - blend) * (wt * s_c + (1.0 - wt) * s_o) + blend * s_f;
        w_p = 1.0 - wt;
        a_f = lambda_perp;
        b_f = s_f - lambda_perp;
    } else {
        /* Reading (w): eq:weight_function with its |n| factor (the authors' code drops it). */
        w = d_gamma * n_norm;
        /* Reading (w_p, eq:velocity_damping): the paper prints w_p = min(1, |n|^2 +
         * dGamma^2); since |n| = 1 for any single obstacle that would make D_f = s_o I
         * everywhere. We use w_p = dGamma^2 (1 - |n|^2): 0 far away, 1 in a narrow passage
         * at the surfaces, which gives the paper's limit D -> s_o I (sec. "Cluttered
         * Environments"). */
        w_p = d_gamma * d_gamma * (1.0 - n_norm * n_norm);
        a_f = w_p * s_o + (1.0 - w_p) * s_cb;
        b_f = (1.0 - w_p) * (s_f - s_cb);
    }

    r.a = (1.0 - w) * a_f + w * s_cb;
    r.b = (1.0 - w) * b_f;
    r.c = 0.0;
    r.d = 0.0;
    double s_1 = s_cb;
    double p_dot = 0.0;
    if (n_norm > 0.0) {
        double inv_n = 1.0 / n_length;
        double leaving = 0.0;
        for (int64_t i = 0; i < n; i++) {
            q_1[i] *= inv_n;
            p_dot += q_1[i] * q_f[i];
            leaving += (f[i] - xdot[i]) * q_1[i];
        }
        /* eq:leaving_compliance: stiff (s_o) only when pushed toward the obstacle */
        s_1 = leaving > 0.0 ? s_o : s_cb;
    }
    /* D_o (eq:obstacle_damping_values) in projector form; with |n| = 0 it is not part of D */
    double c_o = s_1 - s_cb;
    double d_o = (s_f - s_cb) / (1.0 + fabs(p_dot));
    if (n_norm > 0.0) {
        r.c = w * c_o;
        r.d = w * d_o;
    }
    for (int64_t i = 0; i < n; i++) h[i] = q_f[i] - p_dot * q_1[i];
    r.c_o = c_o;
    r.d_o = d_o;
    r.a_f = a_f;
    r.b_f = b_f;
    r.w = w;
    r.w_p = w_p;
    r.gamma_min = gamma_min;
    r.n_norm = n_norm;
    r.s_1 = s_1;
    r.s_cb = s_cb;
    return r;
}

/* Control force D (f - xdot) at one state (eq:control_command, without the gravity
 * term), norm-capped at params[MAX_FORCE] (paper sec. IV), written into out. */
PA_INLINE void pa_damping_force(const double *gamma, const double *normal, int64_t k,
                                const double *f, const double *xdot, const double *params,
                                double *weights, double *basis, double *out, int64_t n) {
    const double *q_f = PA_ROW(basis, PA_QF, n);
    const double *q_1 = PA_ROW(basis, PA_Q1, n);
    const double *h = PA_ROW(basis, PA_H, n);
    pa_damping r =
        pa_damping_coefficients(gamma, normal, k, f, xdot, params, weights, basis, n);
    double ef = 0.0;
    double e1 = 0.0;
    double eh = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double e = f[i] - xdot[i];
        ef += q_f[i] * e;
        e1 += q_1[i] * e;
        eh += h[i] * e;
    }
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double value = r.a * (f[i] - xdot[i]) + r.b * ef * q_f[i] + r.c * e1 * q_1[i] +
                       r.d * eh * h[i];
        out[i] = value;
        norm2 += value * value;
    }
    double cap = params[PA_MAX_FORCE];
    if (norm2 > cap * cap) {
        double scale = cap / sqrt(norm2);
        for (int64_t i = 0; i < n; i++) out[i] *= scale;
    }
}

/* The obstacle part of eq:damping_summation at one state, w D_o (f - xdot), norm-capped at
 * params[MAX_FORCE]: the force of a whole-arm control point (a body sphere), whose
 * velocity-following part belongs to the TCP's law. D_o (eq:obstacle_damping_values, with
 * the leaving compliance of eq:leaving_compliance) is SPD and w >= 0, so the point's
 * power xdot^T F obeys eq:passivity_condition with the damping w D_o. Returns w (the
 * danger weight, eq:weight_function) and writes Gamma = min_o Gamma_o into *gamma_min. */
PA_INLINE double pa_obstacle_damping_force(const double *gamma, const double *normal,
                                           int64_t k, const double *f, const double *xdot,
                                           const double *params, double *weights,
                                           double *basis, double *out, double *gamma_min,
                                           int64_t n) {
    const double *q_1 = PA_ROW(basis, PA_Q1, n);
    const double *h = PA_ROW(basis, PA_H, n);
    pa_damping r =
        pa_damping_coefficients(gamma, normal, k, f, xdot, params, weights, basis, n);
    *gamma_min = r.gamma_min;
    if (!(r.w > 0.0)) {
        for (int64_t i = 0; i < n; i++) out[i] = 0.0;
        return 0.0;
    }
    double e1 = 0.0;
    double eh = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double e = f[i] - xdot[i];
        e1 += q_1[i] * e;
        eh += h[i] * e;
    }
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double value =
            r.w * (r.s_cb * (f[i] - xdot[i]) + r.c_o * e1 * q_1[i] + r.d_o * eh * h[i]);
        out[i] = value;
        norm2 += value * value;
    }
    double cap = params[PA_MAX_FORCE];
    if (norm2 > cap * cap) {
        double scale = cap / sqrt(norm2);
        for (int64_t i = 0; i < n; i++) out[i] *= scale;
    }
    return r.w;
}

/* out (N, N) = a I + b q_f q_f^T + c q_1 q_1^T + d h h^T. */
PA_INLINE void pa_assemble(double a, double b, double c, double d, const double *basis,
                           double *out, int64_t n) {
    const double *q_f = PA_ROW(basis, PA_QF, n);
    const double *q_1 = PA_ROW(basis, PA_Q1, n);
    const double *h = PA_ROW(basis, PA_H, n);
    for (int64_t i = 0; i < n; i++) {
        for (int64_t j = 0; j < n; j++) {
            out[i * n + j] = b * q_f[i] * q_f[j] + c * q_1[i] * q_1[j] + d * h[i] * h[j];
        }
        out[i * n + i] += a;
    }
}

#endif
