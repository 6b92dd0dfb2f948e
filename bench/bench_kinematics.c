/* make bench: median time per call of each entry point of the generated C over a fixed set of
 * reachable poses (a benchmark, not a test: nothing here asserts a time). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>

#include "gantrytau.h"
#include "bench_timing.h"

#define N_POSES 1000
#define REPEATS 21

static double poses[N_POSES][5];
static gt_solution solutions[N_POSES];
static double guesses[N_POSES][6];
static volatile double sink;

static double median_of(double *samples)
{
    qsort(samples, REPEATS, sizeof(double), compare);
    return samples[REPEATS / 2];
}

int main(void)
{
    unsigned long state = 12345;
    int n = 0, r, i, link, count;
    while (n < N_POSES) {
        double u[5];
        for (i = 0; i < 5; ++i) {
            state = state * 6364136223846793005UL + 1442695040888963407UL;
            u[i] = (double)(state >> 11) / 9007199254740992.0;
        }
        poses[n][0] = 0.3 + 1.6 * u[0];
        poses[n][1] = 0.6 + 0.4 * u[1];
        poses[n][2] = 0.65 + 0.55 * u[2];
        poses[n][3] = -0.3 + 0.6 * u[3];
        poses[n][4] = -0.3 + 0.6 * u[4];
        if (gt_ik(poses[n], 0, &solutions[n], &link) == GT_OK) {
            guesses[n][0] = poses[n][0] + 1e-3;
            guesses[n][1] = poses[n][1] - 1e-3;
            guesses[n][2] = poses[n][2] + 1e-3;
            guesses[n][3] = poses[n][3] + 1e-3;
            guesses[n][4] = solutions[n].beta - 1e-3;
            guesses[n][5] = poses[n][4] + 1e-3;
            ++n;
        }
    }
    /* The entry points are timed in turn within each repeat, so a slow spell of the machine
     * (2 shared cores) falls on all of them alike; each figure is the median over repeats,
     * with the fastest repeat beside it, and as a multiple of the 5x5 + 5x6 Jacobian measured
     * in the same repeats (fixed straight-line code, the steadiest yardstick here). */
    {
        enum { N_BENCH = 7 };
        static const char *labels[N_BENCH] = {
            "gt_ik (all roots + principal)", "gt_ik_all (every solution)", "gt_beta_roots",
            "gt_ik_track (from beta - 1e-3)", "gt_jacobians (5x5 and 5x6)", "gt_jacobians (5x5 only)",
            "gt_fk (warm start, 1e-3 away)"
        };
        double times[N_BENCH][REPEATS];
        gt_solution s, all[GT_MAX_SOLUTIONS];
        double j5[25], j6[30], pose6[6], beta[GT_MAX_BETA_ROOTS], q3[GT_MAX_BETA_ROOTS];
        int it, b;
        for (r = 0; r < REPEATS; ++r) {
            for (b = 0; b < N_BENCH; ++b) {
                const double start = now_ns();
                for (i = 0; i < N_POSES; ++i) {
                    switch (b) {
                    case 0: gt_ik(poses[i], 0, &s, &link); sink = s.q[0]; break;
                    case 1: gt_ik_all(poses[i], all, &count, &link); sink = all[0].q[0]; break;
                    case 2: gt_beta_roots(poses[i], beta, q3, &count); sink = beta[0]; break;
                    case 3: gt_ik_track(poses[i], 0, solutions[i].beta - 1e-3, &s, &link); sink = s.q[0]; break;
                    case 4: gt_jacobians(poses[i], &solutions[i], j5, j6); sink = j5[0]; break;
                    case 5: gt_jacobians(poses[i], &solutions[i], j5, NULL); sink = j5[0]; break;
                    default: gt_fk(solutions[i].q, guesses[i], pose6, &it); sink = pose6[0]; break;
                    }
                }
                times[b][r] = (now_ns() - start) / N_POSES;
            }
        }
        {
            double yardstick[REPEATS];
            for (r = 0; r < REPEATS; ++r) yardstick[r] = times[4][r];
            const double unit = median_of(yardstick);
            printf("%-34s %10s %10s %12s   (%d repeats x %d poses)\n", "", "median ns", "best ns", "x Jacobian",
                   REPEATS, N_POSES);
            for (b = 0; b < N_BENCH; ++b) {
                double best;
                const double median = median_of(times[b]);
                best = times[b][0]; /* sorted by median_of */
                printf("%-34s %10.1f %10.1f %12.2f\n", labels[b], median, best, median / unit);
            }
        }
    }
    return 0;
}
