/*
 * FK's Newton step in 3x3 blocks (gt_newton_step6) against the elimination it replaced
 * (gt_solve6), on random 6x6 systems of three kinds:
 *   well    random entries: the blocks must solve it (or fall back) to a residual of 1e-11;
 *   tripod  rows A and C equal in X, Y, Z (the position block singular, the whole not): it must
 *           fall back, so its answer is gt_solve6's byte for byte;
 *   schur   rows B and E equal (the whole singular): it falls back, and says singular exactly
 *           when gt_solve6 does, with gt_solve6's answer.
 * Includes the library's source to reach its static functions. Usage: fk_step_blocks CASES SEED
 * Prints one line per kind, "KIND: N cases, F failures, B by blocks", and exits 1 on a failure.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../runtime/c/gantrytau.c"

static unsigned long long state;

static double uniform(void) /* in [-1, 1) */
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return 2.0 * (double)(state >> 11) * (1.0 / 9007199254740992.0) - 1.0;
}

/* |j x - b|_inf against 1e-11 (|j|_inf |x|_inf + |b|_inf): backward stable */
static int solves(const double j[36], const double b[6], const double x[6])
{
    double worst = 0.0, j_norm = 0.0, x_norm = 0.0, b_norm = 0.0;
    int i, k;
    for (i = 0; i < 6; ++i) {
        double row = 0.0, sum = b[i];
        for (k = 0; k < 6; ++k) {
            sum -= j[6 * i + k] * x[k];
            row += fabs(j[6 * i + k]);
        }
        worst = gt_max(worst, fabs(sum));
        j_norm = gt_max(j_norm, row);
        x_norm = gt_max(x_norm, fabs(x[i]));
        b_norm = gt_max(b_norm, fabs(b[i]));
    }
    return worst <= 1e-11 * (j_norm * x_norm + b_norm);
}

int main(int argc, char **argv)
{
    static const char *kinds[3] = { "well", "tripod", "schur" };
    const long cases = argc > 1 ? atol(argv[1]) : 100000;
    int kind, any_failure = 0;
    state = argc > 2 ? strtoull(argv[2], NULL, 10) : 88172645463325252ULL;
    for (kind = 0; kind < 3; ++kind) {
        long n, failures = 0, by_blocks = 0;
        for (n = 0; n < cases; ++n) {
            double j[36], b[6], j_blocks[36], b_blocks[6], j_plain[36], b_plain[6], x_blocks[6], x_plain[6];
            int i, ok_blocks, ok_plain, same;
            for (i = 0; i < 36; ++i) j[i] = uniform();
            for (i = 0; i < 6; ++i) b[i] = uniform();
            if (kind == 1) memcpy(&j[6 * 2], &j[6 * 0], 3 * sizeof j[0]); /* link C's X, Y, Z row = A's */
            if (kind == 2) memcpy(&j[6 * 4], &j[6 * 1], 6 * sizeof j[0]); /* link E's row = B's */
            memcpy(j_blocks, j, sizeof j);
            memcpy(b_blocks, b, sizeof b);
            memcpy(j_plain, j, sizeof j);
            memcpy(b_plain, b, sizeof b);
            memset(x_blocks, 0, sizeof x_blocks);
            memset(x_plain, 0, sizeof x_plain);
            ok_blocks = gt_newton_step6(j_blocks, b_blocks, x_blocks);
            ok_plain = gt_solve6(j_plain, b_plain, x_plain);
            same = ok_blocks == ok_plain && memcmp(x_blocks, x_plain, sizeof x_plain) == 0;
            if (!same) ++by_blocks;
            if (kind == 0 && !(ok_blocks && solves(j, b, x_blocks))) ++failures;
            if (kind > 0 && !same) ++failures;
        }
        /* random blocks are seldom ill conditioned: most well cases go by the blocks */
        if (kind == 0 && by_blocks < cases / 2) ++failures;
        printf("%s: %ld cases, %ld failures, %ld by blocks\n", kinds[kind], cases, failures, by_blocks);
        if (failures > 0) any_failure = 1;
    }
    return any_failure;
}
