/* make bench: median time per call of each entry point of the generated C over a fixed set of
 * reachable poses (a benchmark, not a test: nothing here asserts a time). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gantrytau.h"

#define N_POSES 1000
#define REPEATS 15

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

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
    double samples[REPEATS];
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
#define BENCH(label, body)                                              \
    for (r = 0; r < REPEATS; ++r) {                                     \
        const double start = now_ns();                                  \
        for (i = 0; i < N_POSES; ++i) { body; }                         \
        samples[r] = (now_ns() - start) / N_POSES;                      \
    }                                                                   \
    printf("%-34s %8.1f ns/call (median of %d x %d)\n", label, median_of(samples), REPEATS, N_POSES);

    {
        gt_solution s, all[GT_MAX_SOLUTIONS];
        double j5[25], j6[30], pose6[6], beta[GT_MAX_BETA_ROOTS], q3[GT_MAX_BETA_ROOTS];
        int it;
        BENCH("gt_ik (all roots + principal)", gt_ik(poses[i], 0, &s, &link); sink = s.q[0]);
        BENCH("gt_ik_all (every solution)", gt_ik_all(poses[i], all, &count, &link); sink = all[0].q[0]);
        BENCH("gt_beta_roots", gt_beta_roots(poses[i], beta, q3, &count); sink = beta[0]);
        BENCH("gt_ik_track (from beta - 1e-3)",
              gt_ik_track(poses[i], 0, solutions[i].beta - 1e-3, &s, &link); sink = s.q[0]);
        BENCH("gt_jacobians (5x5 and 5x6)", gt_jacobians(poses[i], &solutions[i], j5, j6); sink = j5[0]);
        BENCH("gt_jacobians (5x5 only)", gt_jacobians(poses[i], &solutions[i], j5, NULL); sink = j5[0]);
        BENCH("gt_fk (warm start, 1e-3 away)", gt_fk(solutions[i].q, guesses[i], pose6, &it); sink = pose6[0]);
    }
    return 0;
}
