/*
 * The inverse dynamics: gt_inverse_dynamics_at at an IK solution and gt_inverse_dynamics, the
 * principal IK first (docs/model.md#dynamics; gantrytau/dynamics/inverse.py is the same in
 * Python, with numpy's solves).
 *
 * z = (X, Y, Z, alpha, beta, gamma, q1..q5), tied by the six link constraints Phi(z) = 0; the
 * independent x = (X, Y, Z, alpha, gamma), the dependent (beta, q). With Phi_x = dPhi/dx (6x5)
 * and Phi_dep = [dPhi/dbeta, dPhi/dq] (6x6), from the constraints kernels:
 *   S = d(beta, q)/dx = -Phi_dep^-1 Phi_x    (row 0 dbeta/dx, rows 1..5 J5x5)
 *   z_dep' = S x',  z_dep'' = S x'' - Phi_dep^-1 gamma   (gamma: the constraint_curvature kernel)
 *   f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta)           (Q_z: the tree_forces kernel)
 * Both systems are solved by Gaussian elimination with partial pivoting (6x6 once for its six
 * right-hand sides, 5x5 once): fixed sizes, no allocation, bounded loops.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h and the
 * parts on the actuators and the IK.
 */

/* The dynamics kernels' header repeats the preamble every kernels header has (the status, link
 * and limit names, the guarded reciprocal and square root), already defined by
 * gantrytau_kernels.h in this unit: its copies get names of their own here (identical
 * definitions; its kernels call its own reciprocal), and the two headers' settings and pose
 * layout, the same macros with the same values, are defined once. */
#define gt_status_names gt_dynamics_status_names
#define gt_link_labels gt_dynamics_link_labels
#define gt_limit_labels gt_dynamics_limit_labels
#define gt_safe_inverse gt_dynamics_safe_inverse
#define gt_safe_sqrt gt_dynamics_safe_sqrt
#include "gantrytau_dynamics_kernels.h"
#undef gt_status_names
#undef gt_link_labels
#undef gt_limit_labels
#undef gt_safe_inverse
#undef gt_safe_sqrt

/* LU factors of the n x n row-major a (n <= 6) in place, by partial pivoting (rows swapped in a,
 * perm[k] the row swapped with row k at step k), and inverse[k] the reciprocal of U's diagonal.
 * 0 when a pivot is at most GT_SINGULAR_DETERMINANT in size (the matrices are the constraints'
 * derivatives, entries of order metres, and J5x5, of order 1). Inline, called with n a constant:
 * the compiler unrolls the loops. */
static inline int gt_lu_factor(double *a, int n, int perm[6], double inverse[6])
{
    int i, j, k;
    for (k = 0; k < n; ++k) {
        int p = k;
        double best = fabs(a[k * n + k]);
        for (i = k + 1; i < n; ++i) {
            const double size = fabs(a[i * n + k]);
            if (size > best) {
                best = size;
                p = i;
            }
        }
        if (!(best > GT_SINGULAR_DETERMINANT)) return 0;
        perm[k] = p;
        if (p != k) {
            for (j = 0; j < n; ++j) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        }
        inverse[k] = 1.0 / a[k * n + k];
        for (i = k + 1; i < n; ++i) {
            const double l = a[i * n + k] * inverse[k];
            a[i * n + k] = l;
            for (j = k + 1; j < n; ++j) a[i * n + j] -= l * a[k * n + j];
        }
    }
    return 1;
}

/* b := a^-1 b for m right-hand sides (b n x m, row-major) with a's factors from gt_lu_factor:
 * the m columns are independent chains, side by side. */
static inline void gt_lu_solve(const double *lu, int n, const int perm[6], const double inverse[6], double *b, int m)
{
    int i, j, c;
    for (i = 0; i < n; ++i) {
        if (perm[i] != i) {
            for (c = 0; c < m; ++c) {
                const double t = b[i * m + c];
                b[i * m + c] = b[perm[i] * m + c];
                b[perm[i] * m + c] = t;
            }
        }
    }
    for (i = 1; i < n; ++i) {
        for (j = 0; j < i; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * n + j] * b[j * m + c];
        }
    }
    for (i = n - 1; i >= 0; --i) {
        for (j = i + 1; j < n; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * n + j] * b[j * m + c];
        }
        for (c = 0; c < m; ++c) b[i * m + c] *= inverse[i];
    }
}

/* the columns of x = (X, Y, Z, alpha, gamma) in pose6 and in z */
static const int gt_x_columns[5] = { 0, 1, 2, 3, 5 };

static void gt_clear_dynamics(gt_dynamics *result)
{
    if (result != NULL) memset(result, 0, sizeof *result);
}

/* The inputs both functions check besides the pose: rates, accelerations, the mass model. */
static int gt_valid_motion(const double rates5[5], const double accels5[5], const double inertial[21],
                           const double tubes[4], const double gravity[3])
{
    return rates5 != NULL && accels5 != NULL && inertial != NULL && tubes != NULL && gravity != NULL
           && gt_in_range(rates5, 5, GT_MAX_RATE) && gt_in_range(accels5, 5, GT_MAX_ACCEL)
           && gt_in_range(inertial, 21, GT_MAX_INERTIAL) && gt_in_range(tubes, 4, GT_MAX_LENGTH)
           && gt_in_range(gravity, 3, GT_MAX_GRAVITY);
}

/* gt_jacobians' verdict at (trig, q): GT_SINGULAR on the same pivots and determinant, from the
 * same kernel, so the two always agree. */
static gt_status gt_jacobians_verdict(const double trig[9], const double q[5])
{
    static const int pivots[5] = { GT_JACOBIANS_PIVOT_A, GT_JACOBIANS_PIVOT_B, GT_JACOBIANS_PIVOT_D,
                                   GT_JACOBIANS_PIVOT_C, GT_JACOBIANS_PIVOT_F };
    double out[GT_JACOBIANS_SIZE];
    int i;
    gt_kernel_jacobians(trig, q, out);
    for (i = 0; i < 5; ++i) {
        if (fabs(out[pivots[i]]) <= 2.0 * GT_SINGULAR_PIVOT) return GT_SINGULAR;
    }
    if (fabs(out[GT_JACOBIANS_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) return GT_SINGULAR;
    return GT_OK;
}

/* The motion at an IK solution: S = d(beta, q)/dx, z' and z'', and J5x5^T's factors. */
typedef struct {
    double s[6][5], z_dot[11], z_ddot[11], jt[25], inverse[6];
    int perm[6];
} gt_motion;

/* GT_OK with *m filled, or GT_SINGULAR (gt_jacobians' verdict, or a pivot of Phi_dep or J5x5^T). */
static gt_status gt_motion_at(const double trig[9], const double q[5], const double rates5[5], const double accels5[5],
                              gt_motion *m)
{
    double pose_out[GT_CONSTRAINTS_SIZE], q_out[GT_CONSTRAINTS_DQ_SIZE], dep[36], rhs[6], inverse6[6];
    double curvature[GT_CONSTRAINT_CURVATURE_SIZE];
    int perm6[6], i, j, k;
    const double *dphi_dpose, *dphi_dq;
    if (gt_jacobians_verdict(trig, q) != GT_OK) return GT_SINGULAR;
    gt_kernel_constraints(trig, q, pose_out);
    gt_kernel_constraints_dq(trig, q, q_out);
    dphi_dpose = pose_out + GT_CONSTRAINTS_DPHI_DPOSE;
    dphi_dq = q_out + GT_CONSTRAINTS_DQ_DPHI_DQ;
    /* Phi_dep = [dPhi/dbeta, dPhi/dq], row-major */
    for (i = 0; i < 6; ++i) {
        dep[i * 6] = dphi_dpose[i * 6 + 4];
        for (j = 0; j < 5; ++j) dep[i * 6 + 1 + j] = dphi_dq[i * 5 + j];
    }
    if (!gt_lu_factor(dep, 6, perm6, inverse6)) return GT_SINGULAR;
    /* S = -Phi_dep^-1 Phi_x, its five columns at once */
    for (i = 0; i < 6; ++i) {
        for (k = 0; k < 5; ++k) m->s[i][k] = -dphi_dpose[i * 6 + gt_x_columns[k]];
    }
    gt_lu_solve(dep, 6, perm6, inverse6, &m->s[0][0], 5);
    /* z' and z'': x's own, then (beta, q) = S x' and S x'' - Phi_dep^-1 gamma */
    for (k = 0; k < 5; ++k) {
        m->z_dot[gt_x_columns[k]] = rates5[k];
        m->z_ddot[gt_x_columns[k]] = accels5[k];
    }
    for (i = 0; i < 6; ++i) {
        double rate = 0.0;
        for (k = 0; k < 5; ++k) rate += m->s[i][k] * rates5[k];
        m->z_dot[i == 0 ? 4 : 5 + i] = rate;
    }
    gt_kernel_constraint_curvature(trig, q, m->z_dot, curvature);
    for (i = 0; i < 6; ++i) rhs[i] = curvature[GT_CONSTRAINT_CURVATURE_GAMMA + i];
    gt_lu_solve(dep, 6, perm6, inverse6, rhs, 1);
    for (i = 0; i < 6; ++i) {
        double accel = -rhs[i];
        for (k = 0; k < 5; ++k) accel += m->s[i][k] * accels5[k];
        m->z_ddot[i == 0 ? 4 : 5 + i] = accel;
    }
    /* J5x5^T, rows 1..5 of S transposed */
    for (i = 0; i < 5; ++i) {
        for (j = 0; j < 5; ++j) m->jt[i * 5 + j] = m->s[1 + j][i];
    }
    if (!gt_lu_factor(m->jt, 5, m->perm, m->inverse)) return GT_SINGULAR;
    return GT_OK;
}

/* f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta) for n sets of generalized forces Q_z (11 x n,
 * row-major: the forces' n columns, 1 or the regressor's 21), into f (5 x n). */
static inline void gt_actuator_forces(const gt_motion *m, const double *q_z, int n, double *f)
{
    int i, c;
    for (i = 0; i < 5; ++i) {
        for (c = 0; c < n; ++c) f[i * n + c] = q_z[gt_x_columns[i] * n + c] + m->s[0][i] * q_z[4 * n + c];
    }
    gt_lu_solve(m->jt, 5, m->perm, m->inverse, f, n);
    for (i = 0; i < 5; ++i) {
        for (c = 0; c < n; ++c) f[i * n + c] += q_z[(6 + i) * n + c];
    }
}

static gt_status gt_dynamics_at(const double trig[9], const double q[5], const double rates5[5],
                                const double accels5[5], const double inertial[21], const double tubes[4],
                                const double gravity[3], gt_dynamics *result)
{
    gt_motion m;
    double tree[GT_TREE_FORCES_SIZE], force[5];
    int i;
    if (gt_motion_at(trig, q, rates5, accels5, &m) != GT_OK) return GT_SINGULAR;
    gt_kernel_tree_forces(trig, q, m.z_dot, m.z_ddot, inertial, tubes, gravity, tree);
    gt_actuator_forces(&m, tree + GT_TREE_FORCES_FORCES, 1, force);
    /* bounded past the pivots within the input ranges; kept as the guarantee of no NaN or inf */
    if (!gt_all_finite(force, 5) || !gt_all_finite(m.z_dot, 11) || !gt_all_finite(m.z_ddot, 11)) return GT_SINGULAR;
    result->beta_dot = m.z_dot[4];
    result->beta_ddot = m.z_ddot[4];
    for (i = 0; i < 5; ++i) {
        result->q[i] = q[i];
        result->q_dot[i] = m.z_dot[6 + i];
        result->q_ddot[i] = m.z_ddot[6 + i];
        result->force[i] = force[i];
    }
    return GT_OK;
}

gt_status gt_inverse_dynamics_at(const double pose5[5], const gt_solution *solution, const double rates5[5],
                                 const double accels5[5], const double inertial[21], const double tubes[4],
                                 const double gravity[3], gt_dynamics *result)
{
    double trig[9];
    gt_status status;
    if (result == NULL) return GT_INVALID_INPUT;
    gt_clear_dynamics(result);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q) || !gt_valid_motion(rates5, accels5, inertial, tubes, gravity)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    status = gt_dynamics_at(trig, solution->q, rates5, accels5, inertial, tubes, gravity, result);
    if (status != GT_OK) {
        gt_clear_dynamics(result);
        return status;
    }
    result->beta = solution->beta;
    return GT_OK;
}

gt_status gt_inverse_dynamics(const double pose5[5], const double rates5[5], const double accels5[5], int mode,
                              const double inertial[21], const double tubes[4], const double gravity[3],
                              gt_dynamics *result, int *link)
{
    gt_solution solution;
    gt_status status;
    gt_set_link(link, GT_LINK_NONE);
    if (result == NULL) return GT_INVALID_INPUT;
    gt_clear_dynamics(result);
    if (!gt_valid_pose5(pose5) || mode < 0 || mode > 7 || !gt_valid_motion(rates5, accels5, inertial, tubes, gravity)) {
        return GT_INVALID_INPUT;
    }
    status = gt_ik(pose5, mode, &solution, link);
    if (status != GT_OK) return status;
    return gt_inverse_dynamics_at(pose5, &solution, rates5, accels5, inertial, tubes, gravity, result);
}

gt_status gt_inverse_dynamics_regressor_at(const double pose5[5], const gt_solution *solution, const double rates5[5],
                                           const double accels5[5], const double tubes[4], const double gravity[3],
                                           double regressor[105])
{
    static const double no_inertial[21] = { 0.0 }; /* checked in range with the rest; the regressor takes none */
    double trig[9], tree[GT_TREE_REGRESSOR_SIZE];
    gt_motion m;
    if (regressor == NULL) return GT_INVALID_INPUT;
    gt_zero(regressor, 105);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q) || !gt_valid_motion(rates5, accels5, no_inertial, tubes, gravity)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    if (gt_motion_at(trig, solution->q, rates5, accels5, &m) != GT_OK) return GT_SINGULAR;
    gt_kernel_tree_regressor(trig, solution->q, m.z_dot, m.z_ddot, tubes, gravity, tree);
    /* Y_z is 11 x 21 row-major: its 21 columns at once */
    gt_actuator_forces(&m, tree + GT_TREE_REGRESSOR_REGRESSOR, 21, regressor);
    if (!gt_all_finite(regressor, 105)) {
        gt_zero(regressor, 105);
        return GT_SINGULAR;
    }
    return GT_OK;
}
