/*
 * gt_ik's principal fast path (gt_principal: only |W| < 1, nearest root first) against the full
 * search it replaces (gt_select over every polished root), on random poses in a box larger than
 * the workspace (so unreachable poses and every status come up) and every mode: the status, the
 * link and every byte of the solution must be the same. Includes the library's source to reach
 * its static functions. Usage: principal_equals_full_search POSES SEED
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../runtime/c/gantrytau.c"

int main(int argc, char **argv)
{
    const long poses = argc > 1 ? atol(argv[1]) : 100000;
    unsigned long long state = argc > 2 ? strtoull(argv[2], NULL, 10) : 88172645463325252ULL;
    long cases = 0, differ = 0, counts[GT_COLLISION + 1] = { 0 }; /* one per status */
    long i;
    int k, mode;
    for (i = 0; i < poses; ++i) {
        double r[5], pose[5], trig[9];
        for (k = 0; k < 5; ++k) {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            r[k] = (double)(state >> 11) * (1.0 / 9007199254740992.0);
        }
        pose[0] = -0.5 + 3.0 * r[0];
        pose[1] = 0.2 + 1.2 * r[1];
        pose[2] = 0.3 + 1.5 * r[2];
        pose[3] = -1.5 + 3.0 * r[3];
        pose[4] = -1.5 + 3.0 * r[4];
        gt_trig_pose(pose, 0.0, trig);
        for (mode = 0; mode < 8; ++mode) {
            gt_solution full, fast;
            int full_link = GT_LINK_NONE, fast_link = GT_LINK_NONE;
            gt_status full_status, fast_status;
            memset(&full, 0, sizeof full); /* the padding too, for memcmp */
            memset(&fast, 0, sizeof fast);
            full_status = gt_select(trig, mode, NAN, &full, &full_link);
            fast_status = gt_principal(trig, mode, &fast, &fast_link);
            ++cases;
            ++counts[full_status];
            if (full_status != fast_status || full_link != fast_link || memcmp(&full, &fast, sizeof full) != 0) {
                if (differ < 5)
                    printf("differ at pose %.17g %.17g %.17g %.17g %.17g mode %d: status %d / %d, beta %.17g / %.17g\n",
                           pose[0], pose[1], pose[2], pose[3], pose[4], mode, full_status, fast_status, full.beta,
                           fast.beta);
                ++differ;
            }
        }
    }
    printf("%ld cases, %ld differ; ok %ld, unreachable %ld, no_solution_for_mode %ld\n", cases, differ, counts[GT_OK],
           counts[GT_UNREACHABLE], counts[GT_NO_SOLUTION_FOR_MODE]);
    return differ == 0 ? 0 : 1;
}
