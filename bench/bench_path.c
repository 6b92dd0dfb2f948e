/* make bench: the C path planner on the long path (a benchmark, not a test). */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>

#include "gantrytau_path.h"
#include "bench_timing.h"
#include "long_path_moves.h"

#define REPEATS 21

static gt_path path;
static volatile double sink;

int main(void)
{
    const gt_path_options options = { 0.5, 1.0, 0.5, 0, 0.001 };
    double plan_ns[REPEATS], sample_ns[REPEATS], whole_ms[REPEATS];
    int r;
    long samples = 0;
    for (r = 0; r < REPEATS; ++r) {
        double start = now_ns(), t, p[5], v[5], a[5];
        long i;
        if (gt_path_plan(bench_moves, BENCH_N_MOVES, BENCH_LOOPS, &options, &path) != GT_OK) return 1;
        plan_ns[r] = now_ns() - start;
        samples = (long)(path.total_time / 0.001) + 1;
        start = now_ns();
        for (i = 0; i < samples; ++i) {
            t = (double)i * 0.001;
            gt_path_evaluate(&path, t, p, v, a, NULL);
            sink = p[0] + v[0] + a[0];
        }
        sample_ns[r] = (now_ns() - start) / (double)samples;
        whole_ms[r] = (plan_ns[r] + sample_ns[r] * (double)samples) * 1e-6;
    }
    qsort(plan_ns, REPEATS, sizeof(double), compare);
    qsort(sample_ns, REPEATS, sizeof(double), compare);
    qsort(whole_ms, REPEATS, sizeof(double), compare);
    printf("long path: %d pieces, %.3f s, %ld samples at 1 ms (medians of %d repeats)\n", path.n_pieces,
           path.total_time, samples, REPEATS);
    printf("  gt_path_plan                     %10.1f ns\n", plan_ns[REPEATS / 2]);
    printf("  gt_path_evaluate                 %10.1f ns/sample (pose, velocity, acceleration)\n",
           sample_ns[REPEATS / 2]);
    printf("  plan + every sample at 1 ms      %10.3f ms\n", whole_ms[REPEATS / 2]);
    return 0;
}
