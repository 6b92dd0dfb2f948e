/* A program of a machine folder's user: the IK of the default home pose through the
   installed library (found by CMake's find_package or by pkg-config). */
#include <stdio.h>
#include "gantrytau.h"
int main(void)
{
    const double pose[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
    gt_solution s;
    int link;
    gt_status status = gt_ik(pose, 0, &s, &link);
    printf("%s %s %.17g %.17g %.17g %.17g %.17g %.17g\n", gt_status_name(status), gt_geometry_hash(), s.beta,
           s.q[0], s.q[1], s.q[2], s.q[3], s.q[4]);
    return status == GT_OK ? 0 : 1;
}
