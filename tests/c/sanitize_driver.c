/* Exercises every entry point of the generated C over a deterministic grid of poses, edge
 * cases and bad input; built with -fsanitize=address,undefined by tests/test_generated.py.
 * Fails (exit 1) on any NaN or inf in an output, or on a regression of the three reproduced
 * defects (tests/c/fuzz_kinematics.c searches at random). */
#include <math.h>
#include <stdio.h>

#include "gantrytau.h"
#include "gantrytau_path.h"

static int finite_all(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

int main(void)
{
    int bad = 0, ix, iy, iz, ia, count, link, it, i;
    const double specials[4] = { NAN, INFINITY, -INFINITY, 1e308 };
    for (ix = 0; ix < 6; ++ix)
        for (iy = 0; iy < 5; ++iy)
            for (iz = 0; iz < 5; ++iz)
                for (ia = 0; ia < 3; ++ia) {
                    const double pose[5] = { -0.5 + 0.5 * ix, 0.2 + 0.3 * iy, 0.3 + 0.3 * iz, -0.4 + 0.4 * ia,
                                             0.3 - 0.3 * ia };
                    gt_solution all[GT_MAX_SOLUTIONS], one;
                    double beta[GT_MAX_BETA_ROOTS], q3[GT_MAX_BETA_ROOTS], j5[25], j6[30], pose6[6];
                    double phi[6], dpose[36], dq[30];
                    gt_ik_all(pose, all, &count, &link);
                    for (i = 0; i < GT_MAX_SOLUTIONS; ++i) bad |= !finite_all(all[i].q, 5) || !isfinite(all[i].beta);
                    gt_beta_roots(pose, beta, q3, &count);
                    bad |= !finite_all(beta, GT_MAX_BETA_ROOTS) || !finite_all(q3, GT_MAX_BETA_ROOTS);
                    gt_ik(pose, ix % 8, &one, &link);
                    bad |= !finite_all(one.q, 5);
                    gt_jacobians(pose, &one, j5, j6);
                    bad |= !finite_all(j5, 25) || !finite_all(j6, 30);
                    gt_ik_track(pose, ix % 8, 0.3 * iy - 3.0, &one, &link);
                    bad |= !finite_all(one.q, 5);
                    gt_fk(one.q, NULL, pose6, &it);
                    bad |= !finite_all(pose6, 6);
                    {
                        const double p6[6] = { pose[0], pose[1], pose[2], pose[3], 0.5, pose[4] };
                        gt_constraints(p6, one.q, phi, dpose, dq);
                        bad |= !finite_all(phi, 6) || !finite_all(dpose, 36) || !finite_all(dq, 30);
                    }
                }
    for (i = 0; i < 4; ++i) {
        const double pose[5] = { 0.6, specials[i], 1.0, 0.0, 0.0 };
        const double q[5] = { specials[i], 0.0, 0.0, 1.0, 1.0 };
        gt_solution one;
        double pose6[6];
        gt_ik(pose, 0, &one, &link);
        bad |= !finite_all(one.q, 5);
        gt_fk(q, NULL, pose6, &it);
        bad |= !finite_all(pose6, 6);
        bad |= gt_ik_track(pose, 0, specials[i], &one, &link) == GT_OK && i < 3;
    }
    {
        /* the planner: the seed's SHORT PATH in both modes, sampled past both ends */
        static const double moves[10][7] = {
            { 0.6542, 0.7964, 1.0886, 0, 0, 0, 0 }, { 1.6542, 0.7964, 1.0886, 0, 0, 50, 60 },
            { 1.6542, 0.7964, 0.7386, 0.2, 0, 50, 60 }, { 1.2542, 0.7964, 0.7386, 0.2, 0.2, 50, 60 },
            { 1.2542, 0.7964, 1.0886, 0, 0.2, 50, 60 }, { 1.6542, 0.7964, 1.0886, 0, 0, 50, 60 },
            { 1.6542, 0.7964, 0.7386, 0.2, 0, 50, 60 }, { 1.2542, 0.7964, 0.7386, 0.2, 0.2, 50, 60 },
            { 1.2542, 0.7964, 1.0886, 0, 0.2, 50, 60 }, { 0.6042, 0.7964, 1.0886, 0, 0, 50, 0 }
        };
        static gt_path path;
        gt_path_options options = { 0.5, 1.0, 0.5, 0, 0.01 };
        int mode_index, move;
        for (mode_index = 0; mode_index < 2; ++mode_index) {
            double t;
            options.seed_compatible = mode_index;
            bad |= gt_path_plan(moves, 10, 3, &options, &path) != GT_INVALID_INPUT; /* loops need move 0's vel */
            bad |= gt_path_plan(moves, 10, 1, &options, &path) != GT_OK;
            for (t = -1.0; t < path.total_time + 1.0; t += 0.0137) {
                double p[5], v[5], a[5];
                gt_path_evaluate(&path, t, p, v, a, &move);
                bad |= !finite_all(p, 5) || !finite_all(v, 5) || !finite_all(a, 5);
            }
        }
        options.max_accel = NAN;
        bad |= gt_path_plan(moves, 10, 1, &options, &path) != GT_INVALID_INPUT;
        options.max_accel = 0.5;
        bad |= gt_path_plan(moves, 10, 100, &options, &path) != GT_TOO_MANY_POINTS;
        bad |= gt_path_evaluate(&path, NAN, NULL, NULL, NULL, NULL) != GT_INVALID_INPUT;
    }
    {
        /* the three reproduced defects: tracking from beta = 1e30 gave the beta of one root with
         * the q of another; constraints at X = 1e200 and Jacobians at X = -1e213 gave ok with
         * inf and NaN; a move to X = 1e300 was planned with total_time NaN */
        static const double home[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
        static const double far_moves[2][7] = { { 0.6542, 0.7964, 1.0886, 0, 0, 0, 0 },
                                                { 1e300, 0.7964, 1.0886, 0, 0, 50, 0 } };
        const double far6[6] = { 1e200, 0.8, 1.0, 0.0, 0.6, 0.0 }, q_far[5] = { 0.0, 0.0, 0.0, 1.09, 1.25 };
        const double far5[5] = { -1e213, 0.7964, 1.0886, 0.0, 0.0 };
        gt_path_options options = { 0.5, 1.0, 0.5, 0, 0.01 };
        static gt_path path;
        gt_solution one;
        double phi[6], j5[25], p5[5];
        int k;
        bad |= gt_ik_track(home, 0, 1e30, &one, &link) != GT_OK;
        {
            const double pose6[6] = { home[0], home[1], home[2], home[3], one.beta, home[4] };
            bad |= gt_constraints(pose6, one.q, phi, NULL, NULL) != GT_OK;
            for (k = 0; k < 6; ++k) bad |= !(fabs(phi[k]) <= 1e-9);
        }
        bad |= gt_constraints(far6, q_far, phi, NULL, NULL) != GT_INVALID_INPUT || !finite_all(phi, 6);
        bad |= gt_ik(home, 0, &one, &link) != GT_OK;
        bad |= gt_jacobians(far5, &one, j5, NULL) != GT_INVALID_INPUT || !finite_all(j5, 25);
        bad |= gt_path_plan(far_moves, 2, 1, &options, &path) != GT_INVALID_INPUT;
        bad |= gt_path_evaluate(&path, 1.0, p5, NULL, NULL, NULL) != GT_INVALID_INPUT || !finite_all(p5, 5);
    }
    printf(bad ? "non-finite output\n" : "all outputs finite\n");
    return bad ? 1 : 0;
}
