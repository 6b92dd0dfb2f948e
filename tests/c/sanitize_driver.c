/* Exercises every entry point of the generated C over a deterministic grid of poses, edge
 * cases and bad input; built with -fsanitize=address,undefined by tests/test_generated.py.
 * Fails (exit 1) on any NaN or inf in an output, on a regression of the three reproduced
 * defects, or on a row of a batch function (on 1 and 2 threads) that differs from the
 * single-pose function's answer (tests/c/fuzz_kinematics.c searches at random). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gantrytau.h"
#include "gantrytau_batch.h"
#include "gantrytau_path.h"

static int finite_all(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

#define BATCH_N 12

static int same_solution(const gt_solution *a, const gt_solution *b)
{
    return memcmp(&a->beta, &b->beta, sizeof a->beta) == 0 && memcmp(a->q, b->q, sizeof a->q) == 0 && a->mode == b->mode;
}

/* outputs of a batch call start as the same garbage each time: a row it leaves out is seen */
static void scrub(void *p, size_t size) { memset(p, 0xA5, size); }

#define SCRUB(a) scrub(a, sizeof a)

/* Each batch function once on a few poses (reachable, unreachable, NaN) with 1 and 2 threads:
 * every row as the single-pose function gives it, bit for bit. 1 on a difference. */
static int check_batches(void)
{
    static double poses[BATCH_N][5], q[BATCH_N][5], poses6[BATCH_N][6];
    static gt_solution solutions[BATCH_N], all[BATCH_N][GT_MAX_SOLUTIONS], one, one_all[GT_MAX_SOLUTIONS];
    static double j5[BATCH_N][25], j6[BATCH_N][30], fk[BATCH_N][6], phi[BATCH_N][6], dpose[BATCH_N][36], dq[BATCH_N][30];
    double r5[25], r6[30], r_fk[6], r_phi[6], r_dpose[36], r_dq[30], beta = 0.3, last[6];
    const double *guess = NULL;
    gt_status status[BATCH_N], st;
    int link[BATCH_N], count[BATCH_N], iterations[BATCH_N], threads, i, k, l, c, it, bad = 0;
    for (i = 0; i < BATCH_N; ++i) {
        poses[i][0] = 0.6542 + 0.1 * i;
        poses[i][1] = 0.7964;
        poses[i][2] = 1.0886 - 0.02 * i;
        poses[i][3] = 0.02 * i;
        poses[i][4] = -0.01 * i;
    }
    poses[5][1] = NAN;
    poses[8][2] = 5.0; /* unreachable */
    for (threads = 1; threads <= 2; ++threads) {
        SCRUB(solutions), SCRUB(status), SCRUB(link);
        bad |= gt_ik_batch((const double (*)[5])poses, BATCH_N, 2, threads, solutions, status, link) != GT_OK;
        for (i = 0; i < BATCH_N; ++i) {
            st = gt_ik(poses[i], 2, &one, &l);
            bad |= st != status[i] || l != link[i] || !same_solution(&one, &solutions[i]);
        }
        SCRUB(all), SCRUB(count), SCRUB(status), SCRUB(link);
        bad |= gt_ik_all_batch((const double (*)[5])poses, BATCH_N, threads, all, count, status, link) != GT_OK;
        for (i = 0; i < BATCH_N; ++i) {
            st = gt_ik_all(poses[i], one_all, &c, &l);
            bad |= st != status[i] || c != count[i] || l != link[i];
            for (k = 0; k < GT_MAX_SOLUTIONS; ++k) bad |= !same_solution(&one_all[k], &all[i][k]);
        }
        bad |= gt_ik_batch((const double (*)[5])poses, BATCH_N, 2, threads, solutions, status, link) != GT_OK;
        SCRUB(j5), SCRUB(j6), SCRUB(status);
        bad |= gt_jacobians_batch((const double (*)[5])poses, solutions, BATCH_N, threads, j5, j6, status) != GT_OK;
        for (i = 0; i < BATCH_N; ++i) {
            st = gt_jacobians(poses[i], &solutions[i], r5, r6);
            bad |= st != status[i] || memcmp(r5, j5[i], sizeof r5) != 0 || memcmp(r6, j6[i], sizeof r6) != 0;
            bad |= !finite_all(j5[i], 25) || !finite_all(j6[i], 30);
        }
        for (i = 0; i < BATCH_N; ++i) {
            for (k = 0; k < 5; ++k) q[i][k] = solutions[i].q[k] + 0.01 * k;
            for (k = 0; k < 3; ++k) poses6[i][k] = poses[i][k];
            poses6[i][3] = poses[i][3];
            poses6[i][4] = solutions[i].beta;
            poses6[i][5] = poses[i][4];
        }
        SCRUB(phi), SCRUB(dpose), SCRUB(dq), SCRUB(status);
        bad |= gt_constraints_batch((const double (*)[6])poses6, (const double (*)[5])q, BATCH_N, threads, phi,
                                    threads == 1 ? dpose : NULL, dq, status) != GT_OK;
        for (i = 0; i < BATCH_N; ++i) {
            st = gt_constraints(poses6[i], q[i], r_phi, threads == 1 ? r_dpose : NULL, r_dq);
            bad |= st != status[i] || memcmp(r_phi, phi[i], sizeof r_phi) != 0 || memcmp(r_dq, dq[i], sizeof r_dq) != 0;
            bad |= threads == 1 && (memcmp(r_dpose, dpose[i], sizeof r_dpose) != 0 || !finite_all(dpose[i], 36));
            bad |= !finite_all(phi[i], 6) || !finite_all(dq[i], 30);
        }
    }
    /* the tracking ones run in the caller, one pose after the other */
    SCRUB(solutions), SCRUB(status), SCRUB(link);
    bad |= gt_ik_track_batch((const double (*)[5])poses, BATCH_N, 2, beta, solutions, status, link) != GT_OK;
    for (i = 0; i < BATCH_N; ++i) {
        st = gt_ik_track(poses[i], 2, beta, &one, &l);
        bad |= st != status[i] || l != link[i] || !same_solution(&one, &solutions[i]) || !finite_all(solutions[i].q, 5);
        if (st == GT_OK) beta = one.beta;
    }
    for (i = 0; i < BATCH_N; ++i) memcpy(q[i], solutions[i].q, sizeof q[i]);
    SCRUB(fk), SCRUB(iterations), SCRUB(status);
    bad |= gt_fk_track_batch((const double (*)[5])q, BATCH_N, NULL, fk, iterations, status) != GT_OK;
    for (i = 0; i < BATCH_N; ++i) {
        st = gt_fk(q[i], guess, r_fk, &it);
        bad |= st != status[i] || it != iterations[i] || memcmp(r_fk, fk[i], sizeof r_fk) != 0 || !finite_all(fk[i], 6);
        if (st == GT_OK) {
            memcpy(last, r_fk, sizeof last);
            guess = last;
        }
    }
    /* refusals */
    bad |= gt_ik_batch((const double (*)[5])poses, -1, 0, 1, solutions, status, link) != GT_INVALID_INPUT;
    bad |= gt_ik_batch((const double (*)[5])poses, BATCH_N, 0, -1, solutions, status, link) != GT_INVALID_INPUT;
    bad |= gt_ik_all_batch((const double (*)[5])poses, BATCH_N, -2, all, count, status, link) != GT_INVALID_INPUT;
    bad |= gt_jacobians_batch((const double (*)[5])poses, solutions, BATCH_N, -1, j5, j6, status) != GT_INVALID_INPUT;
    bad |= gt_constraints_batch((const double (*)[6])poses6, NULL, BATCH_N, 2, phi, NULL, NULL, status) != GT_INVALID_INPUT;
    bad |= gt_constraints_batch((const double (*)[6])poses6, (const double (*)[5])q, BATCH_N, -1, phi, NULL, NULL, status)
           != GT_INVALID_INPUT;
    bad |= gt_fk_track_batch(NULL, 0, NULL, NULL, NULL, NULL) != GT_OK;
    return bad;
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
    if (check_batches()) {
        printf("a batch function's row differs from the single-pose function's (or a bad argument was not refused)\n");
        return 1;
    }
    printf("batch rows equal the single-pose results on 1 and 2 threads\n");
    return bad ? 1 : 0;
}
