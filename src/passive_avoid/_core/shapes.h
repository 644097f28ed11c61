/* Obstacle shapes and the geometry of K obstacles at one point (eq:distance_function).
 *
 * pa_evaluate_obstacle is the single implementation of eq:distance_function and of the
 * normals for every shape; the shape-specific ray geometry (boundary distance rho(u)
 * along the ray from the reference point, and the surface gradient there) is selected by
 * the shape code (Obstacle.kind).
 */
#ifndef PASSIVE_AVOID_SHAPES_H
#define PASSIVE_AVOID_SHAPES_H

#include "geometry.h"

/* Shape codes (Obstacle.kind). */
#define PA_ELLIPSOID 0
#define PA_CUBOID 1
#define PA_STAR 2

/* Newton steps at most along the ray to a rounded box (typically 2-4 are taken). */
#define PA_NEWTON_STEPS 60

/* ---- boxes --------------------------------------------------------------------------
 * Reading (box distance): with distance = "euclidean" (default) Gamma outside is
 * 1 + sdf(x) / R0 with sdf the exact Euclidean distance to the inflated box and the normal
 * its gradient, i.e. the direction from the nearest core-box point. This is what the
 * authors' box experiments compute, and only it reproduces their numbers. "ray" uses the
 * paper's ray formula 1 + (|x - x_r| - rho(u)) / R0. Inside, both use
 * Gamma = |x - x_r| / rho(u). The inflated box is the Minkowski sum of the core box and a
 * ball of radius `margin` (rounded edges and corners).
 */

/* Exact signed Euclidean distance from `p` to the rounded box.
 *
 * `shape` holds the core half lengths h (N) and the rounding radius. Writes
 * work[OFFSET] = p - clamp(p, -h, h), the vector from the nearest core-box point to p. */
PA_INLINE double pa_rounded_box_distance(double *work, const double *p, const double *shape,
                                         int64_t n) {
    double *offset = PA_ROW(work, PA_OFFSET, n);
    double radius = shape[n];
    double outside = 0.0;
    double inside = -INFINITY;
    for (int64_t i = 0; i < n; i++) {
        double pi = p[i];
        double excess = fabs(pi) - shape[i];
        if (excess > 0.0) {
            offset[i] = pi >= 0.0 ? excess : -excess;
            outside += excess * excess;
        } else {
            offset[i] = 0.0;
        }
        inside = pa_max(inside, excess);
    }
    if (outside > 0.0) return sqrt(outside) - radius;
    return inside - radius;
}

/* Unit gradient of pa_rounded_box_distance at `p` -> work[G].
 *
 * Uses work[OFFSET] from that call; on the core box (zero offset) the face normal of the
 * axis with the largest excess. */
PA_INLINE void pa_rounded_box_gradient(double *work, const double *p, const double *shape,
                                       int64_t n) {
    const double *offset = PA_ROW(work, PA_OFFSET, n);
    double *g = PA_ROW(work, PA_G, n);
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) norm2 += offset[i] * offset[i];
    if (norm2 > 0.0) {
        double scale = 1.0 / sqrt(norm2);
        for (int64_t i = 0; i < n; i++) g[i] = offset[i] * scale;
        return;
    }
    int64_t best = 0;
    double best_excess = -INFINITY;
    for (int64_t i = 0; i < n; i++) {
        g[i] = 0.0;
        double excess = fabs(p[i]) - shape[i];
        if (excess > best_excess) {
            best = i;
            best_excess = excess;
        }
    }
    g[best] = p[best] >= 0.0 ? 1.0 : -1.0;
}

/* Ray from the reference point along u = work[U] to the rounded box; returns rho.
 *
 * Starts at the exit point of the box grown by the radius (slab method), which lies on or
 * outside the rounded box, then runs Newton steps on the signed distance along the ray.
 * That function is convex with a single root, so Newton converges monotonically from the
 * outside (typically in 2-4 steps). Writes the surface gradient into work[G]. */
PA_INLINE double pa_rounded_box_boundary(double *work, const double *reference,
                                         const double *shape, int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    const double *g = PA_ROW(work, PA_G, n);
    double *point = PA_ROW(work, PA_POINT, n);
    double radius = shape[n];
    double rho = INFINITY;
    double largest = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double half = shape[i];
        largest = pa_max(largest, half);
        double ui = u[i];
        if (ui > 0.0) {
            rho = pa_min(rho, (half + radius - reference[i]) / ui);
        } else if (ui < 0.0) {
            rho = pa_min(rho, (-half - radius - reference[i]) / ui);
        }
    }
    double tolerance = 1e-14 * (radius + largest);
    for (int step = 0; step < PA_NEWTON_STEPS; step++) {
        for (int64_t i = 0; i < n; i++) point[i] = reference[i] + rho * u[i];
        double signed_distance = pa_rounded_box_distance(work, point, shape, n);
        if (signed_distance <= tolerance) break;
        pa_rounded_box_gradient(work, point, shape, n);
        double slope = 0.0;
        for (int64_t i = 0; i < n; i++) slope += g[i] * u[i];
        rho -= signed_distance / slope;
    }
    pa_rounded_box_gradient(work, point, shape, n);
    return rho;
}

/* ---- ellipsoids ---------------------------------------------------------------------
 * The inflated shape has semi-axes semi_axes + margin, so that
 * rho(u) = 1 / |A^{-1} R^T u| with A = diag(semi_axes + margin) for a centered reference
 * point. The distance is the ray distance |x - x_r| - rho(u) (the paper's |x - x_b|),
 * negative inside.
 */

/* Ray from the reference point along u = work[U] to sum (p_i / a_i)^2 = 1.
 *
 * `axes` holds the (inflated) semi-axes. Solves the quadratic for the positive root
 * (stable form) and writes the surface gradient p / a^2 at the boundary point into
 * work[G]. Returns rho. */
PA_INLINE double pa_ellipsoid_boundary(double *work, const double *reference,
                                       const double *axes, int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    double *g = PA_ROW(work, PA_G, n);
    double a = 0.0;
    double b = 0.0;
    double c = -1.0;
    for (int64_t i = 0; i < n; i++) {
        double ui = u[i] / axes[i];
        double ri = reference[i] / axes[i];
        a += ui * ui;
        b += 2.0 * ri * ui;
        c += ri * ri;
    }
    double root = sqrt(pa_max(b * b - 4.0 * a * c, 0.0));
    double rho = b > 0.0 ? -2.0 * c / (b + root) : (root - b) / (2.0 * a);
    for (int64_t i = 0; i < n; i++) {
        double axis = axes[i];
        g[i] = (reference[i] + rho * u[i]) / (axis * axis);
    }
    return rho;
}

/* ---- star shapes (2-D) --------------------------------------------------------------
 * rho(theta) = radius + amplitude cos(n_lobes theta) + margin, theta measured in the
 * local frame; the reference point is the center. The distance is the radial distance
 * |x - c| - rho(theta).
 */

/* rho along work[U]; `shape` = (radius + margin, amplitude, lobes). The implicit surface
 * |p| - rho(theta(p)) = 0 has gradient u - (rho'(theta) / rho) e_theta, written into
 * work[G]. Returns rho. */
PA_INLINE double pa_star_boundary(double *work, const double *shape, int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    double *g = PA_ROW(work, PA_G, n);
    double u0 = u[0];
    double u1 = u[1];
    double theta = atan2(u1, u0);
    double amplitude = shape[1];
    double lobes = shape[2];
    double rho = shape[0] + amplitude * cos(lobes * theta);
    double slope = -amplitude * lobes * sin(lobes * theta) / rho;
    g[0] = u0 + slope * u1;
    g[1] = u1 - slope * u0;
    return rho;
}

/* ---- one obstacle, K obstacles ------------------------------------------------------ */

/* Evaluate obstacle (`kind`, parameter row `prm`) at the point x (eq:distance_function);
 * writes *gamma and the signed distance *distance.
 *
 * Writes the unit outward normal grad Gamma / |grad Gamma| into `normal` and the unit
 * reference direction (x - x_r) / |x - x_r| (eq:modulated_ds) into `ref_dir`, in world
 * coordinates. At the reference point itself (Gamma = 0) the direction is the local first
 * axis. `work` is scratch (PA_WORK_ROWS, N). */
PA_INLINE void pa_evaluate_obstacle(const double *x, int64_t kind, const double *prm,
                                    double *work, double *normal, double *ref_dir,
                                    double *gamma, double *distance, int64_t n) {
    pa_layout l = pa_layout_of(n);
    const double *reference = prm + l.reference;
    const double *shape = prm + l.shape;
    double scaling = prm[l.scaling];
    double *local = PA_ROW(work, PA_LOCAL, n);
    double *u = PA_ROW(work, PA_U, n);
    double *g_local = PA_ROW(work, PA_G_LOCAL, n);
    const double *offset = PA_ROW(work, PA_OFFSET, n);
    pa_to_local(x, prm, l.rotation, local, n);
    double dist2 = 0.0;
    for (int64_t i = 0; i < n; i++) {
        u[i] = local[i] - reference[i];
        dist2 += u[i] * u[i];
    }
    double dist = sqrt(dist2);
    if (dist > 0.0) {
        double inverse = 1.0 / dist;
        for (int64_t i = 0; i < n; i++) u[i] *= inverse;
    } else {
        for (int64_t i = 0; i < n; i++) u[i] = 0.0;
        u[0] = 1.0;
    }

    double g, signed_distance, rho;
    if (kind == PA_CUBOID) {
        signed_distance = pa_rounded_box_distance(work, local, shape, n);
        double radius = shape[n];
        if (shape[n + 1] > 0.0 && signed_distance > 0.0) {
            /* Euclidean box outside: no ray geometry; the gradient is offset / |offset|
             * and |offset| = signed + radius (the point is outside the core box) */
            g = 1.0 + signed_distance / scaling;
            double inverse = 1.0 / (signed_distance + radius);
            for (int64_t i = 0; i < n; i++) g_local[i] = offset[i] * inverse;
        } else {
            rho = pa_rounded_box_boundary(work, reference, shape, n);
            g = pa_ray_gamma(work, dist, rho, scaling, n);
        }
    } else {
        if (kind == PA_ELLIPSOID) {
            rho = pa_ellipsoid_boundary(work, reference, shape, n);
        } else {
            rho = pa_star_boundary(work, shape, n);
        }
        signed_distance = dist - rho;
        g = pa_ray_gamma(work, dist, rho, scaling, n);
    }

    /* both rows are unit vectors and R is orthonormal: no renormalisation needed */
    pa_to_world(g_local, prm, l.rotation, normal, n);
    pa_to_world(u, prm, l.rotation, ref_dir, n);
    *gamma = g;
    *distance = signed_distance;
}

/* All K obstacles at x: fills gamma (K), normal (K, N), ref_dir (K, N) and distance (K).
 * `params` has rows of `stride` values. */
PA_INLINE void pa_evaluate_point(const double *x, const int64_t *kinds, const double *params,
                                 int64_t stride, int64_t k, double *work, double *gamma,
                                 double *normal, double *ref_dir, double *distance,
                                 int64_t n) {
    for (int64_t o = 0; o < k; o++) {
        pa_evaluate_obstacle(x, kinds[o], params + o * stride, work, PA_ROW(normal, o, n),
                             PA_ROW(ref_dir, o, n), gamma + o, distance + o, n);
    }
}

#endif
