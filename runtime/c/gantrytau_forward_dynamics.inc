/*
 * The forward dynamics in actuator space with the drive: gt_forward_dynamics
 * (gantrytau/dynamics/forward.py is the same in Python, its route over gt_inverse_dynamics_at).
 *
 * From the state (q, q_dot) and the motor torques tau:
 *   1. pose6 by warm FK (gt_fk from the caller's guess), x_dot = J5x5^-1 q_dot (gt_jacobians);
 *   2. the mechanism is affine in the pose accelerations: f = A x_ddot + c, q_ddot = J5x5 x_ddot + a0.
 *      c and a0 are one gt_inverse_dynamics_at call at x_ddot = 0; A's five columns are calls at
 *      zero rates, zero gravity and x_ddot = e_i (exact: no difference is taken);
 *   3. M_q = A J5x5^-1, b_q = c - M_q a0 (f = M_q q_ddot + b_q);
 *   4. the drive: (M_q + diag(J_r n^2)) q_ddot = n tau - b q_dot - c_C tanh(q_dot / v_band) - b_q.
 * The solves are Gaussian elimination with partial pivoting on fixed 5x5 systems: no
 * allocation, bounded loops. Only the library's public functions are called (gt_fk,
 * gt_jacobians, gt_inverse_dynamics_at), so this part does not depend on the inverse dynamics'
 * internals. Six inverse dynamics evaluations per call: design/dynamic-plant.md's route A.
 *
 * A part of gantrytau.c, included there after gantrytau_dynamics.inc (not compiled alone).
 */

/* LU factors of the 5x5 row-major a in place with partial pivoting (perm[k]: the row swapped with
 * row k at step k; inverse[k]: 1 / U's diagonal); 0 when a pivot is not above `tiny` times the
 * largest entry (or the matrix is not finite). */
static int gt_fd_lu5(double a[25], int perm[5], double inverse[5], double tiny)
{
    double scale = 0.0;
    int i, j, k;
    for (i = 0; i < 25; ++i) scale = gt_max(scale, fabs(a[i]));
    if (!(scale > 0.0) || !isfinite(scale)) return 0;
    for (k = 0; k < 5; ++k) {
        int p = k;
        double best = fabs(a[k * 5 + k]);
        for (i = k + 1; i < 5; ++i) {
            if (fabs(a[i * 5 + k]) > best) {
                best = fabs(a[i * 5 + k]);
                p = i;
            }
        }
        if (!(best > tiny * scale)) return 0;
        perm[k] = p;
        if (p != k) {
            for (j = 0; j < 5; ++j) {
                const double t = a[k * 5 + j];
                a[k * 5 + j] = a[p * 5 + j];
                a[p * 5 + j] = t;
            }
        }
        inverse[k] = 1.0 / a[k * 5 + k];
        for (i = k + 1; i < 5; ++i) {
            const double l = a[i * 5 + k] * inverse[k];
            a[i * 5 + k] = l;
            for (j = k + 1; j < 5; ++j) a[i * 5 + j] -= l * a[k * 5 + j];
        }
    }
    return 1;
}

/* b := a^-1 b (b: 5 x m row-major) with the factors of gt_fd_lu5 */
static void gt_fd_solve5(const double lu[25], const int perm[5], const double inverse[5], double *b, int m)
{
    int i, j, c;
    for (i = 0; i < 5; ++i) {
        if (perm[i] != i) {
            for (c = 0; c < m; ++c) {
                const double t = b[i * m + c];
                b[i * m + c] = b[perm[i] * m + c];
                b[perm[i] * m + c] = t;
            }
        }
    }
    for (i = 1; i < 5; ++i) {
        for (j = 0; j < i; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * 5 + j] * b[j * m + c];
        }
    }
    for (i = 4; i >= 0; --i) {
        for (j = i + 1; j < 5; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * 5 + j] * b[j * m + c];
        }
        for (c = 0; c < m; ++c) b[i * m + c] *= inverse[i];
    }
}

/* every drive parameter finite, rotor inertia, viscous and Coulomb friction >= 0, the gains
 * and v_band > 0, all within GT_MAX_INERTIAL */
static int gt_fd_valid_drive(const double rotor_inertia[5], const double viscous[5], const double coulomb[5],
                             double v_band, const double gain[5])
{
    int i;
    if (rotor_inertia == NULL || viscous == NULL || coulomb == NULL || gain == NULL) return 0;
    if (!(v_band > 0.0 && v_band <= GT_MAX_INERTIAL)) return 0;
    for (i = 0; i < 5; ++i) {
        if (!(rotor_inertia[i] >= 0.0 && rotor_inertia[i] <= GT_MAX_INERTIAL)) return 0;
        if (!(viscous[i] >= 0.0 && viscous[i] <= GT_MAX_INERTIAL)) return 0;
        if (!(coulomb[i] >= 0.0 && coulomb[i] <= GT_MAX_INERTIAL)) return 0;
        if (!(gain[i] > 0.0 && gain[i] <= GT_MAX_INERTIAL)) return 0;
    }
    return 1;
}

static void gt_fd_clear(double pose6[6], double q_ddot[5], double m_q[25], double b_q[5])
{
    if (pose6 != NULL) gt_zero(pose6, 6);
    if (q_ddot != NULL) gt_zero(q_ddot, 5);
    if (m_q != NULL) gt_zero(m_q, 25);
    if (b_q != NULL) gt_zero(b_q, 5);
}

/* angle - reference into [-pi, pi), added to reference: the angle continuous with the guess */
static double gt_fd_near(double angle, double reference)
{
    const double two_pi = 2.0 * GT_PI;
    const double d = angle - reference + GT_PI;
    return reference + (d - two_pi * floor(d / two_pi)) - GT_PI;
}

gt_status gt_forward_dynamics(const double guess6[6], const double q[5], const double q_dot[5], const double tau[5],
                              const double inertial[21], const double tubes[4], const double gravity[3],
                              const double rotor_inertia[5], const double viscous[5], const double coulomb[5],
                              double v_band, const double gain[5], double pose6[6], double q_ddot[5],
                              double m_q[25], double b_q[5])
{
    static const double zero5[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
    static const double zero3[3] = { 0.0, 0.0, 0.0 };
    double pose[6], pose5[5], j5x5[25], lu[25], jinv[25], x_dot[5], a[25], mq[25], bq[5], mass[25], rhs[5];
    double a0[5], c[5];
    double inverse[5];
    int perm[5], i, j, k, iterations;
    gt_solution solution;
    gt_dynamics result;
    gt_status status;
    if (pose6 == NULL || q_ddot == NULL) {
        gt_fd_clear(pose6, q_ddot, m_q, b_q);
        return GT_INVALID_INPUT;
    }
    gt_fd_clear(pose6, q_ddot, m_q, b_q);
    if (!gt_valid_q(q) || q_dot == NULL || !gt_in_range(q_dot, 5, GT_MAX_RATE) || tau == NULL
        || !gt_in_range(tau, 5, GT_MAX_INERTIAL) || (guess6 != NULL && !gt_valid_pose6(guess6))
        || !gt_fd_valid_drive(rotor_inertia, viscous, coulomb, v_band, gain)) {
        return GT_INVALID_INPUT;
    }
    /* 1. the pose by warm FK, the angles continuous with the guess's */
    status = gt_fk(q, guess6, pose, &iterations);
    if (status != GT_OK) return status;
    if (guess6 != NULL) {
        for (i = 3; i < 6; ++i) pose[i] = gt_fd_near(pose[i], guess6[i]);
    }
    pose5[0] = pose[0];
    pose5[1] = pose[1];
    pose5[2] = pose[2];
    pose5[3] = pose[3];
    pose5[4] = pose[5];
    memset(&solution, 0, sizeof solution); /* trig zero: computed afresh */
    solution.beta = pose[4];
    solution.limit = GT_LIMIT_NONE;
    for (i = 0; i < 5; ++i) solution.q[i] = q[i];
    status = gt_jacobians(pose5, &solution, j5x5, NULL);
    if (status != GT_OK) return status;
    /* x_dot = J5x5^-1 q_dot and J5x5^-1 itself (for M_q) from one factorisation */
    memcpy(lu, j5x5, sizeof lu);
    if (!gt_fd_lu5(lu, perm, inverse, 1e-12)) return GT_SINGULAR;
    for (i = 0; i < 5; ++i) x_dot[i] = q_dot[i];
    gt_fd_solve5(lu, perm, inverse, x_dot, 1);
    for (i = 0; i < 25; ++i) jinv[i] = (i % 6 == 0) ? 1.0 : 0.0;
    gt_fd_solve5(lu, perm, inverse, jinv, 5);
    if (!gt_all_finite(x_dot, 5)) return GT_SINGULAR;
    if (!gt_in_range(x_dot, 5, GT_MAX_RATE)) return GT_INVALID_INPUT;
    /* 2. c and a0: x_ddot = 0 with the rates and gravity */
    status = gt_inverse_dynamics_at(pose5, &solution, x_dot, zero5, inertial, tubes, gravity, &result);
    if (status != GT_OK) return status;
    for (i = 0; i < 5; ++i) {
        c[i] = result.force[i];
        a0[i] = result.q_ddot[i];
    }
    /* A's columns: no rates, no gravity, x_ddot = e_k */
    for (k = 0; k < 5; ++k) {
        double e[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
        e[k] = 1.0;
        status = gt_inverse_dynamics_at(pose5, &solution, zero5, e, inertial, tubes, zero3, &result);
        if (status != GT_OK) return status;
        for (i = 0; i < 5; ++i) a[i * 5 + k] = result.force[i];
    }
    /* 3. M_q = A J5x5^-1, b_q = c - M_q a0 */
    for (i = 0; i < 5; ++i) {
        for (j = 0; j < 5; ++j) {
            double sum = 0.0;
            for (k = 0; k < 5; ++k) sum += a[i * 5 + k] * jinv[k * 5 + j];
            mq[i * 5 + j] = sum;
        }
    }
    for (i = 0; i < 5; ++i) {
        double sum = c[i];
        for (k = 0; k < 5; ++k) sum -= mq[i * 5 + k] * a0[k];
        bq[i] = sum;
    }
    /* 4. the drive: (M_q + J_r n^2) q_ddot = n tau - b q_dot - c_C tanh(q_dot / v_band) - b_q */
    for (i = 0; i < 25; ++i) mass[i] = mq[i];
    for (i = 0; i < 5; ++i) {
        mass[i * 6] += rotor_inertia[i] * gain[i] * gain[i];
        rhs[i] = gain[i] * tau[i] - viscous[i] * q_dot[i] - coulomb[i] * tanh(q_dot[i] / v_band) - bq[i];
    }
    if (!gt_fd_lu5(mass, perm, inverse, 1e-14)) return GT_SINGULAR;
    gt_fd_solve5(mass, perm, inverse, rhs, 1);
    if (!gt_all_finite(rhs, 5) || !gt_all_finite(mq, 25) || !gt_all_finite(bq, 5) || !gt_all_finite(pose, 6)) {
        return GT_SINGULAR;
    }
    for (i = 0; i < 6; ++i) pose6[i] = pose[i];
    for (i = 0; i < 5; ++i) q_ddot[i] = rhs[i];
    if (m_q != NULL) memcpy(m_q, mq, sizeof mq);
    if (b_q != NULL) memcpy(b_q, bq, sizeof bq);
    return GT_OK;
}
