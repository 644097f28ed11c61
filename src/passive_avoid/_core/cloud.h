/* Point clouds: nearest cloud point by a static k-d tree, and the cloud's Gamma, normal,
 * reference direction and distance (docs/obstacles.md, "Point clouds").
 *
 * The tree is implicit: the points are reordered so that, for every index range
 * [lo, hi) of more than PA_CLOUD_LEAF points, the median mid = (lo + hi) / 2 splits the
 * range along axis split[mid] (the axis of largest spread of the range), the points of
 * [lo, mid) lying at or below points[mid] along it and those of (mid, hi) at or above.
 * No node is stored beyond the split axis; a query descends by index arithmetic.
 */
#ifndef PASSIVE_AVOID_CLOUD_H
#define PASSIVE_AVOID_CLOUD_H

#include "geometry.h"

/* Ranges this small are scanned point by point. */
#define PA_CLOUD_LEAF 8
/* Deepest descent: ranges halve, so 2 * 64 covers any int64 count. */
#define PA_CLOUD_STACK 128

PA_INLINE void pa_cloud_swap(double *points, int64_t i, int64_t j, int64_t n) {
    for (int64_t a = 0; a < n; a++) {
        double t = points[i * n + a];
        points[i * n + a] = points[j * n + a];
        points[j * n + a] = t;
    }
}

/* Reorder points[lo, hi) so that position `mid` holds the element of rank mid - lo along
 * `axis`, smaller-or-equal ones before it and larger-or-equal ones after (quickselect,
 * median-of-three pivot). */
static void pa_cloud_select(double *points, int64_t lo, int64_t hi, int64_t mid,
                            int64_t axis, int64_t n) {
    while (hi - lo > 1) {
        int64_t last = hi - 1;
        int64_t middle = lo + (hi - lo) / 2;
        /* median of three into `last` as the pivot */
        double a = points[lo * n + axis], b = points[middle * n + axis];
        double c = points[last * n + axis];
        int64_t pivot_at = (a < b) ? ((b < c) ? middle : ((a < c) ? last : lo))
                                   : ((a < c) ? lo : ((b < c) ? last : middle));
        pa_cloud_swap(points, pivot_at, last, n);
        double pivot = points[last * n + axis];
        int64_t store = lo;
        for (int64_t i = lo; i < last; i++) {
            if (points[i * n + axis] < pivot) {
                pa_cloud_swap(points, i, store, n);
                store++;
            }
        }
        pa_cloud_swap(points, store, last, n);
        if (store == mid) return;
        if (store < mid) {
            lo = store + 1;
        } else {
            hi = store;
        }
    }
}

/* Build the implicit tree of the `count` points (count, n), reordering them in place;
 * split (count) receives the split axis of every range median (-1 elsewhere). */
static void pa_cloud_build(double *points, int64_t count, int64_t n, int64_t *split) {
    int64_t stack[2 * PA_CLOUD_STACK];
    int64_t top = 0;
    for (int64_t i = 0; i < count; i++) split[i] = -1;
    stack[top++] = 0;
    stack[top++] = count;
    while (top > 0) {
        int64_t hi = stack[--top];
        int64_t lo = stack[--top];
        if (hi - lo <= PA_CLOUD_LEAF) continue;
        int64_t axis = 0;
        double spread = -1.0;
        for (int64_t a = 0; a < n; a++) {
            double low = INFINITY, high = -INFINITY;
            for (int64_t i = lo; i < hi; i++) {
                low = pa_min(low, points[i * n + a]);
                high = pa_max(high, points[i * n + a]);
            }
            if (high - low > spread) {
                spread = high - low;
                axis = a;
            }
        }
        int64_t mid = lo + (hi - lo) / 2;
        pa_cloud_select(points, lo, hi, mid, axis, n);
        split[mid] = axis;
        stack[top++] = lo;
        stack[top++] = mid;
        stack[top++] = mid + 1;
        stack[top++] = hi;
    }
}

PA_INLINE double pa_cloud_distance2(const double *points, int64_t i, const double *x,
                                    int64_t n) {
    double d2 = 0.0;
    for (int64_t a = 0; a < n; a++) {
        double e = x[a] - points[i * n + a];
        d2 += e * e;
    }
    return d2;
}

/* Index (into the reordered points) of the point nearest to x; its squared distance
 * into *best_d2. Exact (ties: the first found). */
static int64_t pa_cloud_nearest(const double *points, const int64_t *split, int64_t count,
                                const double *x, int64_t n, double *best_d2) {
    int64_t stack[3 * PA_CLOUD_STACK];  /* (lo, hi) ranges still to visit, with a bound */
    double bounds[PA_CLOUD_STACK];      /* squared distance to the range's side, a lower bound */
    int64_t top = 0;
    int64_t best = 0;
    double best2 = INFINITY;
    stack[0] = 0;
    stack[1] = count;
    bounds[0] = 0.0;
    top = 1;
    while (top > 0) {
        top--;
        int64_t lo = stack[2 * top], hi = stack[2 * top + 1];
        if (bounds[top] >= best2) continue;
        while (hi - lo > PA_CLOUD_LEAF) {
            int64_t mid = lo + (hi - lo) / 2;
            int64_t axis = split[mid];
            double diff = x[axis] - points[mid * n + axis];
            double d2 = pa_cloud_distance2(points, mid, x, n);
            if (d2 < best2) {
                best2 = d2;
                best = mid;
            }
            int64_t near_lo = diff < 0.0 ? lo : mid + 1;
            int64_t near_hi = diff < 0.0 ? mid : hi;
            int64_t far_lo = diff < 0.0 ? mid + 1 : lo;
            int64_t far_hi = diff < 0.0 ? hi : mid;
            if (diff * diff < best2 && far_hi > far_lo && top < PA_CLOUD_STACK) {
                stack[2 * top] = far_lo;
                stack[2 * top + 1] = far_hi;
                bounds[top] = diff * diff;
                top++;
            }
            lo = near_lo;
            hi = near_hi;
        }
        for (int64_t i = lo; i < hi; i++) {
            double d2 = pa_cloud_distance2(points, i, x, n);
            if (d2 < best2) {
                best2 = d2;
                best = i;
            }
        }
    }
    *best_d2 = best2;
    return best;
}

/* The cloud at the world point x: Gamma, unit normal (from the nearest point; from the
 * reference point where x is a cloud point), unit reference direction (both in world
 * coordinates) and the signed distance d = |x - p*| - size (size = radius + margin +
 * inflation), with Gamma = 1 + d / R0 outside and 1 / (1 - d / R0) inside a point's ball.
 * The cloud's frame: origin `center`, rotation `rotation` (N, N, row-major, columns the
 * local axes); `local` (N) is scratch. */
PA_INLINE double pa_cloud_point(const double *points, const int64_t *split, int64_t count,
                                const double *center, const double *rotation,
                                const double *reference, double size, double scaling,
                                const double *x, double *local, double *normal,
                                double *ref_dir, double *distance, int64_t n) {
    for (int64_t i = 0; i < n; i++) {
        double acc = 0.0;
        for (int64_t j = 0; j < n; j++) acc += rotation[j * n + i] * (x[j] - center[j]);
        local[i] = acc;
    }
    double nearest2;
    int64_t i = pa_cloud_nearest(points, split, count, local, n, &nearest2);
    double nearest = sqrt(nearest2);
    double ref2 = 0.0;
    for (int64_t a = 0; a < n; a++) ref2 += (local[a] - reference[a]) * (local[a] - reference[a]);
    double ref_norm = sqrt(ref2);
    /* world-frame directions: R times the local ones */
    for (int64_t a = 0; a < n; a++) {
        double r = 0.0, g = 0.0;
        for (int64_t b = 0; b < n; b++) {
            double rb = ref_norm > 0.0 ? (local[b] - reference[b]) / ref_norm : (b == 0);
            double gb = nearest > 0.0 ? (local[b] - points[i * n + b]) / nearest : rb;
            r += rotation[a * n + b] * rb;
            g += rotation[a * n + b] * gb;
        }
        ref_dir[a] = r;
        normal[a] = g;
    }
    double d = nearest - size;
    *distance = d;
    double scaled = d / scaling;
    return scaled >= 0.0 ? 1.0 + scaled : 1.0 / (1.0 - scaled);
}

#endif
