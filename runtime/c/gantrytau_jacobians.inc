/*
 * The public functions at a solved pose: gt_jacobians, gt_limit_margins, gt_link_velocities, and
 * gt_constraints at any pose; each is one kernel call, checked.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h and the
 * parts on the limits and the actuators.
 */

gt_status gt_jacobians(const double pose5[5], const gt_solution *solution, double j5x5[25], double j5x6[30])
{
    /* the pivot of the constraint that fixes each actuator: q1 A, q2 B, q3 D, q4 C, q5 F */
    static const int pivots[5] = { GT_JACOBIANS_PIVOT_A, GT_JACOBIANS_PIVOT_B, GT_JACOBIANS_PIVOT_D,
                                   GT_JACOBIANS_PIVOT_C, GT_JACOBIANS_PIVOT_F };
    double trig[9], out[GT_JACOBIANS_SIZE];
    gt_status status = GT_OK;
    int i;
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q)) {
        status = GT_INVALID_INPUT;
    } else {
        gt_solution_trig(pose5, solution, trig);
        gt_kernel_jacobians(trig, solution->q, out);
        for (i = 0; i < 5; ++i) {
            if (fabs(out[pivots[i]]) <= 2.0 * GT_SINGULAR_PIVOT) status = GT_SINGULAR;
        }
        if (fabs(out[GT_JACOBIANS_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) status = GT_SINGULAR;
    }
    if (status != GT_OK) { /* zeroed only on failure: on success every entry is written below */
        if (j5x5 != NULL) gt_zero(j5x5, GT_JACOBIANS_J5X5_SIZE);
        if (j5x6 != NULL) gt_zero(j5x6, GT_JACOBIANS_J5X6_SIZE);
        return status;
    }
    /* Past these checks no entry can overflow: within the input range |Kp - Kb| < 400 m, so a
     * derivative of a constraint is below ~1e4, a 5x6 entry below 1e4 / 2e-6 and a 5x5 one
     * below ~1e30 (so no check of the outputs is needed, which would be a test per entry) */
    for (i = 0; i < GT_JACOBIANS_J5X5_SIZE && j5x5 != NULL; ++i) j5x5[i] = out[GT_JACOBIANS_J5X5 + i];
    for (i = 0; i < GT_JACOBIANS_J5X6_SIZE && j5x6 != NULL; ++i) j5x6[i] = out[GT_JACOBIANS_J5X6 + i];
    return GT_OK;
}

gt_status gt_limit_margins(const double pose5[5], const gt_solution *solution, double margins[GT_LIMIT_COUNT],
                           int *limit)
{
    double trig[9], excess;
    int first;
    gt_set_link(limit, GT_LIMIT_NONE);
    if (margins == NULL) return GT_INVALID_INPUT;
    gt_zero(margins, GT_LIMIT_COUNT);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    first = gt_limits(trig, solution->q, margins, &excess);
    gt_set_link(limit, first);
    return gt_limit_status(first);
}

/* Copy n kernel outputs from out + offset into x (when x is not NULL). */
static void gt_copy_out(double *x, const double *out, int offset, int n)
{
    int i;
    for (i = 0; i < n && x != NULL; ++i) x[i] = out[offset + i];
}

gt_status gt_link_velocities(const double pose5[5], const gt_solution *solution, const double rates5[5],
                             double *beta_dot, double q_dot[5], double platform_joint_velocity[18],
                             double base_joint_velocity[18], double link_angular_velocity[18],
                             double link_length_rate[6])
{
    /* the pivots gt_jacobians checks: q1 A, q2 B, q3 D, q4 C, q5 F */
    static const int pivots[5] = { GT_LINK_VELOCITIES_PIVOT_A, GT_LINK_VELOCITIES_PIVOT_B, GT_LINK_VELOCITIES_PIVOT_D,
                                   GT_LINK_VELOCITIES_PIVOT_C, GT_LINK_VELOCITIES_PIVOT_F };
    double trig[9], out[GT_LINK_VELOCITIES_SIZE];
    int i;
    if (beta_dot != NULL) *beta_dot = 0.0;
    if (q_dot != NULL) gt_zero(q_dot, GT_LINK_VELOCITIES_Q_DOT_SIZE);
    if (platform_joint_velocity != NULL) gt_zero(platform_joint_velocity, GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY_SIZE);
    if (base_joint_velocity != NULL) gt_zero(base_joint_velocity, GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY_SIZE);
    if (link_angular_velocity != NULL) gt_zero(link_angular_velocity, GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY_SIZE);
    if (link_length_rate != NULL) gt_zero(link_length_rate, GT_LINK_VELOCITIES_LINK_LENGTH_RATE_SIZE);
    if (!gt_valid_pose5(pose5) || solution == NULL || !(fabs(solution->beta) <= GT_MAX_ANGLE)
        || !gt_valid_q(solution->q) || !gt_valid_pose5(rates5)) {
        return GT_INVALID_INPUT;
    }
    gt_solution_trig(pose5, solution, trig);
    gt_kernel_link_velocities(trig, solution->q, rates5, out);
    for (i = 0; i < 5; ++i) {
        if (fabs(out[pivots[i]]) <= 2.0 * GT_SINGULAR_PIVOT) return GT_SINGULAR;
    }
    if (fabs(out[GT_LINK_VELOCITIES_ARM3_DETERMINANT]) <= GT_SINGULAR_DETERMINANT) return GT_SINGULAR;
    /* a link of (near) zero length has no direction: its angular velocity is undefined */
    for (i = 0; i < GT_LINK_VELOCITIES_LINK_LENGTH_SQUARED_SIZE; ++i) {
        if (!(out[GT_LINK_VELOCITIES_LINK_LENGTH_SQUARED + i] > GT_SINGULAR_PIVOT * GT_SINGULAR_PIVOT)) return GT_SINGULAR;
    }
    /* bounded past these checks within the input range (as gt_jacobians'); kept as the guarantee */
    if (!gt_all_finite(out, GT_LINK_VELOCITIES_SIZE)) return GT_SINGULAR;
    if (beta_dot != NULL) *beta_dot = out[GT_LINK_VELOCITIES_BETA_DOT];
    gt_copy_out(q_dot, out, GT_LINK_VELOCITIES_Q_DOT, GT_LINK_VELOCITIES_Q_DOT_SIZE);
    gt_copy_out(platform_joint_velocity, out, GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY,
                GT_LINK_VELOCITIES_PLATFORM_JOINT_VELOCITY_SIZE);
    gt_copy_out(base_joint_velocity, out, GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY,
                GT_LINK_VELOCITIES_BASE_JOINT_VELOCITY_SIZE);
    gt_copy_out(link_angular_velocity, out, GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY,
                GT_LINK_VELOCITIES_LINK_ANGULAR_VELOCITY_SIZE);
    gt_copy_out(link_length_rate, out, GT_LINK_VELOCITIES_LINK_LENGTH_RATE, GT_LINK_VELOCITIES_LINK_LENGTH_RATE_SIZE);
    return GT_OK;
}

gt_status gt_constraints(const double pose6[6], const double q[5], double phi[6], double dphi_dpose[36], double dphi_dq[30])
{
    double trig[9], out[GT_CONSTRAINTS_SIZE], out_q[GT_CONSTRAINTS_DQ_SIZE];
    double pose5[5];
    int i;
    if (phi != NULL) gt_zero(phi, GT_CONSTRAINTS_PHI_SIZE);
    if (dphi_dpose != NULL) gt_zero(dphi_dpose, GT_CONSTRAINTS_DPHI_DPOSE_SIZE);
    if (dphi_dq != NULL) gt_zero(dphi_dq, GT_CONSTRAINTS_DQ_DPHI_DQ_SIZE);
    if (!gt_valid_pose6(pose6) || !gt_valid_q(q)) return GT_INVALID_INPUT;
    pose5[0] = pose6[0];
    pose5[1] = pose6[1];
    pose5[2] = pose6[2];
    pose5[3] = pose6[3];
    pose5[4] = pose6[5];
    gt_trig_pose(pose5, pose6[4], trig);
    gt_kernel_constraints(trig, q, out);
    gt_kernel_constraints_dq(trig, q, out_q);
    /* bounded within the input range (|Kp - Kb| < 400 m); this is the guarantee */
    if (!gt_all_finite(out, GT_CONSTRAINTS_SIZE) || !gt_all_finite(out_q, GT_CONSTRAINTS_DQ_SIZE)) {
        return GT_INVALID_INPUT;
    }
    for (i = 0; i < GT_CONSTRAINTS_PHI_SIZE && phi != NULL; ++i) phi[i] = out[GT_CONSTRAINTS_PHI + i];
    for (i = 0; i < GT_CONSTRAINTS_DPHI_DPOSE_SIZE && dphi_dpose != NULL; ++i) {
        dphi_dpose[i] = out[GT_CONSTRAINTS_DPHI_DPOSE + i];
    }
    for (i = 0; i < GT_CONSTRAINTS_DQ_DPHI_DQ_SIZE && dphi_dq != NULL; ++i) dphi_dq[i] = out_q[GT_CONSTRAINTS_DQ_DPHI_DQ + i];
    return GT_OK;
}
