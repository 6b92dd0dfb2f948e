/*
 * The seed's way of the full IK (Hernandez 2011, section 2.2.3) in its first form, for
 * bench/peers.py:
 *   1. the nine coefficients of P(W), W = tan(beta/2), from their expansion into monomials of
 *      the pose, as the seed's Maple had them (Appendix A): SymPy's expand of this project's
 *      derivation, printed by SymPy's C printer without CSE (integer powers written as
 *      products, so that no pow() call is left to gcc) into seed_coefficients.h;
 *   2. all eight roots as the eigenvalues of P's companion matrix (LAPACK dhseqr from the
 *      scipy-openblas32 wheel; the matrix is upper Hessenberg already, so dgeev's reduction is
 *      not needed); no deflation by (1 + W^2): the seed's "eight solutions" include W = +-i;
 *   3. and 4. as seed_way.h.
 * So the peer differs from gt_ik in steps 1-3: how the coefficients are evaluated and how the
 * roots are found. seed_gsl.c is its stronger form (CSE, GSL).
 */
#include "peers.h"
#include "seed_way.h" /* first: the GT_POSE_ indices the coefficients read */
#include "seed_coefficients.h"

/* the wheel prefixes every symbol (scipy_dhseqr_); its header does not */
#define LAPACK_GLOBAL(lcname, UCNAME) scipy_##lcname##_
#include "lapack.h"

void seed_coefficients(const double pose[9], double c[9]) { seed_w_coefficients(pose, c); }

/* The real roots of c0 + c1 W + ... + c8 W^8: eigenvalues of the monic companion matrix. */
static int lapack_real_roots(const double c[SEED_DEGREE + 1], double w[SEED_DEGREE])
{
    double h[SEED_DEGREE * SEED_DEGREE] = { 0.0 }, wr[SEED_DEGREE], wi[SEED_DEGREE], z[1], work[4 * SEED_DEGREE];
    const lapack_int n = SEED_DEGREE, one = 1, lwork = 4 * SEED_DEGREE;
    lapack_int info;
    int k, count = 0;
    /* column-major: the first row holds -c[7..0] / c[8], the subdiagonal ones */
    for (k = 0; k < SEED_DEGREE; ++k) h[k * SEED_DEGREE] = -c[SEED_DEGREE - 1 - k] / c[SEED_DEGREE];
    for (k = 0; k + 1 < SEED_DEGREE; ++k) h[k * SEED_DEGREE + k + 1] = 1.0;
    scipy_LAPACK_dhseqr("E", "N", &n, &one, &n, h, &n, wr, wi, z, &one, work, &lwork, &info);
    if (info != 0) return -1;
    for (k = 0; k < SEED_DEGREE; ++k) {
        if (fabs(wi[k]) <= SEED_REAL_ROOT * (1.0 + fabs(wr[k]))) w[count++] = wr[k];
    }
    return count;
}

int seed_real_roots(const double c[9], double w[8]) { return lapack_real_roots(c, w); }

int seed_ik(const double pose5[5], int mode, gt_solution *solution)
{
    return seed_way_ik(pose5, mode, solution, seed_w_coefficients, lapack_real_roots);
}

int seed_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count)
{
    return seed_way_ik_all(pose5, solutions, count, seed_w_coefficients, lapack_real_roots);
}
