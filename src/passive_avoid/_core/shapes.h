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
#define PA_CAPSULE 3
#define PA_CYLINDER 4
#define PA_HALF_SPACE 5
/* A boundary obstacle (its free space is the inside of a bounded shape): PA_BOUNDARY plus
 * the code of that shape. */
#define PA_BOUNDARY 16

/* Largest Gamma returned (a boundary obstacle at its reference point): finite, so that the
 * weights 1 / (Gamma - 1) stay normal numbers. */
#define PA_MAX_GAMMA 1e300

/* Newton steps at most along the ray to a rounded shape (typically 2-4 are taken). */
#define PA_NEWTON_STEPS 60

/* Whether `kind` is one of the shapes with an exact Euclidean distance (the rounded
 * convex shapes: boxes, capsules, cylinders). */
PA_INLINE int pa_is_rounded(int64_t kind) {
    return kind == PA_CUBOID || kind == PA_CAPSULE || kind == PA_CYLINDER;
}

/* ---- rounded convex shapes: boxes, capsules, cylinders ------------------------------
 * Each is the Minkowski sum of a convex core and a ball of radius shape[n] (rounded edges
 * and corners); shape[n + 1] > 0 selects the Euclidean Gamma outside.
 * - box: core half lengths h = shape[0..n-1];
 * - capsule: a box whose core is the segment along the last local axis (half length
 *   shape[n-1], the other half lengths 0); any N;
 * - cylinder (3-D): core radius shape[0] about the local z axis, half length shape[1].
 * Reading (box distance): with distance = "euclidean" (default) Gamma outside is
 * 1 + sdf(x) / R0 with sdf the exact Euclidean distance to the inflated shape and the
 * normal its gradient, i.e. the direction from the nearest core point. This is what the
 * authors' box experiments compute, and only it reproduces their numbers. "ray" (boxes
 * only) uses the paper's ray formula 1 + (|x - x_r| - rho(u)) / R0. Inside, both use
 * Gamma = |x - x_r| / rho(u).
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

/* Exact signed Euclidean distance from `p` to the rounded cylinder (3-D): the rounded-box
 * distance in the (radial, axial) half plane. Writes work[OFFSET] as the box does. */
PA_INLINE double pa_rounded_cylinder_distance(double *work, const double *p,
                                              const double *shape, int64_t n) {
    double *offset = PA_ROW(work, PA_OFFSET, n);
    double radius = shape[n];
    double radial = sqrt(p[0] * p[0] + p[1] * p[1]);
    double radial_excess = radial - shape[0];
    double axial_excess = fabs(p[2]) - shape[1];
    double outside = 0.0;
    for (int64_t i = 0; i < n; i++) offset[i] = 0.0;
    if (radial_excess > 0.0) { /* then radial > shape[0] > 0 */
        double scale = radial_excess / radial;
        offset[0] = p[0] * scale;
        offset[1] = p[1] * scale;
        outside += radial_excess * radial_excess;
    }
    if (axial_excess > 0.0) {
        offset[2] = p[2] >= 0.0 ? axial_excess : -axial_excess;
        outside += axial_excess * axial_excess;
    }
    if (outside > 0.0) return sqrt(outside) - radius;
    return pa_max(radial_excess, axial_excess) - radius;
}

/* Signed distance to the rounded shape `kind`; writes work[OFFSET]. */
PA_INLINE double pa_rounded_distance(int64_t kind, double *work, const double *p,
                                     const double *shape, int64_t n) {
    if (kind == PA_CYLINDER) return pa_rounded_cylinder_distance(work, p, shape, n);
    return pa_rounded_box_distance(work, p, shape, n);
}

/* Unit gradient of pa_rounded_distance at `p` -> work[G].
 *
 * Uses work[OFFSET] from that call; on the core (zero offset) the normal of the core face
 * with the largest excess (box: the axis; cylinder: radial or axial). */
PA_INLINE void pa_rounded_gradient(int64_t kind, double *work, const double *p,
                                   const double *shape, int64_t n) {
    const double *offset = PA_ROW(work, PA_OFFSET, n);
    double *g = PA_ROW(work, PA_G, n);
    double norm2 = 0.0;
    for (int64_t i = 0; i < n; i++) norm2 += offset[i] * offset[i];
    if (norm2 > 0.0) {
        double scale = 1.0 / sqrt(norm2);
        for (int64_t i = 0; i < n; i++) g[i] = offset[i] * scale;
        return;
    }
    for (int64_t i = 0; i < n; i++) g[i] = 0.0;
    if (kind == PA_CYLINDER) {
        double radial = sqrt(p[0] * p[0] + p[1] * p[1]);
        if (radial - shape[0] >= fabs(p[2]) - shape[1]) {
            if (radial > 0.0) {
                g[0] = p[0] / radial;
                g[1] = p[1] / radial;
            } else {
                g[0] = 1.0;
            }
        } else {
            g[2] = p[2] >= 0.0 ? 1.0 : -1.0;
        }
        return;
    }
    int64_t best = 0;
    double best_excess = -INFINITY;
    for (int64_t i = 0; i < n; i++) {
        double excess = fabs(p[i]) - shape[i];
        if (excess > best_excess) {
            best = i;
            best_excess = excess;
        }
    }
    g[best] = p[best] >= 0.0 ? 1.0 : -1.0;
}

/* Half length along local axis i of the box enclosing the core of rounded shape `kind`. */
PA_INLINE double pa_core_extent(int64_t kind, const double *shape, int64_t i) {
    if (kind == PA_CYLINDER) return i < 2 ? shape[0] : shape[1];
    return shape[i];
}

/* Ray from the reference point along u = work[U] to the rounded shape; returns rho.
 *
 * Starts at the exit point of the enclosing box grown by the radius (slab method), which
 * lies on or outside the rounded shape, then runs Newton steps on the signed distance
 * along the ray. That function is convex with a single root, so Newton converges
 * monotonically from the outside (typically in 2-4 steps). Writes the surface gradient
 * into work[G]. */
PA_INLINE double pa_rounded_boundary(int64_t kind, double *work, const double *reference,
                                     const double *shape, int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    const double *g = PA_ROW(work, PA_G, n);
    double *point = PA_ROW(work, PA_POINT, n);
    double radius = shape[n];
    double rho = INFINITY;
    double largest = 0.0;
    for (int64_t i = 0; i < n; i++) {
        double half = pa_core_extent(kind, shape, i);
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
        double signed_distance = pa_rounded_distance(kind, work, point, shape, n);
        if (signed_distance <= tolerance) break;
        pa_rounded_gradient(kind, work, point, shape, n);
        double slope = 0.0;
        for (int64_t i = 0; i < n; i++) slope += g[i] * u[i];
        rho -= signed_distance / slope;
    }
    pa_rounded_gradient(kind, work, point, shape, n);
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

/* ---- half-spaces ---------------------------------------------------------------------
 * The free side is where the last local axis (the outward normal n) points; shape[0] is
 * the margin. With d = n . (x - point) - margin: Gamma = 1 + d / R0 for d >= 0 and
 * 1 / (1 - d / R0) below (continuous, monotone, positive). The reference point lies at
 * infinity on the side -n, so the reference direction is n everywhere.
 */

/* ---- inflation: a per-point radius ------------------------------------------------------
 * Evaluating at a point with an inflation radius r >= 0 evaluates the obstacle grown by r
 * (the obstacles a sphere of radius r around the point must avoid):
 * - rounded shapes and half-spaces: exact, the rounding radius (offset) grows by r, so
 *   the signed distance is the point's distance minus r;
 * - ellipsoids: semi-axes + r, star shapes: rho + r (the readings of their margins);
 * - boundary obstacles: the free space shrinks by s = min(r, depth / 2), with depth the
 *   depth of the reference point in the shape (exact for rounded shapes while
 *   r <= depth / 2; a sphere too large for the room leaves the reference point inside the
 *   shrunk shape), the rest r - s is taken off the signed distance only.
 */

/* The shape block of obstacle kind `kind` at inflation radius `inflation`, copied into
 * work[PA_SHAPE]; *rest receives the part of the inflation not applied to it. */
PA_INLINE const double *pa_inflated_shape(int64_t kind, int boundary, const double *shape,
                                          const double *reference, double inflation,
                                          double *work, double *rest, int64_t n) {
    double *out = PA_ROW(work, PA_SHAPE, n);
    for (int64_t i = 0; i < n + 2; i++) out[i] = shape[i];
    *rest = 0.0;
    if (!boundary) {
        if (pa_is_rounded(kind)) {
            out[n] += inflation;
        } else if (kind == PA_ELLIPSOID) {
            for (int64_t i = 0; i < n; i++) out[i] += inflation;
        } else {
            out[0] += inflation;
        }
        return out;
    }
    double depth;
    if (pa_is_rounded(kind)) {
        depth = -pa_rounded_distance(kind, work, reference, shape, n);
    } else if (kind == PA_ELLIPSOID) {
        double q2 = 0.0;
        double smallest = INFINITY;
        for (int64_t i = 0; i < n; i++) {
            double ratio = reference[i] / shape[i];
            q2 += ratio * ratio;
            smallest = pa_min(smallest, shape[i]);
        }
        depth = smallest * (1.0 - sqrt(q2)); /* the ellipsoid with axes - s holds x_r */
    } else {
        depth = shape[0] - fabs(shape[1]);
    }
    double shrink = pa_min(inflation, 0.5 * depth);
    *rest = inflation - shrink;
    if (pa_is_rounded(kind)) {
        if (shrink <= out[n]) {
            out[n] -= shrink;
        } else {
            double excess = shrink - out[n];
            out[n] = 0.0;
            int64_t axes = kind == PA_CYLINDER ? 2 : n;
            for (int64_t i = 0; i < axes; i++) out[i] = pa_max(out[i] - excess, 0.0);
        }
    } else if (kind == PA_ELLIPSOID) {
        for (int64_t i = 0; i < n; i++) out[i] -= shrink;
    } else {
        out[0] -= shrink;
    }
    return out;
}

/* ---- one obstacle, K obstacles ------------------------------------------------------ */

/* Gamma of a bounded shape at the local point work[LOCAL] with unit ray direction work[U]
 * at distance `dist` from the reference point; the unit normal (local frame) goes to
 * work[G_LOCAL], the signed distance to *sdf and the ray boundary distance to *rho
 * (computed whenever the point is inside). */
PA_INLINE double pa_shape_gamma(int64_t kind, double *work, const double *reference,
                                const double *shape, double dist, double scaling,
                                double *sdf, double *rho, int64_t n) {
    const double *local = PA_ROW(work, PA_LOCAL, n);
    double *g_local = PA_ROW(work, PA_G_LOCAL, n);
    const double *offset = PA_ROW(work, PA_OFFSET, n);
    double g;
    if (pa_is_rounded(kind)) {
        double signed_distance = pa_rounded_distance(kind, work, local, shape, n);
        double radius = shape[n];
        *sdf = signed_distance;
        *rho = INFINITY;
        if (shape[n + 1] > 0.0 && signed_distance > 0.0) {
            /* Euclidean outside: no ray geometry; the gradient is offset / |offset| and
             * |offset| = signed + radius (the point is outside the core) */
            g = 1.0 + signed_distance / scaling;
            double inverse = 1.0 / (signed_distance + radius);
            for (int64_t i = 0; i < n; i++) g_local[i] = offset[i] * inverse;
        } else {
            *rho = pa_rounded_boundary(kind, work, reference, shape, n);
            g = pa_ray_gamma(work, dist, *rho, scaling, n);
        }
    } else {
        if (kind == PA_ELLIPSOID) {
            *rho = pa_ellipsoid_boundary(work, reference, shape, n);
        } else {
            *rho = pa_star_boundary(work, shape, n);
        }
        *sdf = dist - *rho;
        g = pa_ray_gamma(work, dist, *rho, scaling, n);
    }
    return g;
}

/* Boundary obstacle: turn the shape's Gamma `g` (normal in work[G_LOCAL]) at a point at
 * distance `dist` from the reference point into the boundary's, in place.
 *
 * Reading (boundary): in the wall (outside the shape) Gamma_b = 1 / Gamma_shape; in the
 * free space, with t = dist / rho, Gamma_b = 1 + rho (1 - t) / (R0 t): 1 on the wall,
 * ~ 1 + (distance to the wall along the ray) / R0 near it, growing to infinity (capped
 * at PA_MAX_GAMMA) at the reference point, so that the boundary's influence vanishes
 * there. The normal is grad Gamma_b / |grad Gamma_b|, into the free space: in the free
 * space (1 - t) u - (2 - t) g / <g, u>; it is continuous across the wall. */
PA_INLINE double pa_boundary_gamma(double *work, double g, double dist, double rho,
                                   double scaling, int64_t n) {
    const double *u = PA_ROW(work, PA_U, n);
    double *normal = PA_ROW(work, PA_G_LOCAL, n);
    if (g >= 1.0) {
        for (int64_t i = 0; i < n; i++) normal[i] = -normal[i];
        return 1.0 / g;
    }
    double t = dist / rho;
    double gu = 0.0;
    for (int64_t i = 0; i < n; i++) gu += normal[i] * u[i];
    double along = 1.0 - t;
    double across = (2.0 - t) / gu;
    for (int64_t i = 0; i < n; i++) normal[i] = along * u[i] - across * normal[i];
    pa_normalize(normal, n);
    double value = 1.0 + rho * (1.0 - t) / (scaling * t);
    return value <= PA_MAX_GAMMA ? value : PA_MAX_GAMMA;
}

/* Evaluate obstacle (`kind`, parameter row `prm`) at the point x (eq:distance_function),
 * inflated by `inflation` >= 0 [m]; writes *gamma and the signed distance *distance.
 *
 * Writes the unit outward normal grad Gamma / |grad Gamma| into `normal` and the unit
 * reference direction (eq:modulated_ds) into `ref_dir`, in world coordinates: (x - x_r) /
 * |x - x_r| (at the reference point itself, where Gamma = 0, the local first axis), its
 * opposite for a boundary obstacle (so that r . n > 0 in the free space), the normal for
 * a half-space. `work` is scratch (PA_WORK_ROWS, N). */
PA_INLINE void pa_evaluate_obstacle(const double *x, int64_t kind, const double *prm,
                                    double *work, double *normal, double *ref_dir,
                                    double *gamma, double *distance, double inflation,
                                    int64_t n) {
    pa_layout l = pa_layout_of(n);
    const double *reference = prm + l.reference;
    const double *shape = prm + l.shape;
    double scaling = prm[l.scaling];
    double *local = PA_ROW(work, PA_LOCAL, n);
    double *u = PA_ROW(work, PA_U, n);
    double *g_local = PA_ROW(work, PA_G_LOCAL, n);
    pa_to_local(x, prm, l.rotation, local, n);
    if (kind == PA_HALF_SPACE) {
        double d = local[n - 1] - shape[0] - inflation;
        *gamma = d >= 0.0 ? 1.0 + d / scaling : 1.0 / (1.0 - d / scaling);
        *distance = d;
        for (int64_t i = 0; i < n; i++) {
            normal[i] = prm[l.rotation + i * n + (n - 1)];
            ref_dir[i] = normal[i];
        }
        return;
    }
    int boundary = kind >= PA_BOUNDARY;
    int64_t shape_kind = boundary ? kind - PA_BOUNDARY : kind;
    double rest = 0.0;
    if (inflation != 0.0) {
        shape = pa_inflated_shape(shape_kind, boundary, shape, reference, inflation, work,
                                  &rest, n);
    }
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

    double signed_distance, rho;
    double g = pa_shape_gamma(shape_kind, work, reference, shape, dist, scaling,
                              &signed_distance, &rho, n);
    if (boundary) {
        g = pa_boundary_gamma(work, g, dist, rho, scaling, n);
        signed_distance = -signed_distance - rest;
        for (int64_t i = 0; i < n; i++) u[i] = -u[i];
    }

    /* both rows are unit vectors and R is orthonormal: no renormalisation needed */
    pa_to_world(g_local, prm, l.rotation, normal, n);
    pa_to_world(u, prm, l.rotation, ref_dir, n);
    *gamma = g;
    *distance = signed_distance;
}

/* All K obstacles at x, inflated by `inflation` [m]: fills gamma (K), normal (K, N),
 * ref_dir (K, N) and distance (K). `params` has rows of `stride` values. */
PA_INLINE void pa_evaluate_point(const double *x, const int64_t *kinds, const double *params,
                                 int64_t stride, int64_t k, double *work, double *gamma,
                                 double *normal, double *ref_dir, double *distance,
                                 double inflation, int64_t n) {
    for (int64_t o = 0; o < k; o++) {
        pa_evaluate_obstacle(x, kinds[o], params + o * stride, work, PA_ROW(normal, o, n),
                             PA_ROW(ref_dir, o, n), gamma + o, distance + o, inflation, n);
    }
}

#endif
