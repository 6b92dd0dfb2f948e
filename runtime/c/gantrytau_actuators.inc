/*
 * The actuators at a polished arm-3 root: q1..q5 for a mode from the actuator kernel, and the
 * gt_solution that holds them.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h.
 */

static int gt_arm3_side(const gt_arm3_root *root) { return root->q3 > root->x_d ? 1 : 0; }

/* The actuator kernel at a polished root for cart signs (sign1, sign2). Out of line, and the
 * kernel's one call site, so that the kernel is inlined here and only here: called from three
 * places, gcc leaves the kernel itself out of line, and its outputs then go through memory on
 * tracking's path. */
GT_NOINLINE static void gt_actuators_at(const double pose_trig[9], const gt_arm3_root *root, double sign1, double sign2,
                            double out[GT_ACTUATORS_SIZE])
{
    double trig[9], signs[2];
    gt_trig_with_beta(pose_trig, root->cb, root->sb, trig);
    signs[0] = sign1;
    signs[1] = sign2;
    gt_kernel_actuators(trig, signs, &root->q3, out);
}

/* q1..q5 for a polished root and cart choices (mode) from the actuator kernel's outputs: q1 from
 * out1 (computed with the mode's sign1), q2 and q4 from out2 (with its sign2; each output depends
 * on its own sign alone, and q5 and the radicands on neither); 0 or the unreachable link. */
static int gt_solution_from(const double pose_trig[9], const gt_arm3_root *root, int mode, const double *out1,
                            const double *out2, gt_solution *solution, int *link)
{
    const double q[5] = { out1[GT_ACTUATORS_Q1], out2[GT_ACTUATORS_Q2], root->q3, out2[GT_ACTUATORS_Q4],
                          out2[GT_ACTUATORS_Q5] };
    if (out2[GT_ACTUATORS_RADICAND_A] < 0.0) {
        *link = GT_LINK_A;
        return 0;
    }
    if (out2[GT_ACTUATORS_RADICAND_B] < 0.0) {
        *link = GT_LINK_B;
        return 0;
    }
    /* every output within the input range (GT_MAX_LENGTH), so it can be passed back in: a cart
     * or a telescopic length beyond it is that link's failure (this is the finiteness check
     * too; within the range of the pose none can overflow) */
    {
        static const int index[4] = { 0, 1, 3, 4 }; /* q1, q2, q4, q5 */
        static const int links[4] = { GT_LINK_A, GT_LINK_B, GT_LINK_C, GT_LINK_F };
        int i;
        for (i = 0; i < 4; ++i) {
            if (!(fabs(q[index[i]]) <= GT_MAX_LENGTH)) {
                *link = links[i];
                return 0;
            }
        }
    }
    solution->beta = root->beta;
    solution->q[0] = q[0];
    solution->q[1] = q[1];
    solution->q[2] = q[2];
    solution->q[3] = q[3];
    solution->q[4] = q[4];
    solution->mode = mode;
    solution->limit = GT_LIMIT_NONE;
    solution->excess = 0.0;
    solution->trig[0] = pose_trig[GT_POSE_CA];
    solution->trig[1] = pose_trig[GT_POSE_SA];
    solution->trig[2] = pose_trig[GT_POSE_CG];
    solution->trig[3] = pose_trig[GT_POSE_SG];
    solution->trig[4] = root->cb;
    solution->trig[5] = root->sb; /* the angles they belong to: gt_keep_angles, once solved */
    return 1;
}

/* q1..q5 for a polished root and cart choices; 0 or the unreachable link. */
static int gt_fill_solution(const double pose_trig[9], const gt_arm3_root *root, int mode, gt_solution *solution,
                            int *link)
{
    double out[GT_ACTUATORS_SIZE];
    gt_actuators_at(pose_trig, root, (mode & 4) ? 1.0 : -1.0, (mode & 2) ? 1.0 : -1.0, out);
    return gt_solution_from(pose_trig, root, mode, out, out, solution, link);
}

/* All zero but for the limit: none. Field by field, stores of constants, rather than a copy of
 * a cleared constant, which would load the whole struct from memory each time. */
static void gt_clear_solution(gt_solution *solution)
{
    solution->beta = 0.0;
    gt_zero(solution->q, 5);
    solution->mode = 0;
    solution->limit = GT_LIMIT_NONE;
    solution->excess = 0.0;
    gt_zero(solution->trig, 6);
    gt_zero(solution->trig_angles, 3);
}

/* Clears solutions[n..GT_MAX_SOLUTIONS - 1], those gt_ik_all did not fill: one memset for them
 * all, not a call per solution (most of the 32 are unfilled on every gt_ik_all). */
static void gt_clear_solutions_from(gt_solution solutions[GT_MAX_SOLUTIONS], int n)
{
    int i;
    if (n >= GT_MAX_SOLUTIONS) return;
    memset(&solutions[n], 0, (size_t)(GT_MAX_SOLUTIONS - n) * sizeof solutions[0]);
    for (i = n; i < GT_MAX_SOLUTIONS; ++i) solutions[i].limit = GT_LIMIT_NONE;
}

/* The pose's alpha and gamma and the solution's beta, as the angles of a solved solution's trig. */
static void gt_keep_angles(const double pose5[5], gt_solution *solution)
{
    solution->trig_angles[0] = pose5[3];
    solution->trig_angles[1] = pose5[4];
    solution->trig_angles[2] = solution->beta;
}

/* trig for a pose and a solution: the cosines and sines the IK kept when they are those of
 * this pose's alpha and gamma and of this beta (the same values exactly, and unit pairs: a
 * zeroed solution's are not), else computed. Saves three sines and cosines, which would
 * otherwise be a large part of gt_jacobians. */
static void gt_solution_trig(const double pose5[5], const gt_solution *solution, double trig[9])
{
    const double *kept = solution->trig;
    const double unit_a = kept[0] * kept[0] + kept[1] * kept[1], unit_g = kept[2] * kept[2] + kept[3] * kept[3];
    const double unit_b = kept[4] * kept[4] + kept[5] * kept[5];
    if (solution->trig_angles[0] == pose5[3] && solution->trig_angles[1] == pose5[4]
        && solution->trig_angles[2] == solution->beta && fabs(unit_a - 1.0) <= 1e-12 && fabs(unit_g - 1.0) <= 1e-12
        && fabs(unit_b - 1.0) <= 1e-12) {
        gt_put_trig(pose5, kept, trig);
    } else {
        gt_trig_pose(pose5, solution->beta, trig);
    }
}

static void gt_set_link(int *link, int value)
{
    if (link != NULL) *link = value;
}
