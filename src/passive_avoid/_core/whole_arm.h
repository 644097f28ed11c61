/* Whole-arm control points on a serial chain of hinge joints (a robot arm): sphere
 * kinematics, the per-point obstacle damping of kernels.h (pa_body_point) and the joint
 * torque, in one call per control step.
 *
 * Sphere i sits at c_i in the frame of body b_i (position xpos[b_i], rotation xmat[b_i],
 * row-major, as MuJoCo stores them): x_i = xpos + xmat c_i. Its translational Jacobian
 * has, for each hinge j that moves the body (mask[i, j] = 1), the column
 * z_j x (x_i - a_j) (axis z_j, anchor a_j in the world frame), and zero otherwise. Then
 * xdot_i = J_i qdot, the nominal velocity J_i qdot_d, the force F_i = w_i D_o,i (f_i - xdot_i)
 * of pa_body_point, the share c_i = w_i / sum_{link(j) = link(i)} w_j (when `average`; 0
 * where the link's weights vanish; else 1), and tau = sum_i J_i^T c_i F_i.
 */
#ifndef PASSIVE_AVOID_WHOLE_ARM_H
#define PASSIVE_AVOID_WHOLE_ARM_H

#include "geometry.h"

/* Sphere kinematics: position (S, 3) and jacobian (S, 3, J) of S spheres; `bodies (S)`
 * index the rows of xpos (B, 3) and xmat (B, 9); `joints (J)` the rows of axis and anchor
 * (nj, 3); mask (S, J). */
PA_INLINE void pa_sphere_kinematics(int64_t s, int64_t j, const int64_t *bodies,
                                    const double *centers, const double *xpos,
                                    const double *xmat, const int64_t *joints,
                                    const double *axis, const double *anchor,
                                    const double *mask, double *position, double *jacobian) {
    for (int64_t i = 0; i < s; i++) {
        const double *t = xpos + 3 * bodies[i];
        const double *r = xmat + 9 * bodies[i];
        const double *c = centers + 3 * i;
        double *x = position + 3 * i;
        for (int64_t a = 0; a < 3; a++) x[a] = t[a] + r[3 * a] * c[0] + r[3 * a + 1] * c[1] + r[3 * a + 2] * c[2];
        double *jac = jacobian + 3 * j * i;
        for (int64_t q = 0; q < j; q++) {
            const double *z = axis + 3 * joints[q];
            const double *p = anchor + 3 * joints[q];
            double on = mask[i * j + q];
            double dx = x[0] - p[0], dy = x[1] - p[1], dz = x[2] - p[2];
            jac[q] = on * (z[1] * dz - z[2] * dy);
            jac[j + q] = on * (z[2] * dx - z[0] * dz);
            jac[2 * j + q] = on * (z[0] * dy - z[1] * dx);
        }
    }
}

#endif
