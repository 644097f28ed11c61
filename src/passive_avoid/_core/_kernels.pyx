# cython: language_level=3, boundscheck=False, wraparound=False, initializedcheck=False
# cython: cdivision=True, embedsignature=True
"""Thin wrappers around the compiled core (the C headers in this folder).

Each batch kernel takes the batch size first (kept from the original call signatures;
the kernels read the sizes from the arrays) and then C-contiguous float64 arrays (int64
for the obstacle kinds), outputs written in place. Inputs may be read-only. Dtype,
number of dimensions, C-contiguity, writability of the outputs and every shape are
checked (a mismatch raises ``ValueError``, ``BufferError`` or ``TypeError``: a bug in the
caller, never bad user input, which the public API rejects before); values are not,
except by the kernels' own NaN/inf scan, whose result is the return value. The C code
runs without the GIL.

The arrays are taken through the buffer protocol directly (``PyObject_GetBuffer`` with
``PyBUF_C_CONTIGUOUS``), not as typed memoryviews: a typed memoryview argument costs
~0.28 us (it builds a Cython memoryview object), the plain buffer ~0.08 us, measured on
the 2-core VM; a control step passes ~19 arrays, so that is ~5 us against ~1.5 us of a
10 us budget. The checks are the same.
"""

from cpython.buffer cimport (
    PyBUF_C_CONTIGUOUS,
    PyBUF_FORMAT,
    PyBUF_WRITABLE,
    PyBuffer_Release,
    PyObject_GetBuffer,
)
from libc.stdint cimport int64_t
from libc.stdlib cimport free, malloc

cdef extern from "kernels.h" nogil:
    double PA_MAX_MAGNITUDE
    int PA_CHUNK, PA_PARALLEL_THRESHOLD, PA_DYNAMIC_CHUNKS, PA_NO_MEMORY, PA_OPENMP
    int PA_ELLIPSOID, PA_CUBOID, PA_STAR, PA_CAPSULE, PA_CYLINDER, PA_HALF_SPACE, PA_BOUNDARY
    double PA_MAX_GAMMA
    int PA_GIVEN, PA_LINEAR, PA_CONSTANT, PA_ROTATED
    int PA_EULER, PA_SEMI_IMPLICIT, PA_TRAPEZOID
    int PA_S_OBSTACLE, PA_S_FOLLOW, PA_S_COMPLIANT, PA_GAMMA_CRITICAL, PA_SPEED_CRITICAL
    int PA_MAX_FORCE, PA_LAW, PA_N_PARAMETERS, PA_WORK_ROWS, PA_LOCAL
    int PA_LAW_DAMPING, PA_LAW_AUTHORS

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
    void pa_rotation_vector(const double *now, const double *before, double *out)
    const double *pa_inflated_shape(int64_t kind, int boundary, const double *shape,
                                    const double *reference, double inflation,
                                    double *work, double *rest, int64_t n)
    int64_t pa_first_bad(const double *values, int64_t count)
    double pa_rounded_box_distance(double *work, const double *p, const double *shape,
                                   int64_t n)
    int64_t pa_evaluate_obstacles(int64_t m, int64_t n, int64_t k, int64_t stride,
                                  const double *points, const int64_t *kinds,
                                  const double *params, const double *inflation,
                                  double *gamma, double *normal, double *ref_dir,
                                  double *distance)
    int64_t pa_obstacle_velocities(int64_t m, int64_t n, int64_t k, int64_t stride,
                                   const double *points, const double *params, double *out)
    int64_t pa_base_velocities(int64_t m, int64_t n, int64_t kind, const double *params,
                               const double *points, int check, double *out)
    int64_t pa_modulate(int64_t m, int64_t n, int64_t k, const double *gamma,
                        const double *normal, const double *ref_dir, const double *base,
                        const double *velocity, int tail_effect, double *out)
    int64_t pa_avoid(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                     const int64_t *kinds, const double *params, const double *inflation,
                     int moving,
                     int64_t base_kind, const double *base_params, const double *base_given,
                     int tail_effect, int check, double *out)
    int64_t pa_forces(int64_t m, int64_t n, int64_t k, int64_t stride, const double *points,
                      const double *xdot, const double *f, const int64_t *kinds,
                      const double *params, const double *inflation,
                      const double *controller, int check, double *out)
    int64_t pa_body_forces(int64_t m, int64_t n, int64_t k, int64_t stride,
                           const double *points, const double *xdot, const double *nominal,
                           const int64_t *kinds, const double *params,
                           const double *inflation, int moving, int tail_effect,
                           const double *controller, int check, double *f_out, double *out,
                           double *scalars)
    int64_t pa_whole_arm(int64_t s, int64_t j, int64_t k, int64_t stride,
                         const int64_t *bodies, const double *centers, const double *radii,
                         const int64_t *links, const double *xpos, const double *xmat,
                         const int64_t *joints, const double *axis, const double *anchor,
                         const double *mask, const double *qdot, const double *qdot_d,
                         const int64_t *kinds, const double *params, int moving,
                         int tail_effect, const double *controller, int average,
                         double *position, double *velocity, double *nominal, double *f,
                         double *force, double *scalars, double *jacobian, double *torque)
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
    void pa_cloud_build(double *points, int64_t count, int64_t n, int64_t *split)
    int64_t pa_cloud_geometry(int64_t m, int64_t n, int64_t k, int64_t column,
                              int64_t count, const double *cloud, const int64_t *split,
                              const double *center, const double *rotation,
                              const double *reference, double size, double scaling,
                              const double *inflation, const double *points,
                              double *gamma, double *normal, double *ref_dir,
                              double *distance)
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
CAPSULE = PA_CAPSULE
CYLINDER = PA_CYLINDER
HALF_SPACE = PA_HALF_SPACE
#: Added to a bounded shape's code: the boundary obstacle around that shape.
BOUNDARY = PA_BOUNDARY
#: Largest Gamma the kernels return (a boundary obstacle at its reference point).
MAX_GAMMA = PA_MAX_GAMMA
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
#: Slot of the control law in the controller parameters (one of the LAW_* codes).
LAW = PA_LAW
#: The paper's damping law (eq:control_command with our readings).
LAW_DAMPING = PA_LAW_DAMPING
#: The damping formula of the authors' published code (see damping.h).
LAW_AUTHORS = PA_LAW_AUTHORS
N_PARAMETERS = PA_N_PARAMETERS


# ---- arrays through the buffer protocol ------------------------------------------------

cdef enum:
    MAX_ARRAYS = 32

cdef struct Arrays:
    int count
    Py_buffer views[MAX_ARRAYS]


cdef inline bint _format_is(const char *fmt, char code) noexcept:
    # native float64 'd' / int64 'l' or 'q', optionally with a native byte-order prefix
    if fmt == NULL:
        return False
    if fmt[0] == b'@' or fmt[0] == b'=' or fmt[0] == b'<':
        fmt += 1
    if code == b'd':
        return fmt[0] == b'd' and fmt[1] == 0
    return (fmt[0] == b'l' or fmt[0] == b'q') and fmt[1] == 0


cdef int take(Arrays *a, object array, int ndim, char code, bint writable,
              str name) except -1:
    """Acquire ``array`` as a C-contiguous buffer of ``ndim`` dimensions of float64
    (``code`` 'd') or int64 ('q'); returns its slot in ``a``."""
    cdef int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT
    if writable:
        flags |= PyBUF_WRITABLE
    if a.count >= MAX_ARRAYS:
        raise ValueError("passive_avoid._core: too many arrays")
    PyObject_GetBuffer(array, &a.views[a.count], flags)
    a.count += 1
    cdef Py_buffer *view = &a.views[a.count - 1]
    if view.ndim != ndim or view.itemsize != 8 or not _format_is(view.format, code):
        kind = "float64" if code == b'd' else "int64"
        raise ValueError(f"passive_avoid._core: {name}: expected a C-contiguous {ndim}-D "
                         f"{kind} array")
    return a.count - 1


cdef inline void release(Arrays *a) noexcept:
    cdef int i
    for i in range(a.count):
        PyBuffer_Release(&a.views[i])
    a.count = 0


cdef inline Py_ssize_t dim(Arrays *a, int slot, int axis) noexcept nogil:
    return a.views[slot].shape[axis]


cdef inline double *data(Arrays *a, int slot) noexcept nogil:
    """The array's first value, or NULL for an empty array (never dereferenced then)."""
    return <double *>a.views[slot].buf if a.views[slot].len > 0 else NULL


cdef inline const int64_t *int_data(Arrays *a, int slot) noexcept nogil:
    return <const int64_t *>a.views[slot].buf if a.views[slot].len > 0 else NULL


cdef inline bint shaped(Arrays *a, int slot, Py_ssize_t d0, Py_ssize_t d1=-1,
                        Py_ssize_t d2=-1, Py_ssize_t d3=-1) noexcept:
    cdef Py_buffer *view = &a.views[slot]
    cdef Py_ssize_t want[4]
    want[0] = d0
    want[1] = d1
    want[2] = d2
    want[3] = d3
    cdef int axis
    for axis in range(view.ndim):
        if want[axis] >= 0 and view.shape[axis] != want[axis]:
            return False
    return True


cdef inline int64_t done(int64_t status) except? -3:
    if status == PA_NO_MEMORY:
        raise MemoryError("passive_avoid: could not allocate kernel scratch memory")
    return status


cdef inline int need(bint condition, str what) except -1:
    if not condition:
        raise ValueError(f"passive_avoid._core: inconsistent shapes ({what})")
    return 0


cdef inline int obstacles_fit(Arrays *a, int kinds, int params, Py_ssize_t n) except -1:
    need(dim(a, params, 0) == dim(a, kinds, 0), "kinds and params")
    need(dim(a, kinds, 0) == 0 or dim(a, params, 1) >= pa_layout_of(n).size, "params row")
    return 0


cdef inline int base_fits(int64_t kind, Arrays *a, int params, Py_ssize_t n) except -1:
    cdef Py_ssize_t size = dim(a, params, 0)
    if kind == PA_LINEAR:
        need(size >= n + 2, "linear field parameters")
    elif kind == PA_CONSTANT:
        need(size >= n, "constant field parameters")
    elif kind == PA_ROTATED:
        need(n == 2 and size >= 9, "rotated field parameters")
    else:
        need(kind == PA_GIVEN, "base field kind")
    return 0


cdef inline const double *inflation_of(Arrays *a, object inflation, Py_ssize_t m) except? NULL:
    """The per-point radii ``inflation (M,)`` (acquired into ``a``), or NULL for ``None``."""
    if inflation is None:
        return NULL
    cdef int slot = take(a, inflation, 1, b'd', False, "inflation")
    need(shaped(a, slot, m), "inflation")
    return <const double *>data(a, slot)


# ---- helpers --------------------------------------------------------------------------

def layout(int64_t n):
    """Offsets ``(rotation, reference, shape, scaling, linear, angular, size)`` of the packed
    parameter row of one obstacle for N = n (see ``geometry.h``)."""
    cdef pa_layout l = pa_layout_of(n)
    return l.rotation, l.reference, l.shape, l.scaling, l.linear, l.angular, l.size


def first_bad(array):
    """Flat index of the first entry of the 2-D float64 ``array`` that is NaN, infinite or
    larger than :data:`MAX_MAGNITUDE` in magnitude, or -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t bad
    try:
        take(&a, array, 2, b'd', False, "array")
        with nogil:
            bad = pa_first_bad(data(&a, 0), dim(&a, 0, 0) * dim(&a, 0, 1))
    finally:
        release(&a)
    return bad


def box_signed_distance(point, half_lengths, double radius):
    """Exact signed Euclidean distance from ``point`` to the box with core half lengths
    ``half_lengths`` grown by ``radius`` (the geometry kernel's box distance)."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t n, i
    cdef double *shape
    cdef double *work
    cdef double result
    try:
        take(&a, point, 1, b'd', False, "point")
        take(&a, half_lengths, 1, b'd', False, "half_lengths")
        n = dim(&a, 0, 0)
        need(n > 0 and dim(&a, 1, 0) == n, "point and half_lengths")
        shape = <double *>malloc((n + 1 + PA_WORK_ROWS * n) * sizeof(double))
        if shape == NULL:
            raise MemoryError()
        work = shape + n + 1
        for i in range(n):
            shape[i] = data(&a, 1)[i]
        shape[n] = radius
        result = pa_rounded_box_distance(work, data(&a, 0), shape, n)
        free(shape)
    finally:
        release(&a)
    return result


def inflated_shape(int64_t kind, bint boundary, shape, reference, double inflation, out):
    """The packed shape block ``shape (N + 2,)`` of a shape of code ``kind`` grown by
    ``inflation`` (``boundary``: its inside shrunk, at most by half the depth of the local
    ``reference`` point) into ``out``; returns the part of the inflation not applied."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t n, i
    cdef double rest = 0.0
    cdef double *work
    cdef const double *block
    try:
        take(&a, shape, 1, b'd', False, "shape")
        take(&a, reference, 1, b'd', False, "reference")
        take(&a, out, 1, b'd', True, "out")
        n = dim(&a, 1, 0)
        need(n >= 2 and dim(&a, 0, 0) == n + 2 and dim(&a, 2, 0) == n + 2, "shape block")
        work = <double *>malloc(PA_WORK_ROWS * n * sizeof(double))
        if work == NULL:
            raise MemoryError()
        block = pa_inflated_shape(kind, boundary, data(&a, 0), data(&a, 1), inflation, work,
                                  &rest, n)
        for i in range(n + 2):
            data(&a, 2)[i] = block[i]
        free(work)
    finally:
        release(&a)
    return rest


def set_rows(params, rows, centers, rotations, linear, angular):
    """Write poses into the packed rows ``params[rows]``: ``centers (R, N)``, ``rotations
    (R, N*N)`` (row-major), velocities ``linear (R, N)`` and ``angular (R, A)``; an input
    with no rows (shape ``(0, ...)``) leaves that part unchanged. No value is checked."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t r, i, count, n, row, stride
    cdef pa_layout l
    cdef double *p
    cdef const int64_t *index
    try:
        take(&a, params, 2, b'd', True, "params")
        take(&a, rows, 1, b'q', False, "rows")
        take(&a, centers, 2, b'd', False, "centers")
        take(&a, rotations, 2, b'd', False, "rotations")
        take(&a, linear, 2, b'd', False, "linear")
        take(&a, angular, 2, b'd', False, "angular")
        count = dim(&a, 1, 0)
        n = dim(&a, 2, 1)
        l = pa_layout_of(n)
        stride = dim(&a, 0, 1)
        need(stride >= l.size and dim(&a, 2, 0) == count, "params, centers")
        need(dim(&a, 3, 0) == 0 or shaped(&a, 3, count, n * n), "rotations")
        need(dim(&a, 4, 0) == 0 or shaped(&a, 4, count, n), "linear")
        need(dim(&a, 5, 0) == 0 or (dim(&a, 5, 0) == count and dim(&a, 5, 1) <= 3),
             "angular")
        index = int_data(&a, 1)
        for r in range(count):
            need(0 <= index[r] < dim(&a, 0, 0), "rows")
        p = data(&a, 0)
        with nogil:
            for r in range(count):
                row = index[r] * stride
                for i in range(n):
                    p[row + i] = data(&a, 2)[r * n + i]
                if dim(&a, 3, 0):
                    for i in range(n * n):
                        p[row + l.rotation + i] = data(&a, 3)[r * n * n + i]
                if dim(&a, 4, 0):
                    for i in range(n):
                        p[row + l.linear + i] = data(&a, 4)[r * n + i]
                if dim(&a, 5, 0):
                    for i in range(dim(&a, 5, 1)):
                        p[row + l.angular + i] = data(&a, 5)[r * dim(&a, 5, 1) + i]
    finally:
        release(&a)


def rotation_vector(now, before, out):
    """Rotation vectors (world frame) [rad] of the turns ``now before^T`` into ``out (R,
    3)``, for rotation matrices ``now`` and ``before`` of shape ``(R, 3, 3)``: the logarithm
    of each turn, angle in ``[0, pi]`` (``geometry.h``)."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t r, count
    cdef const double *n
    cdef const double *b
    cdef double *o
    try:
        take(&a, now, 3, b'd', False, "now")
        take(&a, before, 3, b'd', False, "before")
        take(&a, out, 2, b'd', True, "out")
        count = dim(&a, 0, 0)
        need(dim(&a, 0, 1) == 3 and dim(&a, 0, 2) == 3 and dim(&a, 1, 0) == count
             and dim(&a, 1, 1) == 3 and dim(&a, 1, 2) == 3 and dim(&a, 2, 0) == count
             and dim(&a, 2, 1) == 3, "rotation matrices")
        n, b, o = data(&a, 0), data(&a, 1), data(&a, 2)
        with nogil:
            for r in range(count):
                pa_rotation_vector(n + 9 * r, b + 9 * r, o + 3 * r)
    finally:
        release(&a)


def mocap_rows(params, rows, centers, rotations, velocities, double step, int mode):
    """Velocities of geoms on mocap bodies from their poses, into ``params[rows]`` (3-D).

    ``centers (R, 3)``, ``rotations (R, 9)``: the poses at the last update, ``velocities
    (R, 6)``: its estimate (linear, angular), all updated in place. ``mode`` 0: a first
    update (or a reset): velocities 0; 1: ``step`` [s] after the last one: the backward
    differences ``(c - c0) / step`` and ``rotation_vector(R, R0) / step``; 2: the same time
    as the last one: the last estimate. The poses are those ``params[rows]`` hold now."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t r, i, count, row, stride
    cdef pa_layout l = pa_layout_of(3)
    cdef double *p
    cdef double *c0
    cdef double *r0
    cdef double *v
    cdef const int64_t *row_of
    cdef double turn[3]
    try:
        take(&a, params, 2, b'd', True, "params")
        take(&a, rows, 1, b'q', False, "rows")
        take(&a, centers, 2, b'd', True, "centers")
        take(&a, rotations, 2, b'd', True, "rotations")
        take(&a, velocities, 2, b'd', True, "velocities")
        count = dim(&a, 1, 0)
        stride = dim(&a, 0, 1)
        need(stride >= l.size and dim(&a, 2, 0) == count and dim(&a, 2, 1) == 3
             and dim(&a, 3, 0) == count and dim(&a, 3, 1) == 9 and dim(&a, 4, 0) == count
             and dim(&a, 4, 1) == 6, "mocap arrays")
        need(mode in (0, 1, 2) and (mode != 1 or step > 0.0), "mode")
        row_of = int_data(&a, 1)
        for r in range(count):
            need(0 <= row_of[r] < dim(&a, 0, 0), "rows")
        p, c0, r0, v = data(&a, 0), data(&a, 2), data(&a, 3), data(&a, 4)
        with nogil:
            for r in range(count):
                row = row_of[r] * stride
                if mode == 0:
                    for i in range(6):
                        v[6 * r + i] = 0.0
                elif mode == 1:
                    for i in range(3):
                        v[6 * r + i] = (p[row + i] - c0[3 * r + i]) / step
                    pa_rotation_vector(p + row + l.rotation, r0 + 9 * r, turn)
                    for i in range(3):
                        v[6 * r + 3 + i] = turn[i] / step
                if mode != 2:
                    for i in range(3):
                        c0[3 * r + i] = p[row + i]
                    for i in range(9):
                        r0[9 * r + i] = p[row + l.rotation + i]
                for i in range(3):
                    p[row + l.linear + i] = v[6 * r + i]
                    p[row + l.angular + i] = v[6 * r + 3 + i]
    finally:
        release(&a)


def mujoco_rows(params, rows, geoms, bodies, roots, geom_xpos, geom_xmat, cvel, subtree_com):
    """Poses and velocities of MuJoCo geoms into the packed 3-D rows ``params[rows]``.

    ``geoms``, ``bodies``, ``roots``: each row's geom id, its body and that body's root
    (int64, one per row); the other arrays are MuJoCo's ``data`` fields. The linear velocity
    at the geom's centre is ``v_com + omega x (xpos - subtree_com[root])`` (what
    ``mj_objectVelocity`` returns in the world frame)."""
    cdef Arrays a
    a.count = 0
    cdef Py_ssize_t r, i, count, row, stride, g, b, root
    cdef pa_layout l = pa_layout_of(3)
    cdef double *p
    cdef const double *xpos
    cdef const double *xmat
    cdef const double *vel
    cdef const double *com
    cdef const int64_t *row_of
    cdef const int64_t *geom_of
    cdef const int64_t *body_of
    cdef const int64_t *root_of
    cdef double wx, wy, wz, rx, ry, rz
    try:
        take(&a, params, 2, b'd', True, "params")
        take(&a, rows, 1, b'q', False, "rows")
        take(&a, geoms, 1, b'q', False, "geoms")
        take(&a, bodies, 1, b'q', False, "bodies")
        take(&a, roots, 1, b'q', False, "roots")
        take(&a, geom_xpos, 2, b'd', False, "geom_xpos")
        take(&a, geom_xmat, 2, b'd', False, "geom_xmat")
        take(&a, cvel, 2, b'd', False, "cvel")
        take(&a, subtree_com, 2, b'd', False, "subtree_com")
        count = dim(&a, 1, 0)
        stride = dim(&a, 0, 1)
        need(stride >= l.size and dim(&a, 2, 0) == count and dim(&a, 3, 0) == count
             and dim(&a, 4, 0) == count, "rows")
        need(dim(&a, 5, 1) == 3 and dim(&a, 6, 1) == 9 and dim(&a, 7, 1) == 6
             and dim(&a, 8, 1) == 3 and dim(&a, 5, 0) == dim(&a, 6, 0)
             and dim(&a, 7, 0) == dim(&a, 8, 0), "MuJoCo arrays")
        row_of, geom_of = int_data(&a, 1), int_data(&a, 2)
        body_of, root_of = int_data(&a, 3), int_data(&a, 4)
        for r in range(count):
            need(0 <= row_of[r] < dim(&a, 0, 0) and 0 <= geom_of[r] < dim(&a, 5, 0)
                 and 0 <= body_of[r] < dim(&a, 7, 0) and 0 <= root_of[r] < dim(&a, 7, 0),
                 "ids")
        p, xpos, xmat = data(&a, 0), data(&a, 5), data(&a, 6)
        vel, com = data(&a, 7), data(&a, 8)
        with nogil:
            for r in range(count):
                row, g = row_of[r] * stride, geom_of[r]
                b, root = body_of[r], root_of[r]
                for i in range(3):
                    p[row + i] = xpos[3 * g + i]
                for i in range(9):
                    p[row + l.rotation + i] = xmat[9 * g + i]
                wx, wy, wz = vel[6 * b], vel[6 * b + 1], vel[6 * b + 2]
                rx = xpos[3 * g] - com[3 * root]
                ry = xpos[3 * g + 1] - com[3 * root + 1]
                rz = xpos[3 * g + 2] - com[3 * root + 2]
                p[row + l.linear] = vel[6 * b + 3] + wy * rz - wz * ry
                p[row + l.linear + 1] = vel[6 * b + 4] + wz * rx - wx * rz
                p[row + l.linear + 2] = vel[6 * b + 5] + wx * ry - wy * rx
                p[row + l.angular] = wx
                p[row + l.angular + 1] = wy
                p[row + l.angular + 2] = wz
    finally:
        release(&a)


# ---- batch kernels ----------------------------------------------------------------------

def cloud_build(points, split):
    """Reorder the cloud ``points (P, N)`` in place into an implicit k-d tree; ``split
    (P,)`` int64 receives the split axes (see ``cloud.h``)."""
    cdef Arrays a
    a.count = 0
    try:
        take(&a, points, 2, b'd', True, "points")
        take(&a, split, 1, b'q', True, "split")
        need(shaped(&a, 1, dim(&a, 0, 0)), "split")
        with nogil:
            pa_cloud_build(data(&a, 0), dim(&a, 0, 0), dim(&a, 0, 1),
                           <int64_t *>a.views[1].buf if a.views[1].len > 0 else NULL)
    finally:
        release(&a)


def cloud_geometry(Py_ssize_t count, points, cloud, split, center, rotation, reference,
                   double size, double scaling, Py_ssize_t column, gamma, normal, ref_dir,
                   distance, inflation=None):
    """A point cloud (a tree of :func:`cloud_build`, frame ``center (N)``, ``rotation (N,
    N)``, local ``reference (N)``) at the world ``points (M, N)``: fills column ``column`` of
    ``gamma (M, K)``, ``normal (M, K, N)``, ``ref_dir (M, K, N)``, ``distance (M, K)``;
    ``size`` is radius + margin [m], ``inflation (M,)`` per-point radii or ``None``."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, p, k
    cdef const double *radii
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, cloud, 2, b'd', False, "cloud")
        take(&a, split, 1, b'q', False, "split")
        take(&a, center, 1, b'd', False, "center")
        take(&a, rotation, 2, b'd', False, "rotation")
        take(&a, reference, 1, b'd', False, "reference")
        take(&a, gamma, 2, b'd', True, "gamma")
        take(&a, normal, 3, b'd', True, "normal")
        take(&a, ref_dir, 3, b'd', True, "ref_dir")
        take(&a, distance, 2, b'd', True, "distance")
        m, n, p, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 1, 0), dim(&a, 6, 1)
        need(p > 0 and shaped(&a, 1, p, n) and shaped(&a, 2, p) and shaped(&a, 3, n)
             and shaped(&a, 4, n, n) and shaped(&a, 5, n), "cloud")
        need(0 <= column < k and shaped(&a, 6, m, k) and shaped(&a, 7, m, k, n)
             and shaped(&a, 8, m, k, n) and shaped(&a, 9, m, k), "outputs")
        radii = inflation_of(&a, inflation, m)
        with nogil:
            status = pa_cloud_geometry(m, n, k, column, p, data(&a, 1), int_data(&a, 2),
                                       data(&a, 3), data(&a, 4), data(&a, 5), size, scaling,
                                       radii, data(&a, 0), data(&a, 6), data(&a, 7),
                                       data(&a, 8), data(&a, 9))
    finally:
        release(&a)
    return done(status)


def evaluate_obstacles(Py_ssize_t count, points, kinds, params, gamma, normal, ref_dir,
                       distance, inflation=None):
    """Fill ``gamma (M, K)``, ``normal (M, K, N)``, ``ref_dir (M, K, N)``, ``distance``;
    ``inflation (M,)``: per-point inflation radii [m] (``None``: none).

    Returns the index of the first non-finite coordinate of ``points``, or -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    cdef const double *radii
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, kinds, 1, b'q', False, "kinds")
        take(&a, params, 2, b'd', False, "params")
        take(&a, gamma, 2, b'd', True, "gamma")
        take(&a, normal, 3, b'd', True, "normal")
        take(&a, ref_dir, 3, b'd', True, "ref_dir")
        take(&a, distance, 2, b'd', True, "distance")
        m, n, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 1, 0)
        obstacles_fit(&a, 1, 2, n)
        need(shaped(&a, 3, m, k) and shaped(&a, 4, m, k, n) and shaped(&a, 5, m, k, n)
             and shaped(&a, 6, m, k), "outputs")
        radii = inflation_of(&a, inflation, m)
        with nogil:
            status = pa_evaluate_obstacles(m, n, k, dim(&a, 2, 1), data(&a, 0),
                                           int_data(&a, 1), data(&a, 2), radii, data(&a, 3),
                                           data(&a, 4), data(&a, 5), data(&a, 6))
    finally:
        release(&a)
    return done(status)


def obstacle_velocities(Py_ssize_t count, points, params, out):
    """Body velocity of every obstacle at every point: ``out (M, K, N)``."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, params, 2, b'd', False, "params")
        take(&a, out, 3, b'd', True, "out")
        m, n, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 1, 0)
        need(k == 0 or dim(&a, 1, 1) >= pa_layout_of(n).size, "params row")
        need(shaped(&a, 2, m, k, n), "out")
        with nogil:
            status = pa_obstacle_velocities(m, n, k, dim(&a, 1, 1), data(&a, 0), data(&a, 1),
                                            data(&a, 2))
    finally:
        release(&a)
    done(status)


def base_velocities(Py_ssize_t count, int64_t kind, params, points, bint check, out):
    """The compiled base field ``kind`` at every point; returns the first bad input index
    (when ``check``) or -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n
    try:
        take(&a, params, 1, b'd', False, "params")
        take(&a, points, 2, b'd', False, "points")
        take(&a, out, 2, b'd', True, "out")
        m, n = dim(&a, 1, 0), dim(&a, 1, 1)
        need(shaped(&a, 2, m, n), "out")
        base_fits(kind, &a, 0, n)
        with nogil:
            status = pa_base_velocities(m, n, kind, data(&a, 0), data(&a, 1), check,
                                        data(&a, 2))
    finally:
        release(&a)
    return done(status)


def modulate(Py_ssize_t count, gamma, normal, ref_dir, base, obstacle_velocity,
             bint tail_effect, out):
    """Modulation on precomputed geometry ``(M, K)``, ``(M, K, N)``; velocities
    ``obstacle_velocity (M, K, N)`` or ``(M, 0, N)`` for static obstacles."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    cdef bint moving
    try:
        take(&a, gamma, 2, b'd', False, "gamma")
        take(&a, normal, 3, b'd', False, "normal")
        take(&a, ref_dir, 3, b'd', False, "ref_dir")
        take(&a, base, 2, b'd', False, "base")
        take(&a, obstacle_velocity, 3, b'd', False, "obstacle_velocity")
        take(&a, out, 2, b'd', True, "out")
        m, n, k = dim(&a, 3, 0), dim(&a, 3, 1), dim(&a, 0, 1)
        need(shaped(&a, 0, m, k) and shaped(&a, 1, m, k, n) and shaped(&a, 2, m, k, n)
             and shaped(&a, 5, m, n), "geometry, out")
        moving = dim(&a, 4, 1) == k and k > 0
        need(not moving or shaped(&a, 4, m, k, n), "obstacle_velocity")
        with nogil:
            status = pa_modulate(m, n, k, data(&a, 0), data(&a, 1), data(&a, 2), data(&a, 3),
                                 data(&a, 4) if moving else NULL, tail_effect, data(&a, 5))
    finally:
        release(&a)
    done(status)


def avoid(Py_ssize_t count, points, kinds, params, bint moving, int64_t base_kind,
          base_params, base_given, bint tail_effect, bint check, out, inflation=None):
    """Fused geometry + base field + modulation: the avoidance velocity at each point.

    ``base_kind`` selects a compiled base field or ``GIVEN`` (read the base velocities
    from ``base_given (M, N)``); ``inflation (M,)``: per-point inflation radii [m]
    (``None``: none). Returns the first bad index (when ``check``) or -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    cdef const double *radii
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, kinds, 1, b'q', False, "kinds")
        take(&a, params, 2, b'd', False, "params")
        take(&a, base_params, 1, b'd', False, "base_params")
        take(&a, base_given, 2, b'd', False, "base_given")
        take(&a, out, 2, b'd', True, "out")
        m, n, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 1, 0)
        obstacles_fit(&a, 1, 2, n)
        base_fits(base_kind, &a, 3, n)
        need(base_kind != PA_GIVEN or shaped(&a, 4, m, n), "base_given")
        need(shaped(&a, 5, m, n), "out")
        radii = inflation_of(&a, inflation, m)
        with nogil:
            status = pa_avoid(m, n, k, dim(&a, 2, 1), data(&a, 0), int_data(&a, 1),
                              data(&a, 2), radii, moving, base_kind, data(&a, 3), data(&a, 4),
                              tail_effect, check, data(&a, 5))
    finally:
        release(&a)
    return done(status)


def forces(Py_ssize_t count, points, xdot, f, kinds, params, controller, bint check, out,
           inflation=None):
    """Fused geometry + damping design + force (eq:control_command) at each state;
    ``inflation (M,)``: per-point inflation radii [m] (``None``: none).

    Returns the index (0 ``x``, 1 ``xdot``, 2 ``f``) of an input with non-finite values
    when ``check`` is set, else -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    cdef const double *radii
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, xdot, 2, b'd', False, "xdot")
        take(&a, f, 2, b'd', False, "f")
        take(&a, kinds, 1, b'q', False, "kinds")
        take(&a, params, 2, b'd', False, "params")
        take(&a, controller, 1, b'd', False, "controller")
        take(&a, out, 2, b'd', True, "out")
        m, n, k = dim(&a, 2, 0), dim(&a, 2, 1), dim(&a, 3, 0)
        obstacles_fit(&a, 3, 4, n)
        need(shaped(&a, 0, m, n) and shaped(&a, 1, m, n) and shaped(&a, 6, m, n), "states")
        need(dim(&a, 5, 0) >= PA_N_PARAMETERS, "controller parameters")
        radii = inflation_of(&a, inflation, m)
        with nogil:
            status = pa_forces(m, n, k, dim(&a, 4, 1), data(&a, 0), data(&a, 1), data(&a, 2),
                               int_data(&a, 3), data(&a, 4), radii, data(&a, 5), check,
                               data(&a, 6))
    finally:
        release(&a)
    return done(status)


def body_forces(points, xdot, nominal, kinds, params, inflation, bint moving,
                bint tail_effect, controller, bint check, f_out, out, scalars):
    """Whole-arm control points: geometry of the obstacles grown by each point's radius
    ``inflation (M,)``, the modulation of ``nominal (M, N)`` into ``f_out (M, N)`` and the
    obstacle damping force ``w D_o (f - xdot)`` into ``out (M, N)``; ``scalars (M, 2)`` =
    ``w, Gamma``. Returns the index (0 ``x``, 1 ``xdot``, 2 ``nominal``) of an input with
    non-finite values when ``check`` is set, else -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    try:
        take(&a, points, 2, b'd', False, "points")
        take(&a, xdot, 2, b'd', False, "xdot")
        take(&a, nominal, 2, b'd', False, "nominal")
        take(&a, kinds, 1, b'q', False, "kinds")
        take(&a, params, 2, b'd', False, "params")
        take(&a, inflation, 1, b'd', False, "inflation")
        take(&a, controller, 1, b'd', False, "controller")
        take(&a, f_out, 2, b'd', True, "f_out")
        take(&a, out, 2, b'd', True, "out")
        take(&a, scalars, 2, b'd', True, "scalars")
        m, n, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 3, 0)
        obstacles_fit(&a, 3, 4, n)
        need(shaped(&a, 1, m, n) and shaped(&a, 2, m, n) and shaped(&a, 7, m, n)
             and shaped(&a, 8, m, n), "states")
        need(shaped(&a, 5, m), "inflation")
        need(shaped(&a, 9, m, 2), "scalars")
        need(dim(&a, 6, 0) >= PA_N_PARAMETERS, "controller parameters")
        with nogil:
            status = pa_body_forces(m, n, k, dim(&a, 4, 1), data(&a, 0), data(&a, 1),
                                    data(&a, 2), int_data(&a, 3), data(&a, 4), data(&a, 5),
                                    moving, tail_effect, data(&a, 6), check, data(&a, 7),
                                    data(&a, 8), data(&a, 9))
    finally:
        release(&a)
    return done(status)


def whole_arm(bodies, centers, radii, links, xpos, xmat, joints, axis, anchor, mask, qdot,
              qdot_d, kinds, params, bint moving, bint tail_effect, controller, bint average,
              position, velocity, nominal, f, force, scalars, jacobian, torque):
    """The whole-arm body term at one arm state (``whole_arm.h``): S spheres (``bodies
    (S,)`` int64 rows of ``xpos (B, 3)``, ``xmat (B, 9)``; ``centers (S, 3)``; ``radii
    (S,)``; ``links (S,)`` int64 in 0..S-1), J hinges (``joints (J,)`` int64 rows of ``axis``
    and ``anchor (nj, 3)``; ``mask (S, J)``), ``qdot``, ``qdot_d (J,)``. Writes
    ``position, velocity, nominal, f, force (S, 3)``, ``scalars (S, 3)`` = ``w, Gamma, c``,
    ``jacobian (S, 3, J)`` and ``torque (J,)``. Returns -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t s, j, k, i
    try:
        take(&a, bodies, 1, b'q', False, "bodies")
        take(&a, centers, 2, b'd', False, "centers")
        take(&a, radii, 1, b'd', False, "radii")
        take(&a, links, 1, b'q', False, "links")
        take(&a, xpos, 2, b'd', False, "xpos")
        take(&a, xmat, 2, b'd', False, "xmat")
        take(&a, joints, 1, b'q', False, "joints")
        take(&a, axis, 2, b'd', False, "axis")
        take(&a, anchor, 2, b'd', False, "anchor")
        take(&a, mask, 2, b'd', False, "mask")
        take(&a, qdot, 1, b'd', False, "qdot")
        take(&a, qdot_d, 1, b'd', False, "qdot_d")
        take(&a, kinds, 1, b'q', False, "kinds")
        take(&a, params, 2, b'd', False, "params")
        take(&a, controller, 1, b'd', False, "controller")
        take(&a, position, 2, b'd', True, "position")
        take(&a, velocity, 2, b'd', True, "velocity")
        take(&a, nominal, 2, b'd', True, "nominal")
        take(&a, f, 2, b'd', True, "f")
        take(&a, force, 2, b'd', True, "force")
        take(&a, scalars, 2, b'd', True, "scalars")
        take(&a, jacobian, 3, b'd', True, "jacobian")
        take(&a, torque, 1, b'd', True, "torque")
        s, j, k = dim(&a, 0, 0), dim(&a, 6, 0), dim(&a, 12, 0)
        need(shaped(&a, 1, s, 3) and shaped(&a, 2, s) and shaped(&a, 3, s), "spheres")
        need(dim(&a, 4, 1) == 3 and dim(&a, 5, 1) == 9 and dim(&a, 4, 0) == dim(&a, 5, 0),
             "xpos, xmat")
        need(dim(&a, 7, 1) == 3 and dim(&a, 8, 1) == 3 and dim(&a, 7, 0) == dim(&a, 8, 0),
             "axis, anchor")
        need(shaped(&a, 9, s, j) and shaped(&a, 10, j) and shaped(&a, 11, j), "mask, qdot")
        obstacles_fit(&a, 12, 13, 3)
        need(dim(&a, 14, 0) >= PA_N_PARAMETERS, "controller parameters")
        for i in range(15, 20):
            need(shaped(&a, i, s, 3), "outputs")
        need(shaped(&a, 20, s, 3) and shaped(&a, 21, s, 3, j) and shaped(&a, 22, j),
             "outputs")
        for i in range(s):  # indices into the model's arrays
            need(0 <= (<const int64_t *>int_data(&a, 0))[i] < dim(&a, 4, 0), "bodies")
            need(0 <= (<const int64_t *>int_data(&a, 3))[i] < s, "links")
        for i in range(j):
            need(0 <= (<const int64_t *>int_data(&a, 6))[i] < dim(&a, 7, 0), "joints")
        with nogil:
            status = pa_whole_arm(s, j, k, dim(&a, 13, 1), int_data(&a, 0), data(&a, 1),
                                  data(&a, 2), int_data(&a, 3), data(&a, 4), data(&a, 5),
                                  int_data(&a, 6), data(&a, 7), data(&a, 8), data(&a, 9),
                                  data(&a, 10), data(&a, 11), int_data(&a, 12), data(&a, 13),
                                  moving, tail_effect, data(&a, 14), average, data(&a, 15),
                                  data(&a, 16), data(&a, 17), data(&a, 18), data(&a, 19),
                                  data(&a, 20), data(&a, 21), data(&a, 22))
    finally:
        release(&a)
    return done(status)


cdef int take_states(Arrays *a, gamma, normal, f, xdot, params) except -1:
    """Slots 0-4: gamma (M, K), normal (M, K, N), f, xdot (M, N), controller parameters."""
    take(a, gamma, 2, b'd', False, "gamma")
    take(a, normal, 3, b'd', False, "normal")
    take(a, f, 2, b'd', False, "f")
    take(a, xdot, 2, b'd', False, "xdot")
    take(a, params, 1, b'd', False, "params")
    cdef Py_ssize_t m = dim(a, 2, 0), n = dim(a, 2, 1), k = dim(a, 0, 1)
    need(shaped(a, 0, m, k) and shaped(a, 1, m, k, n) and shaped(a, 3, m, n), "states")
    need(dim(a, 4, 0) >= PA_N_PARAMETERS, "controller parameters")
    return 0


def forces_from_geometry(Py_ssize_t count, gamma, normal, f, xdot, controller, out):
    """The control force on precomputed geometry ``gamma (M, K)``, ``normal (M, K, N)``."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    try:
        take_states(&a, gamma, normal, f, xdot, controller)
        take(&a, out, 2, b'd', True, "out")
        m, n, k = dim(&a, 2, 0), dim(&a, 2, 1), dim(&a, 0, 1)
        need(shaped(&a, 5, m, n), "out")
        with nogil:
            status = pa_forces_from_geometry(m, n, k, data(&a, 0), data(&a, 1), data(&a, 2),
                                             data(&a, 3), data(&a, 4), data(&a, 5))
    finally:
        release(&a)
    done(status)


def damping_matrices(Py_ssize_t count, gamma, normal, f, xdot, params, out):
    """Batch of damping matrices ``D``: ``out (M, 1, N, N)``."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    try:
        take_states(&a, gamma, normal, f, xdot, params)
        take(&a, out, 4, b'd', True, "out")
        m, n, k = dim(&a, 2, 0), dim(&a, 2, 1), dim(&a, 0, 1)
        need(shaped(&a, 5, m, 1, n, n), "out")
        with nogil:
            status = pa_damping_matrices(m, n, k, data(&a, 0), data(&a, 1), data(&a, 2),
                                         data(&a, 3), data(&a, 4), data(&a, 5))
    finally:
        release(&a)
    done(status)


def diagnostics(Py_ssize_t count, gamma, normal, f, xdot, params, matrices, vectors,
                scalars):
    """Intermediate terms: ``matrices (M, 3, N, N)`` = ``D_f, D_o, D``; ``vectors
    (M, 3, N)`` = ``n, q_f, q_1``; ``scalars (M, 6)`` = ``w, w_p, Gamma, |n|, S_1, s_c'``."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    try:
        take_states(&a, gamma, normal, f, xdot, params)
        take(&a, matrices, 4, b'd', True, "matrices")
        take(&a, vectors, 3, b'd', True, "vectors")
        take(&a, scalars, 2, b'd', True, "scalars")
        m, n, k = dim(&a, 2, 0), dim(&a, 2, 1), dim(&a, 0, 1)
        need(shaped(&a, 5, m, 3, n, n) and shaped(&a, 6, m, 3, n) and shaped(&a, 7, m, 6),
             "outputs")
        with nogil:
            status = pa_diagnostics(m, n, k, data(&a, 0), data(&a, 1), data(&a, 2),
                                    data(&a, 3), data(&a, 4), data(&a, 5), data(&a, 6),
                                    data(&a, 7))
    finally:
        release(&a)
    done(status)


def integrate(Py_ssize_t count, x, xdot, force, inverse_mass, double dt, int64_t scheme,
              bint check, x_out, xdot_out):
    """One plant step for every agent; returns the index (0 ``x``, 1 ``xdot``, 2 ``force``)
    of a non-finite input when ``check`` is set, or -1."""
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n
    try:
        take(&a, x, 2, b'd', False, "x")
        take(&a, xdot, 2, b'd', False, "xdot")
        take(&a, force, 2, b'd', False, "force")
        take(&a, inverse_mass, 2, b'd', False, "inverse_mass")
        take(&a, x_out, 2, b'd', True, "x_out")
        take(&a, xdot_out, 2, b'd', True, "xdot_out")
        m, n = dim(&a, 0, 0), dim(&a, 0, 1)
        need(shaped(&a, 1, m, n) and shaped(&a, 2, m, n) and shaped(&a, 4, m, n)
             and shaped(&a, 5, m, n), "states")
        need(shaped(&a, 3, n, n), "inverse_mass")
        with nogil:
            status = pa_integrate(m, n, data(&a, 0), data(&a, 1), data(&a, 2), data(&a, 3), dt,
                                  scheme, check, data(&a, 4), data(&a, 5))
    finally:
        release(&a)
    return done(status)


def closed_loop_step(
    Py_ssize_t count, x, xdot, seen, kinds, params, bint modulate, bint aware, bint moving,
    int64_t base_kind, base_params, base_given, bint tail_effect, controller, impulse,
    noise_v, sigma_v, noise_x, sigma_x, inverse_mass, double dt, int64_t scheme, desired,
    force, total, force_norm, gamma_min, distance_min, x_out, xdot_out, *, int dimension=0,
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
    cdef Arrays a
    a.count = 0
    cdef int64_t status
    cdef Py_ssize_t m, n, k
    cdef pa_closed_loop s
    try:
        take(&a, x, 2, b'd', False, "x")                        # 0
        take(&a, xdot, 2, b'd', False, "xdot")                  # 1
        take(&a, seen, 2, b'd', False, "seen")                  # 2
        take(&a, kinds, 1, b'q', False, "kinds")                # 3
        take(&a, params, 2, b'd', False, "params")              # 4
        take(&a, base_params, 1, b'd', False, "base_params")    # 5
        take(&a, base_given, 2, b'd', False, "base_given")      # 6
        take(&a, controller, 1, b'd', False, "controller")      # 7
        take(&a, impulse, 2, b'd', False, "impulse")            # 8
        take(&a, noise_v, 2, b'd', False, "noise_v")            # 9
        take(&a, sigma_v, 1, b'd', False, "sigma_v")            # 10
        take(&a, noise_x, 2, b'd', False, "noise_x")            # 11
        take(&a, sigma_x, 1, b'd', False, "sigma_x")            # 12
        take(&a, inverse_mass, 2, b'd', False, "inverse_mass")  # 13
        take(&a, desired, 2, b'd', True, "desired")             # 14
        take(&a, force, 2, b'd', True, "force")                 # 15
        take(&a, total, 2, b'd', True, "total")                 # 16
        take(&a, force_norm, 1, b'd', True, "force_norm")       # 17
        take(&a, gamma_min, 1, b'd', True, "gamma_min")         # 18
        take(&a, distance_min, 1, b'd', True, "distance_min")   # 19
        take(&a, x_out, 2, b'd', True, "x_out")                 # 20
        take(&a, xdot_out, 2, b'd', True, "xdot_out")           # 21
        m, n, k = dim(&a, 0, 0), dim(&a, 0, 1), dim(&a, 3, 0)
        if dimension == 2 and n != 2:
            raise ValueError("closed_loop_step: this copy is compiled for another dimension")
        obstacles_fit(&a, 3, 4, n)
        base_fits(base_kind, &a, 5, n)
        need(shaped(&a, 1, m, n) and shaped(&a, 2, m, n) and shaped(&a, 14, m, n)
             and shaped(&a, 15, m, n) and shaped(&a, 16, m, n) and shaped(&a, 20, m, n)
             and shaped(&a, 21, m, n), "states")
        need(base_kind != PA_GIVEN or shaped(&a, 6, m, n), "base_given")
        need(dim(&a, 8, 0) == 0 or shaped(&a, 8, m, n), "impulse")
        need(dim(&a, 9, 0) == 0 or (shaped(&a, 9, m, n) and shaped(&a, 10, m)), "noise_v")
        need(dim(&a, 11, 0) == 0 or (shaped(&a, 11, m, n) and shaped(&a, 12, m)), "noise_x")
        need(shaped(&a, 13, n, n), "inverse_mass")
        need(dim(&a, 7, 0) >= PA_N_PARAMETERS, "controller parameters")
        need(shaped(&a, 17, m) and shaped(&a, 18, m) and shaped(&a, 19, m), "records")
        s.m = m
        s.n = n
        s.k = k
        s.stride = dim(&a, 4, 1)
        s.x = data(&a, 0)
        s.xdot = data(&a, 1)
        s.seen = data(&a, 2)
        s.kinds = int_data(&a, 3)
        s.params = data(&a, 4)
        s.modulate = modulate
        s.aware = aware
        s.moving = moving
        s.tail_effect = tail_effect
        s.base_kind = base_kind
        s.base_params = data(&a, 5)
        s.base_given = data(&a, 6) if base_kind == PA_GIVEN else NULL
        s.controller = data(&a, 7)
        s.impulse = data(&a, 8) if dim(&a, 8, 0) > 0 else NULL
        s.noise_v = data(&a, 9) if dim(&a, 9, 0) > 0 else NULL
        s.sigma_v = data(&a, 10) if dim(&a, 9, 0) > 0 else NULL
        s.noise_x = data(&a, 11) if dim(&a, 11, 0) > 0 else NULL
        s.sigma_x = data(&a, 12) if dim(&a, 11, 0) > 0 else NULL
        s.inverse_mass = data(&a, 13)
        s.dt = dt
        s.scheme = scheme
        s.desired = data(&a, 14)
        s.force = data(&a, 15)
        s.total = data(&a, 16)
        s.force_norm = data(&a, 17)
        s.gamma_min = data(&a, 18)
        s.distance_min = data(&a, 19)
        s.x_out = data(&a, 20)
        s.xdot_out = data(&a, 21)
        with nogil:
            if dimension == 2:
                status = pa_closed_loop_2d(&s)
            else:
                status = pa_closed_loop_any(&s)
    finally:
        release(&a)
    done(status)
