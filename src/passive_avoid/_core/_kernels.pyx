# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
# cython: cdivision=True, embedsignature=True
"""Thin wrappers around the compiled core (the C headers in this folder).

Each batch kernel takes the batch size first (kept from the original call signatures;
the kernels read the sizes from the arrays) and then C-contiguous float64 arrays (int64
for the obstacle kinds). Inputs are ``const`` views, so read-only arrays are accepted.
Shapes are checked (a mismatch raises ``ValueError``: a bug in the caller, never bad
user input); values are not, except by the kernels' own NaN/inf scan, whose result is the
return value. The C code runs without the GIL.
"""

from libc.stdint cimport int64_t

import numpy as np

cdef extern from "kernels.h" nogil:
    double PA_MAX_MAGNITUDE
    int PA_CHUNK, PA_PARALLEL_THRESHOLD, PA_DYNAMIC_CHUNKS, PA_NO_MEMORY, PA_OPENMP
    int PA_ELLIPSOID, PA_CUBOID, PA_STAR
    int PA_GIVEN, PA_LINEAR, PA_CONSTANT, PA_ROTATED
    int PA_EULER, PA_SEMI_IMPLICIT, PA_TRAPEZOID
    int PA_S_OBSTACLE, PA_S_FOLLOW, PA_S_COMPLIANT, PA_GAMMA_CRITICAL, PA_SPEED_CRITICAL
    int PA_MAX_FORCE, PA_N_PARAMETERS, PA_WORK_ROWS, PA_LOCAL

    ctypedef struct pa_layout:
        int64_t rotation, reference, shape, scaling, linear, angular, size

    ctypedef struct pa_closed_loop:
        int64_t m, n, k, stride
        const double *x
        const double *xdot
        const double *seen
        const int64_t *kinds
        const double *params
        int modulate, aware, moving, tail_effect
        int64_t base_kind
        const double *base_params
        const double *base_given
        const double *controller
        const double *impulse
        const double *noise_v
        const double *sigma_v
        const double *noise_x
        const double *sigma_x
        const double *inverse_mass
        double dt
        int64_t scheme
        double *desired
        double *force
        double *total
        double *force_norm
        double *gamma_min
        double *distance_min
        double *x_out
        double *xdot_out

    pa_layout pa_layout_of(int64_t n)
    int64_t pa_first_bad(const double *values, int64_t count)
    double pa_rounded_box_distance(double *work, const double *p, const double *shape,
                                   int64_t n)
    int64_t pa_evaluate_obstacles(int64_t m, int64_t n, int64_t k, int64_t stride,
                                  const double *points, const int64_t *kinds,
                                  const double *params, double *gamma, double *normal,
                                  double *ref_dir, double *distance)
    int64_t pa_obstacle_velocities(int64_t m, int64_t n, int64_t k, int64_t stride,
                                   const double *points, const double *params, double *out)
    int64_t pa_base_velocities(int64_t m, int64_t n, int64_t kind, const double *params,
                               const double *points, int check, double *out)
    int64_t pa_modulate(int64_t m, int64_t n, int64_t k, const double *gamma,
                        const double *normal, const double *ref_dir, const double *base,
                        const double *velocity, int tail_effect, double *out)
    int64_t pa_avoid(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                     const int64_t *kinds, const double *params, int moving,
                     int64_t base_kind, const double *base_params, const double *base_given,
                     int tail_effect, int check, double *out)
    int64_t pa_forces(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                      const double *xdot, const double *f, const int64_t *kinds,
                      const double *params, const double *controller, int check,
                      double *out)
    int64_t pa_forces_from_geometry(int64_t m, int64_t n, int64_t k, const double *gamma,
                                    const double *normal, const double *f,
                                    const double *xdot, const double *controller,
                                    double *out)
    int64_t pa_damping_matrices(int64_t m, int64_t n, int64_t k, const double *gamma,
                                const double *normal, const double *f, const double *xdot,
                                const double *params, double *out)
    int64_t pa_diagnostics(int64_t m, int64_t n, int64_t k, const double *gamma,
                           const double *normal, const double *f, const double *xdot,
                           const double *params, double *matrices, double *vectors,
                           double *scalars)
    int64_t pa_integrate(int64_t m, int64_t n, const double *x, const double *xdot,
                         const double *force, const double *inverse_mass, double dt,
                         int64_t scheme, int check, double *x_out, double *xdot_out)
    int64_t pa_closed_loop_any(const pa_closed_loop *a)
    int64_t pa_closed_loop_2d(const pa_closed_loop *a)


#: Largest accepted magnitude of any input coordinate [m, m/s, N]: beyond it squares
#: overflow float64 inside norms; no robot workspace comes near it.
MAX_MAGNITUDE = PA_MAX_MAGNITUDE
#: Points per work chunk (scratch is allocated once per chunk).
CHUNK = PA_CHUNK
#: Batches at least this large run multi-threaded (if built with OpenMP).
PARALLEL_THRESHOLD = PA_PARALLEL_THRESHOLD
#: Chunks an OpenMP thread takes at a time (dynamic schedule).
DYNAMIC_CHUNKS = PA_DYNAMIC_CHUNKS
#: Whether the core was compiled with OpenMP (else every batch runs on one thread).
OPENMP = bool(PA_OPENMP)
#: Dimensions with a closed-loop kernel of their own (constant loop lengths).
SPECIALISED_DIMENSIONS = (2,)

ELLIPSOID = PA_ELLIPSOID
CUBOID = PA_CUBOID
STAR = PA_STAR
GIVEN = PA_GIVEN
LINEAR = PA_LINEAR
CONSTANT = PA_CONSTANT
ROTATED = PA_ROTATED
EULER = PA_EULER
SEMI_IMPLICIT = PA_SEMI_IMPLICIT
TRAPEZOID = PA_TRAPEZOID
S_OBSTACLE = PA_S_OBSTACLE
S_FOLLOW = PA_S_FOLLOW
S_COMPLIANT = PA_S_COMPLIANT
GAMMA_CRITICAL = PA_GAMMA_CRITICAL
SPEED_CRITICAL = PA_SPEED_CRITICAL
MAX_FORCE = PA_MAX_FORCE
N_PARAMETERS = PA_N_PARAMETERS


# ---- pointers into views; NULL for an empty view (never index an empty one) ----------

cdef inline const double *in1(const double[::1] a) noexcept:
    return &a[0] if a.shape[0] > 0 else NULL

cdef inline const double *in2(const double[:, ::1] a) noexcept:
    return &a[0, 0] if a.shape[0] > 0 and a.shape[1] > 0 else NULL

cdef inline const double *in3(const double[:, :, ::1] a) noexcept:
    return &a[0, 0, 0] if a.shape[0] > 0 and a.shape[1] > 0 and a.shape[2] > 0 else NULL

cdef inline const int64_t *ints(const int64_t[::1] a) noexcept:
    return &a[0] if a.shape[0] > 0 else NULL

cdef inline double *out1(double[::1] a) noexcept:
    return &a[0] if a.shape[0] > 0 else NULL

cdef inline double *out2(double[:, ::1] a) noexcept:
    return &a[0, 0] if a.shape[0] > 0 and a.shape[1] > 0 else NULL

cdef inline double *out3(double[:, :, ::1] a) noexcept:
    return &a[0, 0, 0] if a.shape[0] > 0 and a.shape[1] > 0 and a.shape[2] > 0 else NULL

cdef inline double *out4(double[:, :, :, ::1] a) noexcept:
    if a.shape[0] > 0 and a.shape[1] > 0 and a.shape[2] > 0 and a.shape[3] > 0:
        return &a[0, 0, 0, 0]
    return NULL


cdef inline bint rows(const double[:, ::1] a, Py_ssize_t m, Py_ssize_t n) noexcept:
    return a.shape[0] == m and a.shape[1] == n


cdef inline int64_t done(int64_t status) except? -3:
    if status == PA_NO_MEMORY:
        raise MemoryError("passive_avoid: could not allocate kernel scratch memory")
    return status


cdef inline void need(bint condition, str what) except *:
    if not condition:
        raise ValueError(f"passive_avoid._core: inconsistent shapes ({what})")


cdef inline void obstacles_fit(const int64_t[::1] kinds, const double[:, ::1] params,
                               Py_ssize_t n) except *:
    need(params.shape[0] == kinds.shape[0], "kinds and params")
    need(kinds.shape[0] == 0 or params.shape[1] >= pa_layout_of(n).size, "params row")


# ---- helpers --------------------------------------------------------------------------

def layout(int64_t n):
    """Offsets ``(rotation, reference, shape, scaling, linear, angular, size)`` of the packed
    parameter row of one obstacle for N = n (see ``geometry.h``)."""
    cdef pa_layout l = pa_layout_of(n)
    return l.rotation, l.reference, l.shape, l.scaling, l.linear, l.angular, l.size


def first_bad(const double[:, ::1] array):
    """Flat index of the first entry of the 2-D ``array`` that is NaN, infinite or larger
    than :data:`MAX_MAGNITUDE` in magnitude, or -1."""
    cdef int64_t count = array.shape[0] * array.shape[1]
    cdef const double *data = in2(array)
    cdef int64_t bad
    with nogil:
        bad = pa_first_bad(data, count)
    return bad


def box_signed_distance(const double[::1] point, const double[::1] half_lengths,
                        double radius):
    """Exact signed Euclidean distance from ``point`` to the box with core half lengths
    ``half_lengths`` grown by ``radius`` (the geometry kernel's box distance)."""
    cdef Py_ssize_t n = point.shape[0]
    need(n > 0 and half_lengths.shape[0] == n, "point and half_lengths")
    cdef double[::1] shape = np.empty(n + 1)
    cdef double[::1] work = np.zeros(PA_WORK_ROWS * n)
    cdef Py_ssize_t i
    for i in range(n):
        shape[i] = half_lengths[i]
    shape[n] = radius
    return pa_rounded_box_distance(&work[0], &point[0], &shape[0], n)


# ---- batch kernels ----------------------------------------------------------------------

def evaluate_obstacles(Py_ssize_t count, const double[:, ::1] points,
                       const int64_t[::1] kinds, const double[:, ::1] params,
                       double[:, ::1] gamma, double[:, :, ::1] normal,
                       double[:, :, ::1] ref_dir, double[:, ::1] distance):
    """Fill ``gamma (M, K)``, ``normal (M, K, N)``, ``ref_dir (M, K, N)``, ``distance``.

    Returns the index of the first non-finite coordinate of ``points``, or -1."""
    cdef Py_ssize_t m = points.shape[0], n = points.shape[1], k = kinds.shape[0]
    obstacles_fit(kinds, params, n)
    need(gamma.shape[0] == m and gamma.shape[1] == k and distance.shape[0] == m
         and distance.shape[1] == k, "gamma, distance")
    need(normal.shape[0] == m and normal.shape[1] == k and normal.shape[2] == n
         and ref_dir.shape[0] == m and ref_dir.shape[1] == k and ref_dir.shape[2] == n,
         "normal, ref_dir")
    cdef int64_t status
    cdef const double *pts = in2(points)
    cdef const int64_t *kd = ints(kinds)
    cdef const double *prm = in2(params)
    cdef double *g = out2(gamma)
    cdef double *nrm = out3(normal)
    cdef double *ref = out3(ref_dir)
    cdef double *dist = out2(distance)
    with nogil:
        status = pa_evaluate_obstacles(m, n, k, params.shape[1], pts, kd, prm, g, nrm, ref,
                                       dist)
    return done(status)


def obstacle_velocities(Py_ssize_t count, const double[:, ::1] points,
                        const double[:, ::1] params, double[:, :, ::1] out):
    """Body velocity of every obstacle at every point: ``out (M, K, N)``."""
    cdef Py_ssize_t m = points.shape[0], n = points.shape[1], k = params.shape[0]
    need(k == 0 or params.shape[1] >= pa_layout_of(n).size, "params row")
    need(out.shape[0] == m and out.shape[1] == k and out.shape[2] == n, "out")
    cdef int64_t status
    cdef const double *pts = in2(points)
    cdef const double *prm = in2(params)
    cdef double *o = out3(out)
    with nogil:
        status = pa_obstacle_velocities(m, n, k, params.shape[1], pts, prm, o)
    done(status)


def base_velocities(Py_ssize_t count, int64_t kind, const double[::1] params,
                    const double[:, ::1] points, bint check, double[:, ::1] out):
    """The compiled base field ``kind`` at every point; returns the first bad input index
    (when ``check``) or -1."""
    cdef Py_ssize_t m = points.shape[0], n = points.shape[1]
    need(out.shape[0] == m and out.shape[1] == n, "out")
    _base_fits(kind, params, n)
    cdef int64_t status
    cdef const double *prm = in1(params)
    cdef const double *pts = in2(points)
    cdef double *o = out2(out)
    with nogil:
        status = pa_base_velocities(m, n, kind, prm, pts, check, o)
    return done(status)


cdef inline void _base_fits(int64_t kind, const double[::1] params, Py_ssize_t n) except *:
    if kind == PA_LINEAR:
        need(params.shape[0] >= n + 2, "linear field parameters")
    elif kind == PA_CONSTANT:
        need(params.shape[0] >= n, "constant field parameters")
    elif kind == PA_ROTATED:
        need(n == 2 and params.shape[0] >= 9, "rotated field parameters")
    else:
        need(kind == PA_GIVEN, "base field kind")


def modulate(Py_ssize_t count, const double[:, ::1] gamma, const double[:, :, ::1] normal,
             const double[:, :, ::1] ref_dir, const double[:, ::1] base,
             const double[:, :, ::1] obstacle_velocity, bint tail_effect,
             double[:, ::1] out):
    """Modulation on precomputed geometry ``(M, K)``, ``(M, K, N)``; velocities
    ``obstacle_velocity (M, K, N)`` or ``(M, 0, N)`` for static obstacles."""
    cdef Py_ssize_t m = base.shape[0], n = base.shape[1], k = gamma.shape[1]
    need(gamma.shape[0] == m and out.shape[0] == m and out.shape[1] == n, "gamma, out")
    need(normal.shape[0] == m and normal.shape[1] == k and normal.shape[2] == n
         and ref_dir.shape[0] == m and ref_dir.shape[1] == k and ref_dir.shape[2] == n,
         "normal, ref_dir")
    cdef bint moving = obstacle_velocity.shape[1] == k and k > 0
    need(not moving or (obstacle_velocity.shape[0] == m and obstacle_velocity.shape[2] == n),
         "obstacle_velocity")
    cdef int64_t status
    cdef const double *g = in2(gamma)
    cdef const double *nrm = in3(normal)
    cdef const double *ref = in3(ref_dir)
    cdef const double *b = in2(base)
    cdef const double *vel = in3(obstacle_velocity) if moving else NULL
    cdef double *o = out2(out)
    with nogil:
        status = pa_modulate(m, n, k, g, nrm, ref, b, vel, tail_effect, o)
    done(status)


def avoid(Py_ssize_t count, const double[:, ::1] points, const int64_t[::1] kinds,
          const double[:, ::1] params, bint moving, int64_t base_kind,
          const double[::1] base_params, const double[:, ::1] base_given, bint tail_effect,
          bint check, double[:, ::1] out):
    """Fused geometry + base field + modulation: the avoidance velocity at each point.

    ``base_kind`` selects a compiled base field or ``GIVEN`` (read the base velocities
    from ``base_given (M, N)``). Returns the first bad index (when ``check``) or -1."""
    cdef Py_ssize_t m = points.shape[0], n = points.shape[1], k = kinds.shape[0]
    obstacles_fit(kinds, params, n)
    need(out.shape[0] == m and out.shape[1] == n, "out")
    _base_fits(base_kind, base_params, n)
    need(base_kind != PA_GIVEN or (base_given.shape[0] == m and base_given.shape[1] == n),
         "base_given")
    cdef int64_t status
    cdef const double *pts = in2(points)
    cdef const int64_t *kd = ints(kinds)
    cdef const double *prm = in2(params)
    cdef const double *bp = in1(base_params)
    cdef const double *given = in2(base_given)
    cdef double *o = out2(out)
    with nogil:
        status = pa_avoid(m, n, k, params.shape[1], pts, kd, prm, moving, base_kind, bp,
                          given, tail_effect, check, o)
    return done(status)


def forces(Py_ssize_t count, const double[:, ::1] points, const double[:, ::1] xdot,
           const double[:, ::1] f, const int64_t[::1] kinds, const double[:, ::1] params,
           const double[::1] controller, bint check, double[:, ::1] out):
    """Fused geometry + damping design + force (eq:control_command) at each state.

    Returns the index (0 ``x``, 1 ``xdot``, 2 ``f``) of an input with non-finite values
    when ``check`` is set, else -1."""
    cdef Py_ssize_t m = f.shape[0], n = f.shape[1], k = kinds.shape[0]
    obstacles_fit(kinds, params, n)
    need(points.shape[0] == m and points.shape[1] == n and xdot.shape[0] == m
         and xdot.shape[1] == n and out.shape[0] == m and out.shape[1] == n, "states")
    need(controller.shape[0] >= PA_N_PARAMETERS, "controller parameters")
    cdef int64_t status
    cdef const double *pts = in2(points)
    cdef const double *v = in2(xdot)
    cdef const double *fs = in2(f)
    cdef const int64_t *kd = ints(kinds)
    cdef const double *prm = in2(params)
    cdef const double *ctl = in1(controller)
    cdef double *o = out2(out)
    with nogil:
        status = pa_forces(m, n, k, params.shape[1], pts, v, fs, kd, prm, ctl, check, o)
    return done(status)


cdef inline void _states_fit(const double[:, ::1] gamma, const double[:, :, ::1] normal,
                             const double[:, ::1] f, const double[:, ::1] xdot,
                             const double[::1] params) except *:
    cdef Py_ssize_t m = f.shape[0], n = f.shape[1], k = gamma.shape[1]
    need(gamma.shape[0] == m and xdot.shape[0] == m and xdot.shape[1] == n, "states")
    need(normal.shape[0] == m and normal.shape[1] == k and normal.shape[2] == n, "normal")
    need(params.shape[0] >= PA_N_PARAMETERS, "controller parameters")


def forces_from_geometry(Py_ssize_t count, const double[:, ::1] gamma,
                         const double[:, :, ::1] normal, const double[:, ::1] f,
                         const double[:, ::1] xdot, const double[::1] controller,
                         double[:, ::1] out):
    """The control force on precomputed geometry ``gamma (M, K)``, ``normal (M, K, N)``."""
    _states_fit(gamma, normal, f, xdot, controller)
    cdef Py_ssize_t m = f.shape[0], n = f.shape[1], k = gamma.shape[1]
    need(out.shape[0] == m and out.shape[1] == n, "out")
    cdef int64_t status
    cdef const double *g = in2(gamma)
    cdef const double *nrm = in3(normal)
    cdef const double *fs = in2(f)
    cdef const double *v = in2(xdot)
    cdef const double *ctl = in1(controller)
    cdef double *o = out2(out)
    with nogil:
        status = pa_forces_from_geometry(m, n, k, g, nrm, fs, v, ctl, o)
    done(status)


def damping_matrices(Py_ssize_t count, const double[:, ::1] gamma,
                     const double[:, :, ::1] normal, const double[:, ::1] f,
                     const double[:, ::1] xdot, const double[::1] params,
                     double[:, :, :, ::1] out):
    """Batch of damping matrices ``D``: ``out (M, 1, N, N)``."""
    _states_fit(gamma, normal, f, xdot, params)
    cdef Py_ssize_t m = f.shape[0], n = f.shape[1], k = gamma.shape[1]
    need(out.shape[0] == m and out.shape[1] == 1 and out.shape[2] == n and out.shape[3] == n,
         "out")
    cdef int64_t status
    cdef const double *g = in2(gamma)
    cdef const double *nrm = in3(normal)
    cdef const double *fs = in2(f)
    cdef const double *v = in2(xdot)
    cdef const double *prm = in1(params)
    cdef double *o = out4(out)
    with nogil:
        status = pa_damping_matrices(m, n, k, g, nrm, fs, v, prm, o)
    done(status)


def diagnostics(Py_ssize_t count, const double[:, ::1] gamma, const double[:, :, ::1] normal,
                const double[:, ::1] f, const double[:, ::1] xdot, const double[::1] params,
                double[:, :, :, ::1] matrices, double[:, :, ::1] vectors,
                double[:, ::1] scalars):
    """Intermediate terms: ``matrices (M, 3, N, N)`` = ``D_f, D_o, D``; ``vectors
    (M, 3, N)`` = ``n, q_f, q_1``; ``scalars (M, 6)`` = ``w, w_p, Gamma, |n|, S_1, s_c'``."""
    _states_fit(gamma, normal, f, xdot, params)
    cdef Py_ssize_t m = f.shape[0], n = f.shape[1], k = gamma.shape[1]
    need(matrices.shape[0] == m and matrices.shape[1] == 3 and matrices.shape[2] == n
         and matrices.shape[3] == n, "matrices")
    need(vectors.shape[0] == m and vectors.shape[1] == 3 and vectors.shape[2] == n, "vectors")
    need(scalars.shape[0] == m and scalars.shape[1] == 6, "scalars")
    cdef int64_t status
    cdef const double *g = in2(gamma)
    cdef const double *nrm = in3(normal)
    cdef const double *fs = in2(f)
    cdef const double *v = in2(xdot)
    cdef const double *prm = in1(params)
    cdef double *mat = out4(matrices)
    cdef double *vec = out3(vectors)
    cdef double *sc = out2(scalars)
    with nogil:
        status = pa_diagnostics(m, n, k, g, nrm, fs, v, prm, mat, vec, sc)
    done(status)


def integrate(Py_ssize_t count, const double[:, ::1] x, const double[:, ::1] xdot,
              const double[:, ::1] force, const double[:, ::1] inverse_mass, double dt,
              int64_t scheme, bint check, double[:, ::1] x_out, double[:, ::1] xdot_out):
    """One plant step for every agent; returns the index (0 ``x``, 1 ``xdot``, 2 ``force``)
    of a non-finite input when ``check`` is set, or -1."""
    cdef Py_ssize_t m = x.shape[0], n = x.shape[1]
    need(xdot.shape[0] == m and xdot.shape[1] == n and force.shape[0] == m
         and force.shape[1] == n and x_out.shape[0] == m and x_out.shape[1] == n
         and xdot_out.shape[0] == m and xdot_out.shape[1] == n, "states")
    need(inverse_mass.shape[0] == n and inverse_mass.shape[1] == n, "inverse_mass")
    cdef int64_t status
    cdef const double *xs = in2(x)
    cdef const double *vs = in2(xdot)
    cdef const double *fs = in2(force)
    cdef const double *inv = in2(inverse_mass)
    cdef double *xo = out2(x_out)
    cdef double *vo = out2(xdot_out)
    with nogil:
        status = pa_integrate(m, n, xs, vs, fs, inv, dt, scheme, check, xo, vo)
    return done(status)


def closed_loop_step(
    Py_ssize_t count, const double[:, ::1] x, const double[:, ::1] xdot,
    const double[:, ::1] seen, const int64_t[::1] kinds, const double[:, ::1] params,
    bint modulate, bint aware, bint moving, int64_t base_kind, const double[::1] base_params,
    const double[:, ::1] base_given, bint tail_effect, const double[::1] controller,
    const double[:, ::1] impulse, const double[:, ::1] noise_v, const double[::1] sigma_v,
    const double[:, ::1] noise_x, const double[::1] sigma_x,
    const double[:, ::1] inverse_mass, double dt, int64_t scheme, double[:, ::1] desired,
    double[:, ::1] force, double[:, ::1] total, double[::1] force_norm,
    double[::1] gamma_min, double[::1] distance_min, double[:, ::1] x_out,
    double[:, ::1] xdot_out, *, int dimension=0,
):
    """Advance every agent by one step; see :func:`passive_avoid.simulate` for the order.

    ``seen`` is the velocity the controller measures (``xdot`` without measurement
    noise). Optional inputs are ``(0, N)`` arrays when unused: ``impulse`` (one-step
    forces) and ``noise_v`` / ``noise_x`` (standard normals of the velocity / position
    noise, scaled per agent by ``sigma_v`` / ``sigma_x``). Writes the desired velocity, the
    control force and its norm, ``min Gamma`` and the minimum distance at the current
    state, and the next state; ``total`` is scratch for the total force.

    ``dimension``: a dimension in :data:`SPECIALISED_DIMENSIONS` runs the kernel compiled
    for it (constant loop lengths; ``ValueError`` if the states have another one); any
    other value (0: the default) the general kernel.
    """
    cdef Py_ssize_t m = x.shape[0], n = x.shape[1], k = kinds.shape[0]
    if dimension == 2 and n != 2:
        raise ValueError("closed_loop_step: this copy is compiled for another dimension")
    obstacles_fit(kinds, params, n)
    _base_fits(base_kind, base_params, n)
    need(rows(xdot, m, n) and rows(seen, m, n) and rows(desired, m, n)
         and rows(force, m, n) and rows(total, m, n) and rows(x_out, m, n)
         and rows(xdot_out, m, n), "states")
    need(base_kind != PA_GIVEN or (base_given.shape[0] == m and base_given.shape[1] == n),
         "base_given")
    need(impulse.shape[0] == 0 or (impulse.shape[0] == m and impulse.shape[1] == n),
         "impulse")
    need(noise_v.shape[0] == 0 or (noise_v.shape[0] == m and noise_v.shape[1] == n
                                   and sigma_v.shape[0] == m), "noise_v")
    need(noise_x.shape[0] == 0 or (noise_x.shape[0] == m and noise_x.shape[1] == n
                                   and sigma_x.shape[0] == m), "noise_x")
    need(inverse_mass.shape[0] == n and inverse_mass.shape[1] == n, "inverse_mass")
    need(controller.shape[0] >= PA_N_PARAMETERS, "controller parameters")
    need(force_norm.shape[0] == m and gamma_min.shape[0] == m and distance_min.shape[0] == m,
         "records")
    cdef pa_closed_loop a
    a.m = m
    a.n = n
    a.k = k
    a.stride = params.shape[1]
    a.x = in2(x)
    a.xdot = in2(xdot)
    a.seen = in2(seen)
    a.kinds = ints(kinds)
    a.params = in2(params)
    a.modulate = modulate
    a.aware = aware
    a.moving = moving
    a.tail_effect = tail_effect
    a.base_kind = base_kind
    a.base_params = in1(base_params)
    a.base_given = in2(base_given) if base_kind == PA_GIVEN else NULL
    a.controller = in1(controller)
    a.impulse = in2(impulse) if impulse.shape[0] > 0 else NULL
    a.noise_v = in2(noise_v) if noise_v.shape[0] > 0 else NULL
    a.sigma_v = in1(sigma_v) if noise_v.shape[0] > 0 else NULL
    a.noise_x = in2(noise_x) if noise_x.shape[0] > 0 else NULL
    a.sigma_x = in1(sigma_x) if noise_x.shape[0] > 0 else NULL
    a.inverse_mass = in2(inverse_mass)
    a.dt = dt
    a.scheme = scheme
    a.desired = out2(desired)
    a.force = out2(force)
    a.total = out2(total)
    a.force_norm = out1(force_norm)
    a.gamma_min = out1(gamma_min)
    a.distance_min = out1(distance_min)
    a.x_out = out2(x_out)
    a.xdot_out = out2(xdot_out)
    cdef int64_t status
    with nogil:
        if dimension == 2:
            status = pa_closed_loop_2d(&a)
        else:
            status = pa_closed_loop_any(&a)
    done(status)
