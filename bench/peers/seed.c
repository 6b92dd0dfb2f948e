/*
 * The seed's way of the full IK (Hernandez 2011, section 2.2.3), for bench/peers.py:
 *   1. the nine coefficients of P(W), W = tan(beta/2), from their expansion into monomials of
 *      the pose, as the seed's Maple had them (Appendix A): SymPy's expand of this project's
 *      derivation, printed by SymPy's C printer without CSE (integer powers written as
 *      products, so that no pow() call is left to gcc) into seed_coefficients.h;
 *   2. all eight roots as the eigenvalues of P's companion matrix (LAPACK dhseqr from the
 *      scipy-openblas32 wheel; the matrix is upper Hessenberg already, so dgeev's reduction is
 *      not needed); no deflation by (1 + W^2): the seed's "eight solutions" include W = +-i;
 *   3. the real eigenvalues (imaginary part within 1e-7 relative) as beta = 2 atan(W), not
 *      polished;
 *   4. q3 by eq. 2.41 and q1, q2, q4, q5 by eq. 2.47-2.51, with this project's arm-3 and
 *      actuator kernels, and gt_ik's branch rules.
 * So the peer differs from gt_ik in steps 1-3: how the coefficients are evaluated and how the
 * roots are found.
 */
#include <math.h>

#include "gantrytau.h"
#include "gantrytau_kernels.h"
#include "peers.h"
#include "seed_coefficients.h"

/* the wheel prefixes every symbol (scipy_dhseqr_); its header does not */
#define LAPACK_GLOBAL(lcname, UCNAME) scipy_##lcname##_
#include "lapack.h"

#define DEGREE 8
#define REAL_ROOT 1e-7
#define HALF_PI 1.57079632679489661923

typedef struct {
    double beta, cb, sb, q3;
    int side; /* 0 right-hand, 1 left-hand (q3 above x of Dp - Db) */
} seed_root;

void seed_coefficients(const double pose[9], double c[9]) { seed_w_coefficients(pose, c); }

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

/* The real roots of c0 + c1 W + ... + c8 W^8: eigenvalues of the monic companion matrix. */
static int real_roots(const double c[DEGREE + 1], double w[DEGREE])
{
    double h[DEGREE * DEGREE] = { 0.0 }, wr[DEGREE], wi[DEGREE], z[1], work[4 * DEGREE];
    const lapack_int n = DEGREE, one = 1, lwork = 4 * DEGREE;
    lapack_int info;
    int k, count = 0;
    /* column-major: the first row holds -c[7..0] / c[8], the subdiagonal ones */
    for (k = 0; k < DEGREE; ++k) h[k * DEGREE] = -c[DEGREE - 1 - k] / c[DEGREE];
    for (k = 0; k + 1 < DEGREE; ++k) h[k * DEGREE + k + 1] = 1.0;
    scipy_LAPACK_dhseqr("E", "N", &n, &one, &n, h, &n, wr, wi, z, &one, work, &lwork, &info);
    if (info != 0) return 0;
    for (k = 0; k < DEGREE; ++k) {
        if (fabs(wi[k]) <= REAL_ROOT * (1.0 + fabs(wr[k]))) w[count++] = wr[k];
    }
    return count;
}

/* Every real root with q3 by eq. 2.41, sorted by beta (as gt_ik_all sorts). */
static int seed_roots(double trig[9], seed_root roots[DEGREE])
{
    double c[DEGREE + 1], w[DEGREE], arm3[GT_ARM3_COEFFICIENTS_SIZE], k3[GT_ARM3_EQUATIONS_SIZE];
    int n, i, j;
    seed_w_coefficients(trig, c);
    n = real_roots(c, w);
    gt_kernel_arm3_coefficients(trig, arm3);
    for (i = 0; i < n; ++i) {
        seed_root r;
        r.beta = 2.0 * atan(w[i]);
        r.cb = (1.0 - w[i] * w[i]) / (1.0 + w[i] * w[i]);
        r.sb = 2.0 * w[i] / (1.0 + w[i] * w[i]);
        trig[GT_POSE_CB] = r.cb;
        trig[GT_POSE_SB] = r.sb;
        gt_kernel_arm3_equations(arm3, &trig[GT_POSE_CB], k3);
        /* q3 - X (the arm-3 kernels see X and q3 only so), then q3 */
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
int seed_ik(const double pose5[5], int mode, gt_solution *solution)
{
    double trig[9];
    seed_root roots[DEGREE];
    int n, i, best = -1;
    seed_trig(pose5, trig);
    n = seed_roots(trig, roots);
    for (i = 0; i < n; ++i) {
        if (roots[i].side != (mode & 1) || fabs(roots[i].beta) >= HALF_PI) continue;
        if (best < 0 || fabs(roots[i].beta) < fabs(roots[best].beta)) best = i;
    }
    return best >= 0 && seed_solution(trig, &roots[best], mode, solution);
}

/* Every solution, as gt_ik_all: each real root with both choices of carts 1 and 2. */
int seed_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count)
{
    double trig[9];
    seed_root roots[DEGREE];
    int n, i, carts;
    seed_trig(pose5, trig);
    n = seed_roots(trig, roots);
    *count = 0;
    for (i = 0; i < n; ++i) {
        for (carts = 0; carts < 4; ++carts) {
            const int mode = carts * 2 + roots[i].side;
            if (seed_solution(trig, &roots[i], mode, &solutions[*count])) ++*count;
        }
    }
    return *count > 0;
}
