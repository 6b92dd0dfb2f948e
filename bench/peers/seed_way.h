/*
 * The seed's way of the full IK (Hernandez 2011, section 2.2.3) once its nine coefficients and
 * P(W)'s real roots are found, shared by its two forms (seed.c, seed_gsl.c):
 *   3. the real roots (imaginary part within 1e-7 relative) as beta = 2 atan(W), not polished;
 *   4. q3 by eq. 2.41 and q1, q2, q4, q5 by eq. 2.47-2.51, with this project's arm-3 and
 *      actuator kernels, and gt_ik's branch rules.
 * Each form passes its own coefficients (step 1) and root finder (step 2) as constants, so gcc
 * specialises these static functions to each (no call through a pointer is left in the loop).
 */
#ifndef BENCH_SEED_WAY_H
#define BENCH_SEED_WAY_H

#include <math.h>

#include "gantrytau.h"
#include "gantrytau_kernels.h"

#define SEED_DEGREE 8
#define SEED_REAL_ROOT 1e-7
#define SEED_HALF_PI 1.57079632679489661923

/* c0..c8 of P(W) from the kernels' pose input (X, Y, Z, ca, sa, cg, sg, ...) */
typedef void (*seed_coefficients_fn)(const double pose[9], double c[SEED_DEGREE + 1]);
/* the real roots of c0 + c1 W + ... + c8 W^8 into w; their count (-1 when the solver failed) */
typedef int (*seed_real_roots_fn)(const double c[SEED_DEGREE + 1], double w[SEED_DEGREE]);

typedef struct {
    double beta, cb, sb, q3;
    int side; /* 0 right-hand, 1 left-hand (q3 above x of Dp - Db) */
} seed_root;

static void seed_trig(const double pose5[5], double trig[9])
{
    trig[GT_POSE_X] = pose5[0];
    trig[GT_POSE_Y] = pose5[1];
    trig[GT_POSE_Z] = pose5[2];
    trig[GT_POSE_CA] = cos(pose5[3]);
    trig[GT_POSE_SA] = sin(pose5[3]);
    trig[GT_POSE_CG] = cos(pose5[4]);
    trig[GT_POSE_SG] = sin(pose5[4]);
}

/* Every real root with q3 by eq. 2.41, sorted by beta (as gt_ik_all sorts). */
static int seed_roots(double trig[9], seed_root roots[SEED_DEGREE], seed_coefficients_fn coefficients,
                      seed_real_roots_fn real_roots)
{
    double c[SEED_DEGREE + 1], w[SEED_DEGREE], arm3[GT_ARM3_COEFFICIENTS_SIZE], k3[GT_ARM3_EQUATIONS_SIZE];
    int n, i, j;
    coefficients(trig, c);
    n = real_roots(c, w);
    if (n <= 0) return 0;
    gt_kernel_arm3_coefficients(trig, arm3);
    for (i = 0; i < n; ++i) {
        seed_root r;
        r.beta = 2.0 * atan(w[i]);
        r.cb = (1.0 - w[i] * w[i]) / (1.0 + w[i] * w[i]);
        r.sb = 2.0 * w[i] / (1.0 + w[i] * w[i]);
        trig[GT_POSE_CB] = r.cb;
        trig[GT_POSE_SB] = r.sb;
        gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k3);
        /* s' = q3 - X, then q3: the default (ideal) geometry's kernels, whose arm-3 kernels see
         * the TCP and q3 only as s' = q3 + o3 - TCP.d3, which is q3 - X there */
        r.q3 = (k3[GT_ARM3_EQUATIONS_PHI_D] - k3[GT_ARM3_EQUATIONS_PHI_E])
             / (2.0 * (k3[GT_ARM3_EQUATIONS_X_D] - k3[GT_ARM3_EQUATIONS_X_E]));
        r.side = r.q3 > k3[GT_ARM3_EQUATIONS_X_D];
        r.q3 += trig[GT_POSE_X];
        for (j = i - 1; j >= 0 && roots[j].beta > r.beta; --j) roots[j + 1] = roots[j];
        roots[j + 1] = r;
    }
    return n;
}

/* q1, q2, q4, q5 of a root on the carts of mode; 0 where link A or B cannot reach. */
static int seed_solution(double trig[9], const seed_root *root, int mode, gt_solution *solution)
{
    double out[GT_ACTUATORS_SIZE];
    const double signs[2] = { (mode & 4) ? 1.0 : -1.0, (mode & 2) ? 1.0 : -1.0 };
    trig[GT_POSE_CB] = root->cb;
    trig[GT_POSE_SB] = root->sb;
    gt_kernel_actuators(trig, signs, &root->q3, out);
    if (out[GT_ACTUATORS_RADICAND_A] < 0.0 || out[GT_ACTUATORS_RADICAND_B] < 0.0) return 0;
    solution->beta = root->beta;
    solution->q[0] = out[GT_ACTUATORS_Q1];
    solution->q[1] = out[GT_ACTUATORS_Q2];
    solution->q[2] = root->q3;
    solution->q[3] = out[GT_ACTUATORS_Q4];
    solution->q[4] = out[GT_ACTUATORS_Q5];
    solution->mode = mode;
    return 1;
}

/* Principal branch, as gt_ik: the smallest |beta| below pi/2 on the mode's arm-3 side. */
static int seed_way_ik(const double pose5[5], int mode, gt_solution *solution, seed_coefficients_fn coefficients,
                       seed_real_roots_fn real_roots)
{
    double trig[9];
    seed_root roots[SEED_DEGREE];
    int n, i, best = -1;
    seed_trig(pose5, trig);
    n = seed_roots(trig, roots, coefficients, real_roots);
    for (i = 0; i < n; ++i) {
        if (roots[i].side != (mode & 1) || fabs(roots[i].beta) >= SEED_HALF_PI) continue;
        if (best < 0 || fabs(roots[i].beta) < fabs(roots[best].beta)) best = i;
    }
    return best >= 0 && seed_solution(trig, &roots[best], mode, solution);
}

/* Every solution, as gt_ik_all: each real root with both choices of carts 1 and 2. */
static int seed_way_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count,
                           seed_coefficients_fn coefficients, seed_real_roots_fn real_roots)
{
    double trig[9];
    seed_root roots[SEED_DEGREE];
    int n, i, carts;
    seed_trig(pose5, trig);
    n = seed_roots(trig, roots, coefficients, real_roots);
    *count = 0;
    for (i = 0; i < n; ++i) {
        for (carts = 0; carts < 4; ++carts) {
            const int mode = carts * 2 + roots[i].side;
            if (seed_solution(trig, &roots[i], mode, &solutions[*count])) ++*count;
        }
    }
    return *count > 0;
}

#endif
