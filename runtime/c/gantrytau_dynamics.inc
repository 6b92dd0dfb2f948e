/*
 * The inverse dynamics: gt_inverse_dynamics_at at an IK solution and gt_inverse_dynamics, the
 * principal IK first (docs/model.md#dynamics; gantrytau/dynamics/inverse.py is the same in
 * Python, with numpy's solves).
 *
 * z = (X, Y, Z, alpha, beta, gamma, q1..q5), tied by the six link constraints Phi(z) = 0; the
 * independent x = (X, Y, Z, alpha, gamma), the dependent (beta, q). With Phi_x = dPhi/dx (6x5)
 * and Phi_dep = [dPhi/dbeta, dPhi/dq] (6x6), from the constraints kernels:
 *   Phi_dep z_dep' = -Phi_x x',  Phi_dep z_dep'' = -Phi_x x'' - gamma   (gamma: the constraint_curvature kernel)
 * solved by Phi_dep's sparsity (gt_dep_solve: a 2x2 system and substitution), and the actuator
 * forces by Lagrange's multipliers (gt_actuator_forces; Q_z: the tree_forces kernel):
 *   (dPhi/dpose)^T lambda = Q_pose,  f = Q_q - (dPhi/dq)^T lambda
 * the same f as docs/model.md's f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta) (the derivation at
 * gt_actuator_forces), which remains the fallback. Fixed sizes, no allocation, bounded loops.
 *
 * Speed: the hot path's code (the kernels are ~30 kB of instructions) is about the size of the
 * instruction cache, and a call spent more time fetching code than computing: so the verdict's
 * kernel is inlined to the part it needs, gt_motion_at inlines its kernels (the constraints'
 * Phi, unused, is dropped), and the linear algebra is a small part of the code. Before: 6x6 LU
 * with six right-hand sides and a 5x5 LU of J5x5^T, gt_inverse_dynamics_at ~900 ns; now ~510 ns
 * (bench/results.md).
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h and the
 * parts on the actuators and the IK.
 */

/* the dynamics kernels (they include gantrytau_kernels.h for the settings and the guarded helpers) */
#include "gantrytau_dynamics_kernels.h"

/* Inlined wherever called, so that each call's sizes are constants the loops unroll to. */
#if defined(__GNUC__)
#define GT_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define GT_ALWAYS_INLINE inline
#endif

#if defined(__GNUC__)
#define GT_FLATTEN __attribute__((flatten))
#else
#define GT_FLATTEN
#endif

/* LU factors of the n x n row-major a (n <= 6) in place, by partial pivoting (rows swapped in a,
 * perm[k] the row swapped with row k at step k), and inverse[k] the reciprocal of U's diagonal.
 * 0 when a pivot is at most GT_SINGULAR_DETERMINANT in size (the matrices are the constraints'
 * derivatives, entries of order metres, and J5x5, of order 1). Inline, called with n a constant:
 * unrolled (GT_UNROLLED). For the regressor's 21 right-hand sides and the fallback. */
static inline int gt_lu_factor(double *a, int n, int perm[6], double inverse[6])
{
    int i, j, k;
    GT_UNROLLED
    for (k = 0; k < n; ++k) {
        int p = k;
        double best = fabs(a[k * n + k]);
        GT_UNROLLED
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
            GT_UNROLLED
            for (j = 0; j < n; ++j) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        }
        inverse[k] = 1.0 / a[k * n + k];
        GT_UNROLLED
        for (i = k + 1; i < n; ++i) {
            const double l = a[i * n + k] * inverse[k];
            a[i * n + k] = l;
            GT_UNROLLED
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
    GT_UNROLLED
    for (i = 0; i < n; ++i) {
        if (perm[i] != i) {
            for (c = 0; c < m; ++c) {
                const double t = b[i * m + c];
                b[i * m + c] = b[perm[i] * m + c];
                b[perm[i] * m + c] = t;
            }
        }
    }
    GT_UNROLLED
    for (i = 1; i < n; ++i) {
        GT_UNROLLED
        for (j = 0; j < i; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * n + j] * b[j * m + c];
        }
    }
    GT_UNROLLED
    for (i = n - 1; i >= 0; --i) {
        GT_UNROLLED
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
 * same kernel, so the two always agree. The kernel is inlined here (flatten) and its outputs read
 * at constant places, so the compiler drops what the verdict does not need (J5x5, J5x6 and the
 * reciprocals of the pivots): the pivots and the determinant are computed by the same
 * operations, to the same bits. */
static GT_FLATTEN gt_status gt_jacobians_verdict(const double trig[9], const double q[5])
{
    double out[GT_JACOBIANS_SIZE];
    gt_kernel_jacobians(trig, q, out);
    if (fabs(out[GT_JACOBIANS_PIVOT_A]) <= 2.0 * GT_SINGULAR_PIVOT || fabs(out[GT_JACOBIANS_PIVOT_B]) <= 2.0 * GT_SINGULAR_PIVOT
        || fabs(out[GT_JACOBIANS_PIVOT_D]) <= 2.0 * GT_SINGULAR_PIVOT || fabs(out[GT_JACOBIANS_PIVOT_C]) <= 2.0 * GT_SINGULAR_PIVOT
        || fabs(out[GT_JACOBIANS_PIVOT_F]) <= 2.0 * GT_SINGULAR_PIVOT
        || fabs(out[GT_JACOBIANS_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) {
        return GT_SINGULAR;
    }
    return GT_OK;
}

/* Phi_dep = [dPhi/dbeta, dPhi/dq] is sparse by the machine's topology: link A moves with cart 1
 * alone, B with cart 2, C with cart 2 and its own length q4, D and E with cart 3, F with cart 3
 * and its length q5. With b_k = dPhi_k/dbeta (every row) and the rows' own entries of dPhi/dq:
 *   A: b_A beta' + a1 q1'                      D: b_D beta' + d3 q3'
 *   B: b_B beta' + b2 q2'                      E: b_E beta' + e3 q3'
 *   C: b_C beta' + c2 q2' + c4 q4'             F: b_F beta' + f3 q3' + f5 q5'
 * So Phi_dep w = r is the 2x2 system of rows D, E for (beta', q3') (its determinant
 * b_D e3 - b_E d3, the arm-3 determinant) and then q1', q2', q4', q5' by substitution, dividing
 * by a1, b2, c4 and f5: the pivots gt_jacobians checks (with the determinant), so past its
 * verdict none is zero. gt_dep keeps those entries and the reciprocals, computed once for all
 * the right-hand sides. */
typedef struct {
    double b[6], a1, b2, c2, c4, d3, e3, f3, f5;
    double inverse_det, inverse_a1, inverse_b2, inverse_c4, inverse_f5;
} gt_dep;

static inline void gt_dep_factor(const double *dphi_dpose, const double *dphi_dq, gt_dep *d)
{
    int i;
    for (i = 0; i < 6; ++i) d->b[i] = dphi_dpose[i * 6 + 4];
    d->a1 = dphi_dq[0 * 5 + 0];
    d->b2 = dphi_dq[1 * 5 + 1];
    d->c2 = dphi_dq[2 * 5 + 1];
    d->c4 = dphi_dq[2 * 5 + 3];
    d->d3 = dphi_dq[3 * 5 + 2];
    d->e3 = dphi_dq[4 * 5 + 2];
    d->f3 = dphi_dq[5 * 5 + 2];
    d->f5 = dphi_dq[5 * 5 + 4];
    d->inverse_det = 1.0 / (d->b[3] * d->e3 - d->b[4] * d->d3);
    d->inverse_a1 = 1.0 / d->a1;
    d->inverse_b2 = 1.0 / d->b2;
    d->inverse_c4 = 1.0 / d->c4;
    d->inverse_f5 = 1.0 / d->f5;
}

/* r := Phi_dep^-1 r for m right-hand sides (r 6 x m, row-major, rows A..F in; rows beta, q1..q5
 * out). */
static inline void gt_dep_solve(const gt_dep *d, double *r, int m)
{
    int c;
    for (c = 0; c < m; ++c) {
        const double beta = (r[3 * m + c] * d->e3 - r[4 * m + c] * d->d3) * d->inverse_det;
        const double q3 = (d->b[3] * r[4 * m + c] - d->b[4] * r[3 * m + c]) * d->inverse_det;
        const double q1 = (r[c] - d->b[0] * beta) * d->inverse_a1;
        const double q2 = (r[m + c] - d->b[1] * beta) * d->inverse_b2;
        const double q4 = (r[2 * m + c] - d->b[2] * beta - d->c2 * q2) * d->inverse_c4;
        const double q5 = (r[5 * m + c] - d->b[5] * beta - d->f3 * q3) * d->inverse_f5;
        r[c] = beta;
        r[m + c] = q1;
        r[2 * m + c] = q2;
        r[3 * m + c] = q3;
        r[4 * m + c] = q4;
        r[5 * m + c] = q5;
    }
}

/* The motion at an IK solution: z' and z'', dPhi/dpose and Phi_dep's entries. */
typedef struct {
    double z_dot[11], z_ddot[11], dphi_dpose[36];
    gt_dep dep;
} gt_motion;

/* GT_OK with *m filled, or GT_SINGULAR (gt_jacobians' verdict). Its kernels inlined (flatten):
 * the outputs it does not read are not computed. */
static GT_FLATTEN gt_status gt_motion_at(const double trig[9], const double q[5], const double rates5[5], const double accels5[5],
                              gt_motion *m)
{
    double pose_out[GT_CONSTRAINTS_SIZE], q_out[GT_CONSTRAINTS_DQ_SIZE], rhs[6];
    double curvature[GT_CONSTRAINT_CURVATURE_SIZE];
    int i, k;
    if (gt_jacobians_verdict(trig, q) != GT_OK) return GT_SINGULAR;
    gt_kernel_constraints(trig, q, pose_out);
    gt_kernel_constraints_dq(trig, q, q_out);
    for (i = 0; i < 36; ++i) m->dphi_dpose[i] = pose_out[GT_CONSTRAINTS_DPHI_DPOSE + i];
    gt_dep_factor(m->dphi_dpose, q_out + GT_CONSTRAINTS_DQ_DPHI_DQ, &m->dep);
    /* z' and z'': x's own, then Phi_dep (beta, q)' = -Phi_x x' and Phi_dep (beta, q)'' = -Phi_x x'' - gamma */
    for (k = 0; k < 5; ++k) {
        m->z_dot[gt_x_columns[k]] = rates5[k];
        m->z_ddot[gt_x_columns[k]] = accels5[k];
    }
    for (i = 0; i < 6; ++i) {
        double rate = 0.0;
        for (k = 0; k < 5; ++k) rate -= m->dphi_dpose[i * 6 + gt_x_columns[k]] * rates5[k];
        rhs[i] = rate;
    }
    gt_dep_solve(&m->dep, rhs, 1);
    m->z_dot[4] = rhs[0];
    for (i = 0; i < 5; ++i) m->z_dot[6 + i] = rhs[1 + i];
    gt_kernel_constraint_curvature(trig, q, m->z_dot, curvature);
    for (i = 0; i < 6; ++i) {
        double accel = -curvature[GT_CONSTRAINT_CURVATURE_GAMMA + i];
        for (k = 0; k < 5; ++k) accel -= m->dphi_dpose[i * 6 + gt_x_columns[k]] * accels5[k];
        rhs[i] = accel;
    }
    gt_dep_solve(&m->dep, rhs, 1);
    m->z_ddot[4] = rhs[0];
    for (i = 0; i < 5; ++i) m->z_ddot[6 + i] = rhs[1 + i];
    return GT_OK;
}

/* The actuator forces f (5 x n, row-major) of n sets of generalized forces Q_z (11 x n: the
 * forces' 1 column or the regressor's 21), by Lagrange's multipliers. The bodies' Q_z is balanced
 * by the actuators' forces on the q rows and the constraints' on every row:
 *   Q_z = Phi_z^T lambda + [0; f],   so   (dPhi/dpose)^T lambda = Q_pose,   f = Q_q - (dPhi/dq)^T lambda.
 * It is the virtual-work force f_vw = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta) (docs/model.md): the
 * admissible motions z' = T x', T = [I; dbeta/dx; J5x5] (in z's order), have Phi_z T = 0, that is
 * (dPhi/dpose) T_pose = -(dPhi/dq) J5x5 with T_pose = T's six pose rows. So
 *   J5x5^T f = J5x5^T Q_q - ((dPhi/dq) J5x5)^T lambda = J5x5^T Q_q + T_pose^T (dPhi/dpose)^T lambda
 *            = J5x5^T Q_q + T_pose^T Q_pose = J5x5^T Q_q + Q_x + dbeta/dx^T Q_beta = J5x5^T f_vw,
 * and J5x5 is regular. The two need the same regularity: where Phi_dep is regular (past the
 * verdict), a pose motion with q fixed (a null vector of dPhi/dpose) is an admissible motion
 * with J5x5 x' = 0 and x' != 0, and the converse, so dPhi/dpose is singular exactly where J5x5 is
 * (an FK singularity). One dense 6x6 LU (of (dPhi/dpose)^T) replaces S's five columns and J5x5^T's
 * 5x5 LU, and the product with dPhi/dq is sparse. Where that LU meets a pivot at most
 * GT_SINGULAR_DETERMINANT, gt_actuator_forces_vw below decides, as before: 0 if J5x5^T's LU does
 * too (then GT_SINGULAR). */
static int gt_actuator_forces_vw(const gt_motion *m, const double *q_z, int n, double *f);

/* lambda := a^-T b for one right-hand side: Gaussian elimination with partial pivoting on
 * [a^T | b], fully unrolled; rows swapped unconditionally (also when the pivot row is already
 * the row: no branch, and one code path). 0 on a pivot at most GT_SINGULAR_DETERMINANT. */
static inline int gt_solve_transposed6(const double a[36], const double b[6], double lambda[6])
{
    double u[6][7], inverse[6];
    int i, j, k;
    GT_UNROLLED
    for (i = 0; i < 6; ++i) {
        GT_UNROLLED
        for (j = 0; j < 6; ++j) u[i][j] = a[j * 6 + i];
        u[i][6] = b[i];
    }
    GT_UNROLLED
    for (k = 0; k < 6; ++k) {
        int p = k;
        double best = fabs(u[k][k]);
        GT_UNROLLED
        for (i = k + 1; i < 6; ++i) {
            const double size = fabs(u[i][k]);
            if (size > best) {
                best = size;
                p = i;
            }
        }
        if (!(best > GT_SINGULAR_DETERMINANT)) return 0;
        GT_UNROLLED
        for (j = k; j < 7; ++j) {
            const double t = u[k][j];
            u[k][j] = u[p][j];
            u[p][j] = t;
        }
        inverse[k] = 1.0 / u[k][k];
        GT_UNROLLED
        for (i = k + 1; i < 6; ++i) {
            const double l = u[i][k] * inverse[k];
            GT_UNROLLED
            for (j = k + 1; j < 7; ++j) u[i][j] -= l * u[k][j];
        }
    }
    GT_UNROLLED
    for (i = 5; i >= 0; --i) {
        double x = u[i][6];
        GT_UNROLLED
        for (j = i + 1; j < 6; ++j) x -= u[i][j] * lambda[j];
        lambda[i] = x * inverse[i];
    }
    return 1;
}

static GT_ALWAYS_INLINE int gt_actuator_forces(const gt_motion *m, const double *q_z, int n, double *f)
{
    double lambda[6 * 21];
    const gt_dep *d = &m->dep;
    int c;
    if (n == 1) {
        if (!gt_solve_transposed6(m->dphi_dpose, q_z, lambda)) return gt_actuator_forces_vw(m, q_z, n, f);
    } else {
        double pt[36], inverse[6];
        int perm[6], i, j;
        for (i = 0; i < 6; ++i) {
            for (j = 0; j < 6; ++j) pt[i * 6 + j] = m->dphi_dpose[j * 6 + i];
        }
        if (!gt_lu_factor(pt, 6, perm, inverse)) return gt_actuator_forces_vw(m, q_z, n, f);
        for (i = 0; i < 6 * n; ++i) lambda[i] = q_z[i];
        gt_lu_solve(pt, 6, perm, inverse, lambda, n);
    }
    for (c = 0; c < n; ++c) {
        const double la = lambda[c], lb = lambda[n + c], lc = lambda[2 * n + c], ld = lambda[3 * n + c];
        const double le = lambda[4 * n + c], lf = lambda[5 * n + c];
        f[c] = q_z[6 * n + c] - d->a1 * la;
        f[n + c] = q_z[7 * n + c] - d->b2 * lb - d->c2 * lc;
        f[2 * n + c] = q_z[8 * n + c] - (d->d3 * ld + d->e3 * le + d->f3 * lf);
        f[3 * n + c] = q_z[9 * n + c] - d->c4 * lc;
        f[4 * n + c] = q_z[10 * n + c] - d->f5 * lf;
    }
    return 1;
}

/* The virtual-work force f = Q_q + J5x5^-T (Q_x + dbeta/dx^T Q_beta), S = [dbeta/dx; J5x5] =
 * -Phi_dep^-1 Phi_x by the sparse solve: where dPhi/dpose's LU met a small pivot. 0 where
 * J5x5^T's does too. Kept out of line: rarely run. */
static GT_NOINLINE int gt_actuator_forces_vw(const gt_motion *m, const double *q_z, int n, double *f)
{
    double s[6][5], jt[25], inverse[6];
    int perm[6], i, j, c;
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 5; ++j) s[i][j] = -m->dphi_dpose[i * 6 + gt_x_columns[j]];
    }
    gt_dep_solve(&m->dep, &s[0][0], 5);
    for (i = 0; i < 5; ++i) {
        for (j = 0; j < 5; ++j) jt[i * 5 + j] = s[1 + j][i];
    }
    if (!gt_lu_factor(jt, 5, perm, inverse)) return 0;
    for (i = 0; i < 5; ++i) {
        for (c = 0; c < n; ++c) f[i * n + c] = q_z[gt_x_columns[i] * n + c] + s[0][i] * q_z[4 * n + c];
    }
    gt_lu_solve(jt, 5, perm, inverse, f, n);
    for (i = 0; i < 5; ++i) {
        for (c = 0; c < n; ++c) f[i * n + c] += q_z[(6 + i) * n + c];
    }
    return 1;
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
    if (!gt_actuator_forces(&m, tree + GT_TREE_FORCES_FORCES, 1, force)) return GT_SINGULAR;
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

/* gt_inverse_dynamics_at past the checks of pose5 and the motion (result cleared): the
 * solution's checks, then the dynamics. */
static gt_status gt_dynamics_at_solution(const double pose5[5], const gt_solution *solution, const double rates5[5],
                                         const double accels5[5], const double inertial[21], const double tubes[4],
                                         const double gravity[3], gt_dynamics *result)
{
    double trig[9];
    gt_status status;
    if (solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE) || !gt_valid_q(solution->q)) {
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

gt_status gt_inverse_dynamics_at(const double pose5[5], const gt_solution *solution, const double rates5[5],
                                 const double accels5[5], const double inertial[21], const double tubes[4],
                                 const double gravity[3], gt_dynamics *result)
{
    if (result == NULL) return GT_INVALID_INPUT;
    gt_clear_dynamics(result);
    if (!gt_valid_pose5(pose5) || !gt_valid_motion(rates5, accels5, inertial, tubes, gravity)) return GT_INVALID_INPUT;
    return gt_dynamics_at_solution(pose5, solution, rates5, accels5, inertial, tubes, gravity, result);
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
    /* as gt_inverse_dynamics_at, whose checks of pose5 and the motion are those above */
    return gt_dynamics_at_solution(pose5, &solution, rates5, accels5, inertial, tubes, gravity, result);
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
    if (!gt_actuator_forces(&m, tree + GT_TREE_REGRESSOR_REGRESSOR, 21, regressor)
        || !gt_all_finite(regressor, 105)) {
        gt_zero(regressor, 105);
        return GT_SINGULAR;
    }
    return GT_OK;
}
