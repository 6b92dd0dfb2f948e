/* Exercises every entry point of the generated C over a deterministic grid of poses, edge
 * cases and bad input; built with -fsanitize=address,undefined by tests/test_generated.py.
 * Fails (exit 1) on any NaN or inf in an output. */
#include <math.h>
#include <stdio.h>

#include "gantrytau.h"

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
    printf(bad ? "non-finite output\n" : "all outputs finite\n");
    return bad ? 1 : 0;
}
