/*
 * The IK's public functions, gt_beta_roots, gt_ik_all, gt_ik and gt_ik_track, and the choice of
 * a branch among the polished roots.
 *
 * A part of gantrytau.c, included there (not compiled alone): it uses gantrytau_internal.h and the
 * parts on arm 3, the limits and the actuators.
 */

gt_status gt_beta_roots(const double pose5[5], double beta[GT_MAX_BETA_ROOTS], double q3[GT_MAX_BETA_ROOTS], int *count)
{
    double trig[9];
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n, i;
    if (beta == NULL || q3 == NULL || count == NULL) return GT_INVALID_INPUT;
    *count = 0;
    gt_zero(beta, GT_MAX_BETA_ROOTS);
    gt_zero(q3, GT_MAX_BETA_ROOTS);
    if (!gt_valid_pose5(pose5)) return GT_INVALID_INPUT;
    gt_trig_pose(pose5, 0.0, trig);
    n = gt_arm3_roots(trig, roots);
    for (i = 0; i < n; ++i) {
        beta[i] = roots[i].beta;
        q3[i] = roots[i].q3;
    }
    *count = n;
    return n > 0 ? GT_OK : GT_UNREACHABLE;
}

gt_status gt_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count, int *link)
{
    double trig[9];
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n_roots, i, k, cart1, cart2, n = 0, failed_link = GT_LINK_NONE;
    gt_set_link(link, GT_LINK_NONE);
    if (solutions == NULL || count == NULL) return GT_INVALID_INPUT;
    *count = 0;
    /* each filled solution is written whole; the rest are cleared once, at the end */
    if (!gt_valid_pose5(pose5)) {
        gt_clear_solutions_from(solutions, 0);
        return GT_INVALID_INPUT;
    }
    gt_trig_pose(pose5, 0.0, trig);
    n_roots = gt_arm3_roots(trig, roots);
    if (n_roots == 0) {
        gt_clear_solutions_from(solutions, 0);
        gt_set_link(link, GT_LINK_ARM3);
        return GT_UNREACHABLE;
    }
    for (i = 0; i < n_roots; ++i) {
        const int side = gt_arm3_side(&roots[i]);
        double out[2][GT_ACTUATORS_SIZE]; /* the kernel with both signs -1, and both +1: every mode's */
        const int first = n; /* this root's first solution (roots differ in beta by GT_ROOT_MERGE) */
        for (k = 0; k < 2; ++k) gt_actuators_at(trig, &roots[i], k ? 1.0 : -1.0, k ? 1.0 : -1.0, out[k]);
        for (cart1 = 0; cart1 < 2; ++cart1) {
            for (cart2 = 0; cart2 < 2; ++cart2) {
                const int mode = cart1 * 4 + cart2 * 2 + side;
                int bad_link = GT_LINK_NONE;
                if (gt_solution_from(trig, &roots[i], mode, out[cart1], out[cart2], &solutions[n], &bad_link)) {
                    /* a radicand of exactly zero gives one solution, not two */
                    int j, duplicate = 0;
                    for (j = first; j < n; ++j) {
                        if (solutions[j].beta == solutions[n].beta && solutions[j].q[0] == solutions[n].q[0]
                            && solutions[j].q[1] == solutions[n].q[1]) duplicate = 1;
                    }
                    if (duplicate) {
                        gt_clear_solution(&solutions[n]);
                    } else {
                        (void)gt_mark_limits(trig, roots[i].cb, roots[i].sb, &solutions[n]);
                        ++n;
                    }
                } else if (failed_link == GT_LINK_NONE) {
                    failed_link = bad_link;
                }
            }
        }
    }
    *count = n;
    gt_clear_solutions_from(solutions, n);
    if (n == 0) {
        gt_set_link(link, failed_link);
        return GT_UNREACHABLE;
    }
    for (i = 0; i < n; ++i) gt_keep_angles(pose5, &solutions[i]);
    /* GT_OK when a solution keeps every limit, else the first solution's verdict */
    for (i = 0; i < n; ++i) {
        if (solutions[i].limit < 0) return GT_OK;
    }
    return gt_limit_status(solutions[0].limit);
}

static gt_status gt_finish(const double trig[9], const gt_arm3_root *root, int mode, gt_solution *solution, int *link)
{
    int bad_link = GT_LINK_NONE;
    gt_status status;
    if (!gt_fill_solution(trig, root, mode, solution, &bad_link)) {
        gt_clear_solution(solution);
        gt_set_link(link, bad_link);
        return GT_UNREACHABLE;
    }
    status = gt_mark_limits(trig, root->cb, root->sb, solution);
    if (status != GT_OK) { /* refused as any failure is (zeroed), but saying which limit and by how much */
        const int limit = solution->limit;
        const double excess = solution->excess;
        gt_clear_solution(solution);
        solution->limit = limit;
        solution->excess = excess;
    }
    return status;
}

/* The principal solution of a mode is defined so that it exists whenever the mode has a usable
 * solution with |beta| < pi/2, and so that rounding cannot decide it. Its candidates are the
 * polished roots on the mode's arm-3 side with |beta| < pi/2. A complete one (carts A and B
 * reach) inside the limits is taken before any outside them, and one outside them before none;
 * among equals, the smallest |beta|. Two roots whose |beta| differ by less than
 * GT_PRINCIPAL_TIE_BETA are a tie, taken by the sign of beta, + first (the default machine's
 * home beta is +0.63): where the D/E equation is even in beta (alpha = gamma = 0 of the default
 * geometry) the roots come in +-beta pairs, and a pose 1e-12 away must not flip the choice. */
static int gt_preferred(const gt_arm3_root *a, const gt_arm3_root *b)
{
    const double size_a = fabs(a->beta), size_b = fabs(b->beta);
    if (fabs(size_a - size_b) < GT_PRINCIPAL_TIE_BETA) return a->beta > b->beta;
    return size_a < size_b;
}

/* The choice among candidates, offered in any order: the best that finishes inside the limits,
 * else the best complete one's refusal (which limit, by how much), else the best one's failure. */
typedef struct {
    int have_ok, have_refused, have_failed;
    gt_arm3_root ok, refused, failed;
    gt_solution refused_solution;
    gt_status refused_status;
    int failed_link;
} gt_principal_choice;

static void gt_offer(const double trig[9], const gt_arm3_root *root, int mode, gt_principal_choice *choice,
                     gt_solution *solution)
{
    gt_solution attempt;
    int link = GT_LINK_NONE;
    gt_status status;
    if (choice->have_ok && !gt_preferred(root, &choice->ok)) return;
    memset(&attempt, 0, sizeof attempt); /* its padding too: a solution is copied whole */
    status = gt_finish(trig, root, mode, &attempt, &link);
    if (status == GT_OK) {
        choice->have_ok = 1;
        choice->ok = *root;
        *solution = attempt;
    } else if (status != GT_UNREACHABLE) {
        if (!choice->have_refused || gt_preferred(root, &choice->refused)) {
            choice->have_refused = 1;
            choice->refused = *root;
            choice->refused_solution = attempt;
            choice->refused_status = status;
        }
    } else if (!choice->have_failed || gt_preferred(root, &choice->failed)) {
        choice->have_failed = 1;
        choice->failed = *root;
        choice->failed_link = link;
    }
}

static gt_status gt_chosen(const gt_principal_choice *choice, gt_solution *solution, int *link)
{
    if (choice->have_ok) return GT_OK;
    if (choice->have_refused) {
        *solution = choice->refused_solution;
        return choice->refused_status;
    }
    gt_clear_solution(solution);
    gt_set_link(link, choice->failed_link);
    return GT_UNREACHABLE;
}

static int gt_principal_candidate(const gt_arm3_root *root, int mode)
{
    return gt_arm3_side(root) == (mode & 1) && fabs(root->beta) < 0.5 * GT_PI;
}

/* Branch selection among every polished root: the principal solution (above) when beta_previous
 * is NaN, else the root nearest beta_previous. */
static gt_status gt_select(const double trig[9], int mode, double beta_previous, gt_solution *solution, int *link)
{
    gt_arm3_root roots[GT_MAX_BETA_ROOTS];
    int n_roots, i, best = -1;
    double best_distance = 0.0;
    n_roots = gt_arm3_roots(trig, roots);
    if (n_roots == 0) {
        gt_set_link(link, GT_LINK_ARM3);
        return GT_UNREACHABLE;
    }
    if (isnan(beta_previous)) {
        gt_principal_choice choice;
        int offered = 0;
        memset(&choice, 0, sizeof choice);
        for (i = 0; i < n_roots; ++i) {
            if (!gt_principal_candidate(&roots[i], mode)) continue;
            gt_offer(trig, &roots[i], mode, &choice, solution);
            offered = 1;
        }
        if (!offered) return GT_NO_SOLUTION_FOR_MODE;
        return gt_chosen(&choice, solution, link);
    }
    for (i = 0; i < n_roots; ++i) {
        double distance;
        if (gt_arm3_side(&roots[i]) != (mode & 1)) continue;
        distance = fabs(gt_wrap_angle(roots[i].beta - beta_previous));
        if (best < 0 || distance < best_distance) {
            best = i;
            best_distance = distance;
        }
    }
    if (best < 0) return GT_NO_SOLUTION_FOR_MODE;
    return gt_finish(trig, &roots[best], mode, solution, link);
}

/* The principal solution from the roots of the deflated polynomial itself (|beta| < pi/2 is
 * |W| < 1), polished nearest W = 0 first. |W| grows with |beta|, so once a candidate finishes
 * inside the limits, only a root within GT_PRINCIPAL_TIE of it in |W| can still be preferred, and
 * the rest are never polished: the usual pose costs one root. When there is no candidate, the
 * full search says why (unreachable or no solution for the mode). */
static gt_status gt_principal(const double pose_trig[9], int mode, gt_solution *solution, int *link)
{
    double deflated[9], w[8], arm3[GT_ARM3_COEFFICIENTS_SIZE];
    gt_principal_choice choice;
    int order[8], count, i, j, offered = 0;
    double ok_w = 0.0;
    count = gt_deflated_w_poly(pose_trig, deflated) ? gt_unit_interval_roots(deflated, 6, w) : 0;
    if (count > 0) gt_kernel_arm3_coefficients(pose_trig, arm3);
    for (i = 0; i < count; ++i) { /* by |w|, the ascending order kept among equals */
        for (j = i - 1; j >= 0 && fabs(w[order[j]]) > fabs(w[i]); --j) order[j + 1] = order[j];
        order[j + 1] = i;
    }
    memset(&choice, 0, sizeof choice);
    for (i = 0; i < count; ++i) {
        gt_arm3_root root;
        const double w_i = w[order[i]];
        const int had_ok = choice.have_ok;
        if (choice.have_ok && fabs(w_i) > ok_w + GT_PRINCIPAL_TIE) break;
        if (!gt_polish_w_root(pose_trig, arm3, w_i, 0, &root) || !gt_principal_candidate(&root, mode)) continue;
        gt_offer(pose_trig, &root, mode, &choice, solution);
        offered = 1;
        if (choice.have_ok && !had_ok) ok_w = fabs(w_i);
    }
    if (offered) return gt_chosen(&choice, solution, link);
    return gt_select(pose_trig, mode, NAN, solution, link);
}

gt_status gt_ik(const double pose5[5], int mode, gt_solution *solution, int *link)
{
    double trig[9];
    gt_status status;
    gt_set_link(link, GT_LINK_NONE);
    if (solution == NULL) return GT_INVALID_INPUT;
    gt_clear_solution(solution);
    if (!gt_valid_pose5(pose5) || mode < 0 || mode > 7) return GT_INVALID_INPUT;
    gt_trig_pose(pose5, 0.0, trig);
    status = gt_principal(trig, mode, solution, link);
    if (status == GT_OK) gt_keep_angles(pose5, solution);
    return status;
}

gt_status gt_ik_track(const double pose5[5], int mode, double beta_previous, gt_solution *solution, int *link)
{
    double trig[9], arm3[GT_ARM3_COEFFICIENTS_SIZE], k3[GT_ARM3_EQUATIONS_SIZE];
    gt_arm3_root root;
    gt_status status;
    const int side = (mode & 1) ? 1 : -1;
    gt_set_link(link, GT_LINK_NONE);
    if (solution == NULL) return GT_INVALID_INPUT;
    gt_clear_solution(solution);
    if (!gt_valid_pose5(pose5) || !isfinite(beta_previous) || mode < 0 || mode > 7) return GT_INVALID_INPUT;
    /* Newton starts from the angle itself, in (-pi, pi]: far from 0 (say 1e30) a few steps
     * would vanish in its rounding, and beta would no longer be the angle of the cosine and
     * sine the solution was computed with */
    beta_previous = gt_wrap_angle(beta_previous);
    gt_trig_pose(pose5, beta_previous, trig);
    root.beta = beta_previous;
    gt_kernel_arm3_coefficients(trig, arm3);
    gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k3);
    if (gt_q3_estimate(k3, side, &root.q3) && gt_polish_arm3(arm3, trig, k3, &root) && gt_arm3_side(&root) == (mode & 1)
        && fabs(gt_wrap_angle(root.beta - beta_previous)) <= GT_TRACK_MAX_JUMP) {
        status = gt_finish(trig, &root, mode, solution, link);
    } else {
        status = gt_select(trig, mode, beta_previous, solution, link);
    }
    if (status == GT_OK) gt_keep_angles(pose5, solution);
    return status;
}
