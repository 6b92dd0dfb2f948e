/* Stand-alone use of the generated C library (make example): no Python involved.
 * Solves the seed's home pose, its Jacobian and the forward kinematics back. */
#include <stdio.h>

#include "gantrytau.h"

int main(void)
{
    const double home[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
    gt_solution solution;
    double j5x5[25], pose6[6];
    int link = GT_LINK_NONE, iterations = 0, row;
    gt_status status = gt_ik(home, 0 /* mode "000" */, &solution, &link);
    if (status != GT_OK) {
        printf("ik: %s (link %s)\n", gt_status_name(status), gt_link_name(link));
        return 1;
    }
    printf("ik: beta = %.5f rad, q = [%.5f %.5f %.5f %.5f %.5f] m\n", solution.beta, solution.q[0],
           solution.q[1], solution.q[2], solution.q[3], solution.q[4]);
    status = gt_jacobians(home, &solution, j5x5, NULL);
    printf("jacobian: %s\n", gt_status_name(status));
    for (row = 0; row < 5 && status == GT_OK; ++row) {
        printf("  %+.5f %+.5f %+.5f %+.5f %+.5f\n", j5x5[5 * row], j5x5[5 * row + 1], j5x5[5 * row + 2],
               j5x5[5 * row + 3], j5x5[5 * row + 4]);
    }
    status = gt_fk(solution.q, NULL, pose6, &iterations);
    printf("fk: %s in %d iterations: X=%.6f Y=%.6f Z=%.6f beta=%.6f\n", gt_status_name(status), iterations,
           pose6[0], pose6[1], pose6[2], pose6[4]);
    return status == GT_OK ? 0 : 1;
}
