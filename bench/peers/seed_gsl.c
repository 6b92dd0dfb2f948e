/*
 * The seed's way of the full IK in the strongest form a user would write with the usual tools
 * (issue 26), for bench/peers.py:
 *   1. the nine coefficients of P(W) from SymPy's expand of each coefficient into monomials of
 *      the pose (as seed.c), then one SymPy CSE over the nine (order="canonical", as
 *      bench/op_counts.py counts it), printed by SymPy's C printer (integer powers written as
 *      products) into seed_cse_coefficients.h;
 *   2. all eight roots by GSL's gsl_poly_complex_solve (the balanced companion matrix's
 *      eigenvalues by its own QR iteration), its workspace allocated once (seed_gsl_ready);
 *   3. and 4. as seed_way.h, the same as seed.c.
 * Built only where gsl-config is found (apt-get install libgsl-dev); bench/peers.py skips its
 * rows otherwise.
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_poly.h>

#include "peers.h"
#include "seed_way.h" /* first: the GT_POSE_ indices the coefficients read */
#include "seed_cse_coefficients.h"

static gsl_poly_complex_workspace *workspace;

int seed_gsl_ready(void)
{
    /* a root-finding failure is returned (GSL_EFAILED), not sent to GSL's default abort() */
    gsl_set_error_handler_off();
    if (workspace == NULL) workspace = gsl_poly_complex_workspace_alloc(SEED_DEGREE + 1);
    return workspace != NULL;
}

void seed_cse_coefficients(const double pose[9], double c[9]) { seed_cse_w_coefficients(pose, c); }

/* The real roots of c0 + c1 W + ... + c8 W^8 (GSL takes them lowest degree first, as c is). */
static int gsl_real_roots(const double c[SEED_DEGREE + 1], double w[SEED_DEGREE])
{
    double z[2 * SEED_DEGREE];
    int k, count = 0;
    if (gsl_poly_complex_solve(c, SEED_DEGREE + 1, workspace, z) != GSL_SUCCESS) return -1;
    for (k = 0; k < SEED_DEGREE; ++k) {
        if (fabs(z[2 * k + 1]) <= SEED_REAL_ROOT * (1.0 + fabs(z[2 * k]))) w[count++] = z[2 * k];
    }
    return count;
}

int seed_gsl_real_roots(const double c[9], double w[8]) { return gsl_real_roots(c, w); }

int seed_gsl_ik(const double pose5[5], int mode, gt_solution *solution)
{
    return seed_way_ik(pose5, mode, solution, seed_cse_w_coefficients, gsl_real_roots);
}

int seed_gsl_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count)
{
    return seed_way_ik_all(pose5, solutions, count, seed_cse_w_coefficients, gsl_real_roots);
}
