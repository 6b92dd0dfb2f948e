/* A deterministic random fuzz driver over every public function of gantrytau.h, gantrytau_path.h
 * and gantrytau_batch.h (no clang here, so no libFuzzer: a seeded generator instead), built with
 * -fsanitize=address,undefined by tests/test_hostile_kinematics.py (a short run) and by
 * `make fuzz` (a long one).
 *
 *     fuzz_kinematics COUNT [SEED]            COUNT iterations
 *     fuzz_kinematics --seconds S [SEED]      as many as fit in S seconds
 *
 * Inputs mix random reachable poses, the wider box around them, perturbations of what was
 * solved before (a few ulps to millimetres), special values (NaN, inf, huge, subnormal, -0.0,
 * the documented range limits and the next double beyond them) and bad arguments (modes out
 * of 0..7, NULL pointers, counts out of range, corrupted paths). It fails (exit 1, printing the
 * function and its input, every double as %.17g and %a) on
 *   - an output that is NaN or inf, whatever the status (failures zero their outputs);
 *   - GT_OK from an IK whose six link equations, evaluated by gt_constraints, are off by more
 *     than 1e-9 m; likewise GT_OK from gt_fk, and for links D and E from gt_beta_roots;
 *   - a status that contradicts the documented input range: GT_INVALID_INPUT for an input
 *     within it, anything else for one beyond it;
 *   - a planned path (GT_OK) that gt_path_evaluate refuses at a finite time;
 *   - a batch function (gantrytau_batch.h, on 0..40 hostile poses, 0 to INT_MAX threads) whose row
 *     differs by a bit from the single-pose function's answer, that writes beyond its n rows,
 *     or that does not refuse (GT_INVALID_INPUT, writing nothing) a negative n or thread count
 *     or a NULL array that may not be NULL.
 * AddressSanitizer and UBSan abort on any out-of-bounds access or undefined behaviour. */
#define _POSIX_C_SOURCE 199309L
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gantrytau.h"
#include "gantrytau_batch.h"
#include "gantrytau_path.h"

#define LINK_TOLERANCE 1e-9 /* m */
#define PI 3.14159265358979323846

/* ---------------------------------------------------------------- random numbers */

static unsigned long long rng_state;

static unsigned long long next_u64(void)
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform(double a, double b) { return a + (b - a) * ((double)(next_u64() >> 11) * (1.0 / 9007199254740992.0)); }
static int below(int n) { return (int)(next_u64() % (unsigned long long)n); }
static int chance(int percent) { return below(100) < percent; }
static double log_uniform(double a, double b) { return exp(uniform(log(a), log(b))); }

/* Any double at all: a random sign and mantissa at a random binary exponent, from the
 * subnormals to past DBL_MAX (inf). */
static double any_double(void)
{
    const double m = uniform(0.5, 1.0);
    return (chance(50) ? -1.0 : 1.0) * ldexp(m, below(2100) - 1074);
}

static double special(void)
{
    switch (below(34)) {
    case 0: return NAN;
    case 1: return -NAN;
    case 2: return INFINITY;
    case 3: return -INFINITY;
    case 4: return 0.0;
    case 5: return -0.0;
    case 6: return DBL_MIN;
    case 7: return -DBL_MIN;
    case 8: return 4.9406564584124654e-324;
    case 9: return -4.9406564584124654e-324;
    case 10: return 1e-310;
    case 11: return DBL_MAX;
    case 12: return -DBL_MAX;
    case 13: return 1e300;
    case 14: return -1e300;
    case 15: return 1e200;
    case 16: return -1e213;
    case 17: return 1e30;
    case 18: return -1e30;
    case 19: return 1e16;
    case 20: return GT_MAX_LENGTH;
    case 21: return -GT_MAX_LENGTH;
    case 22: return nextafter(GT_MAX_LENGTH, INFINITY);
    case 23: return -nextafter(GT_MAX_LENGTH, INFINITY);
    case 24: return GT_MAX_ANGLE;
    case 25: return nextafter(GT_MAX_ANGLE, INFINITY);
    case 26: return PI;
    case 27: return -PI;
    case 28: return 2.0 * PI;
    case 29: return 1e-9;
    case 30: return 1.0;
    case 31: return -1.0;
    case 32: return 1e-300;
    default: return 9007199254740993.0;
    }
}

static double hostile(void) { return chance(50) ? special() : any_double(); }

/* x moved by a few ulps, or by a relative or absolute amount from 1e-15 to 1e-2 */
static double perturb(double x)
{
    int k, steps;
    switch (below(3)) {
    case 0:
        steps = 1 + below(4);
        for (k = 0; k < steps; ++k) x = nextafter(x, chance(50) ? INFINITY : -INFINITY);
        return x;
    case 1: return x * (1.0 + (chance(50) ? -1.0 : 1.0) * pow(10.0, -uniform(2.0, 15.0)));
    default: return x + (chance(50) ? -1.0 : 1.0) * pow(10.0, -uniform(2.0, 15.0));
    }
}

/* ---------------------------------------------------------------- recording the input */

typedef struct {
    const char *name;
    double v[8];
    int n; /* -1: NULL */
} recorded_vector;

static struct {
    const char *function;
    recorded_vector vectors[4];
    int n_vectors;
    const char *int_names[6];
    int ints[6];
    int n_ints;
    const double (*moves)[7];
    int n_moves_recorded;
} input;

static long iteration;
static double worst_error = 0.0; /* m: the worst link error of an ok answer (IK, roots, FK) */

static void note_error(double error)
{
    if (error > worst_error) worst_error = error;
}

static void record(const char *function)
{
    input.function = function;
    input.n_vectors = input.n_ints = 0;
    input.moves = NULL;
}

static void record_vector(const char *name, const double *x, int n)
{
    recorded_vector *r = &input.vectors[input.n_vectors++];
    int i;
    r->name = name;
    r->n = x == NULL ? -1 : n;
    for (i = 0; x != NULL && i < n; ++i) r->v[i] = x[i];
}

static void record_int(const char *name, int value)
{
    input.int_names[input.n_ints] = name;
    input.ints[input.n_ints++] = value;
}

static void fail(const char *format, ...)
{
    va_list args;
    int i, k;
    printf("FAIL %s (iteration %ld): ", input.function, iteration);
    va_start(args, format);
    vprintf(format, args);
    va_end(args);
    printf("\n");
    for (i = 0; i < input.n_vectors; ++i) {
        const recorded_vector *r = &input.vectors[i];
        if (r->n < 0) {
            printf("  %s = NULL\n", r->name);
            continue;
        }
        printf("  %s = {", r->name);
        for (k = 0; k < r->n; ++k) printf("%s%.17g", k ? ", " : " ", r->v[k]);
        printf(" }\n  %s (hex) = {", r->name);
        for (k = 0; k < r->n; ++k) printf("%s%a", k ? ", " : " ", r->v[k]);
        printf(" }\n");
    }
    for (i = 0; i < input.n_ints; ++i) printf("  %s = %d\n", input.int_names[i], input.ints[i]);
    for (i = 0; input.moves != NULL && i < input.n_moves_recorded; ++i) {
        printf("  moves[%d] = {", i);
        for (k = 0; k < 7; ++k) printf("%s%.17g", k ? ", " : " ", input.moves[i][k]);
        printf(" }\n");
    }
    fflush(stdout);
    exit(1);
}

/* ---------------------------------------------------------------- checks */

static int all_finite(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

static int all_zero(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (x[i] != 0.0) return 0;
    }
    return 1;
}

static int in_range(const double *x, int n, double limit)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!(fabs(x[i]) <= limit)) return 0;
    }
    return 1;
}

/* the documented input range of gantrytau.h */
static int valid_pose5(const double *p) { return in_range(p, 3, GT_MAX_LENGTH) && in_range(p + 3, 2, GT_MAX_ANGLE); }
static int valid_pose6(const double *p) { return in_range(p, 3, GT_MAX_LENGTH) && in_range(p + 3, 3, GT_MAX_ANGLE); }
static int valid_q(const double *q) { return in_range(q, 5, GT_MAX_LENGTH); }

/* -DFUZZ_RANGE_CHECK=0 leaves out the range checks (to run the harness over a library without
 * the documented range, say an older one) */
#ifndef FUZZ_RANGE_CHECK
#define FUZZ_RANGE_CHECK 1
#endif

static void expect_range(gt_status status, int valid)
{
    if (!FUZZ_RANGE_CHECK) return;
    if (valid && status == GT_INVALID_INPUT) fail("GT_INVALID_INPUT for an input within the documented range");
    if (!valid && status != GT_INVALID_INPUT) fail("status %d (%s) for an input beyond the documented range", status,
                                                   gt_status_name(status));
}

/* The length error (m) of each link from gt_constraints: Phi = |v|^2 - L^2 with v = Kp - Kb,
 * and dPhi/d(X, Y, Z) = 2 v, so |v| comes from the Jacobian and |v| - L = Phi / (|v| + L). */
static double worst_link_error(const double pose6[6], const double q[5], int *worst_link)
{
    double phi[6], dpose[36], worst = 0.0;
    int k;
    *worst_link = -1;
    if (gt_constraints(pose6, q, phi, dpose, NULL) != GT_OK) fail("gt_constraints refused the solution");
    for (k = 0; k < 6; ++k) {
        const double *g = dpose + 6 * k;
        const double v = 0.5 * sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        const double error = phi[k] / (v + sqrt(fmax(v * v - phi[k], 0.0)));
        if (!(fabs(error) <= worst)) {
            worst = fabs(error);
            *worst_link = k;
        }
    }
    return worst;
}

static void check_solution(const double pose5[5], const gt_solution *s, int mode)
{
    const double pose6[6] = { pose5[0], pose5[1], pose5[2], pose5[3], s->beta, pose5[4] };
    double error;
    int link;
    if (!all_finite(s->q, 5) || !isfinite(s->beta)) fail("GT_OK with a non-finite solution");
    if (!(s->beta > -PI && s->beta <= PI)) fail("GT_OK with beta %.17g outside (-pi, pi]", s->beta);
    if (mode >= 0 && s->mode != mode) fail("GT_OK in mode %d for mode %d", s->mode, mode);
    error = worst_link_error(pose6, s->q, &link);
    note_error(error);
    if (!(error <= LINK_TOLERANCE)) {
        fail("GT_OK with link %s off by %.3g m (beta %.17g, q %.17g %.17g %.17g %.17g %.17g)", gt_link_name(link), error,
             s->beta, s->q[0], s->q[1], s->q[2], s->q[3], s->q[4]);
    }
}

static void check_cleared(const gt_solution *s)
{
    if (s->beta != 0.0 || !all_zero(s->q, 5)) fail("a failed solve left its solution non-zero");
}

static void check_link(int link)
{
    if (link < GT_LINK_NONE || link > GT_LINK_ARM3) fail("link %d out of the enumeration", link);
}

/* ---------------------------------------------------------------- counters */

enum {
    F_IK, F_IK_ALL, F_IK_TRACK, F_BETA_ROOTS, F_JACOBIANS, F_FK, F_CONSTRAINTS, F_NAMES, F_PLAN, F_EVALUATE,
    F_CORRUPT, F_IK_BATCH, F_IK_ALL_BATCH, F_IK_TRACK_BATCH, F_JACOBIANS_BATCH, F_FK_TRACK_BATCH, F_CONSTRAINTS_BATCH,
    N_FUNCTIONS
};
static const char *function_names[N_FUNCTIONS] = {
    "gt_ik", "gt_ik_all", "gt_ik_track", "gt_beta_roots", "gt_jacobians", "gt_fk", "gt_constraints",
    "gt_status_name/gt_link_name", "gt_path_plan", "gt_path_evaluate", "gt_path_evaluate (corrupted path)",
    "gt_ik_batch", "gt_ik_all_batch", "gt_ik_track_batch", "gt_jacobians_batch", "gt_fk_track_batch",
    "gt_constraints_batch"
};
static long calls[N_FUNCTIONS], oks[N_FUNCTIONS];

static void count(int function, gt_status status)
{
    ++calls[function];
    if (status == GT_OK) ++oks[function];
}

/* ---------------------------------------------------------------- inputs */

static double last_ok_pose[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
static gt_solution last_ok_solution;
static int have_solution = 0;

static void make_pose(double p[5])
{
    int i;
    const int kind = below(20);
    if (kind < 8) {
        /* around the SHORT PATH's workspace */
        p[0] = uniform(0.3, 1.9);
        p[1] = uniform(0.6, 1.0);
        p[2] = uniform(0.65, 1.2);
        p[3] = uniform(-0.3, 0.3);
        p[4] = uniform(-0.3, 0.3);
    } else if (kind < 11) {
        /* the box around it: unreachable poses, the workspace's edges, singular ones */
        p[0] = uniform(-3.0, 5.0);
        p[1] = uniform(-1.0, 3.0);
        p[2] = uniform(-1.0, 3.0);
        p[3] = uniform(-4.0, 4.0);
        p[4] = uniform(-4.0, 4.0);
    } else if (kind < 15) {
        /* a perturbation of a solved pose */
        for (i = 0; i < 5; ++i) p[i] = chance(60) ? perturb(last_ok_pose[i]) : last_ok_pose[i];
    } else if (kind < 17) {
        /* far but within range: long cart positions, many turns */
        p[0] = uniform(-GT_MAX_LENGTH, GT_MAX_LENGTH);
        p[1] = uniform(0.6, 1.0);
        p[2] = uniform(0.65, 1.2);
        p[3] = uniform(-GT_MAX_ANGLE, GT_MAX_ANGLE);
        p[4] = uniform(-GT_MAX_ANGLE, GT_MAX_ANGLE);
    } else {
        for (i = 0; i < 5; ++i) p[i] = uniform(-1.0, 2.0);
    }
    /* hostile components */
    if (chance(25)) {
        const int n = 1 + below(5);
        for (i = 0; i < n; ++i) p[below(5)] = hostile();
    }
}

static int make_mode(void) { return chance(95) ? below(8) : (chance(50) ? -1 - below(3) : 8 + below(1000)); }

static double make_beta_previous(const double pose[5])
{
    (void)pose;
    switch (below(6)) {
    case 0: return uniform(-PI, PI);
    case 1: return uniform(-20.0, 20.0);
    case 2: return have_solution ? perturb(last_ok_solution.beta) : 0.3;
    case 3: return (chance(50) ? -1.0 : 1.0) * pow(10.0, uniform(0.0, 300.0)); /* huge but finite */
    case 4: return hostile();
    default: return have_solution ? last_ok_solution.beta + uniform(-0.3, 0.3) : 0.0;
    }
}

/* ---------------------------------------------------------------- the kinematics */

static void fuzz_ik(const double pose[5])
{
    gt_solution s;
    const int mode = make_mode();
    int link = 12345;
    int *link_arg = chance(90) ? &link : NULL;
    gt_status status;
    record("gt_ik");
    record_vector("pose5", pose, 5);
    record_int("mode", mode);
    status = gt_ik(pose, mode, &s, link_arg);
    count(F_IK, status);
    expect_range(status, valid_pose5(pose) && mode >= 0 && mode <= 7);
    if (link_arg != NULL) check_link(link);
    if (status == GT_OK) {
        check_solution(pose, &s, mode);
        memcpy(last_ok_pose, pose, sizeof last_ok_pose);
        last_ok_solution = s;
        have_solution = 1;
    } else {
        check_cleared(&s);
    }
    if (chance(2) && gt_ik(pose, mode, NULL, link_arg) != GT_INVALID_INPUT) fail("a NULL solution was not refused");
}

static void fuzz_ik_all(const double pose[5])
{
    gt_solution all[GT_MAX_SOLUTIONS];
    int count_out = -7, link = 12345, i;
    gt_status status;
    record("gt_ik_all");
    record_vector("pose5", pose, 5);
    status = gt_ik_all(pose, all, &count_out, &link);
    count(F_IK_ALL, status);
    expect_range(status, valid_pose5(pose));
    check_link(link);
    if (count_out < 0 || count_out > GT_MAX_SOLUTIONS) fail("count %d", count_out);
    if ((status == GT_OK) != (count_out > 0)) fail("status %d with %d solutions", status, count_out);
    for (i = 0; i < GT_MAX_SOLUTIONS; ++i) {
        if (i < count_out) check_solution(pose, &all[i], -1);
        else check_cleared(&all[i]);
    }
    for (i = 1; i < count_out; ++i) {
        if (all[i].beta < all[i - 1].beta) fail("solutions not sorted by beta");
    }
    if (chance(2)) {
        if (gt_ik_all(pose, NULL, &count_out, &link) != GT_INVALID_INPUT) fail("NULL solutions not refused");
        if (gt_ik_all(pose, all, NULL, NULL) != GT_INVALID_INPUT) fail("a NULL count not refused");
    }
}

static void fuzz_ik_track(const double pose[5])
{
    gt_solution s;
    const int mode = make_mode();
    const double beta_previous = make_beta_previous(pose);
    int link = 12345;
    gt_status status;
    record("gt_ik_track");
    record_vector("pose5", pose, 5);
    record_int("mode", mode);
    record_vector("beta_previous", &beta_previous, 1);
    status = gt_ik_track(pose, mode, beta_previous, &s, chance(90) ? &link : NULL);
    count(F_IK_TRACK, status);
    expect_range(status, valid_pose5(pose) && mode >= 0 && mode <= 7 && isfinite(beta_previous));
    check_link(link == 12345 ? GT_LINK_NONE : link);
    if (status == GT_OK) check_solution(pose, &s, mode);
    else check_cleared(&s);
}

static void fuzz_beta_roots(const double pose[5])
{
    double beta[GT_MAX_BETA_ROOTS], q3[GT_MAX_BETA_ROOTS];
    int n = -7, i;
    gt_status status;
    record("gt_beta_roots");
    record_vector("pose5", pose, 5);
    status = gt_beta_roots(pose, beta, q3, &n);
    count(F_BETA_ROOTS, status);
    expect_range(status, valid_pose5(pose));
    if (n < 0 || n > GT_MAX_BETA_ROOTS || (status == GT_OK) != (n > 0)) fail("status %d with %d roots", status, n);
    if (!all_finite(beta, GT_MAX_BETA_ROOTS) || !all_finite(q3, GT_MAX_BETA_ROOTS)) fail("a non-finite root");
    for (i = 0; i < n; ++i) {
        /* links D and E depend on q3 alone of the actuators */
        const double pose6[6] = { pose[0], pose[1], pose[2], pose[3], beta[i], pose[4] };
        const double q[5] = { 0.0, 0.0, q3[i], 1.0, 1.0 };
        double phi[6], dpose[36];
        int k;
        if (!(beta[i] > -PI && beta[i] <= PI)) fail("beta %.17g outside (-pi, pi]", beta[i]);
        if (i > 0 && beta[i] < beta[i - 1]) fail("roots not sorted");
        if (gt_constraints(pose6, q, phi, dpose, NULL) != GT_OK) fail("gt_constraints refused a root");
        for (k = GT_LINK_D; k <= GT_LINK_E; ++k) {
            const double *g = dpose + 6 * k;
            const double v = 0.5 * sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            const double error = phi[k] / (v + sqrt(fmax(v * v - phi[k], 0.0)));
            note_error(fabs(error));
            if (!(fabs(error) <= LINK_TOLERANCE)) fail("root %d (beta %.17g) off link %s by %.3g m", i, beta[i],
                                                       gt_link_name(k), error);
        }
    }
    if (chance(2) && gt_beta_roots(pose, NULL, q3, &n) != GT_INVALID_INPUT) fail("NULL beta not refused");
}

static void fuzz_jacobians(const double pose_in[5])
{
    double pose[5], j5[25], j6[30];
    gt_solution s;
    int i, with5 = chance(85), with6 = chance(85);
    gt_status status;
    memcpy(pose, pose_in, sizeof pose);
    if (have_solution && chance(70)) {
        memcpy(pose, last_ok_pose, sizeof pose);
        s = last_ok_solution;
        if (chance(30)) pose[below(5)] = chance(50) ? perturb(pose[below(5)]) : hostile();
        if (chance(15)) s.beta = chance(50) ? perturb(s.beta) : hostile();
        if (chance(15)) s.q[below(5)] = chance(50) ? perturb(s.q[below(5)]) : hostile();
    } else {
        s.beta = chance(80) ? uniform(-PI, PI) : hostile();
        for (i = 0; i < 5; ++i) s.q[i] = chance(80) ? uniform(-1.0, 2.0) : hostile();
        s.mode = below(8);
    }
    record("gt_jacobians");
    record_vector("pose5", pose, 5);
    record_vector("solution.beta", &s.beta, 1);
    record_vector("solution.q", s.q, 5);
    status = gt_jacobians(pose, &s, with5 ? j5 : NULL, with6 ? j6 : NULL);
    count(F_JACOBIANS, status);
    expect_range(status, valid_pose5(pose) && fabs(s.beta) <= GT_MAX_ANGLE && valid_q(s.q));
    if ((with5 && !all_finite(j5, 25)) || (with6 && !all_finite(j6, 30))) fail("a non-finite Jacobian (status %d)", status);
    if (status != GT_OK && ((with5 && !all_zero(j5, 25)) || (with6 && !all_zero(j6, 30)))) fail("not zeroed");
    if (chance(2) && gt_jacobians(pose, NULL, j5, j6) != GT_INVALID_INPUT) fail("a NULL solution not refused");
}

static void fuzz_constraints(const double pose_in[5])
{
    double pose6[6], q[5], phi[6], dpose[36], dq[30];
    const int with_phi = chance(90), with_dpose = chance(80), with_dq = chance(80);
    int i;
    gt_status status;
    pose6[0] = pose_in[0];
    pose6[1] = pose_in[1];
    pose6[2] = pose_in[2];
    pose6[3] = pose_in[3];
    pose6[4] = chance(85) ? uniform(-PI, PI) : hostile();
    pose6[5] = pose_in[4];
    for (i = 0; i < 5; ++i) q[i] = chance(85) ? uniform(-1.0, 2.0) : hostile();
    record("gt_constraints");
    record_vector("pose6", pose6, 6);
    record_vector("q", q, 5);
    status = gt_constraints(pose6, q, with_phi ? phi : NULL, with_dpose ? dpose : NULL, with_dq ? dq : NULL);
    count(F_CONSTRAINTS, status);
    expect_range(status, valid_pose6(pose6) && valid_q(q));
    if ((with_phi && !all_finite(phi, 6)) || (with_dpose && !all_finite(dpose, 36)) || (with_dq && !all_finite(dq, 30))) {
        fail("a non-finite output (status %d)", status);
    }
    if (chance(2) && (gt_constraints(NULL, q, phi, dpose, dq) != GT_INVALID_INPUT
                      || gt_constraints(pose6, NULL, phi, dpose, dq) != GT_INVALID_INPUT)) {
        fail("a NULL input not refused");
    }
}

static void fuzz_fk(const double pose_in[5])
{
    double q[5], guess[6], pose6[6];
    const double *guess_arg = guess;
    int i, iterations = -7, *iterations_arg = chance(90) ? &iterations : NULL;
    gt_status status;
    if (have_solution && chance(75)) {
        const double scale = pow(10.0, -uniform(0.0, 9.0));
        for (i = 0; i < 5; ++i) q[i] = last_ok_solution.q[i] + (chance(50) ? uniform(-scale, scale) : 0.0);
        guess[0] = last_ok_pose[0];
        guess[1] = last_ok_pose[1];
        guess[2] = last_ok_pose[2];
        guess[3] = last_ok_pose[3];
        guess[4] = last_ok_solution.beta;
        guess[5] = last_ok_pose[4];
        for (i = 0; i < 6; ++i) {
            if (chance(50)) guess[i] += uniform(-0.05, 0.05);
        }
    } else {
        for (i = 0; i < 5; ++i) q[i] = uniform(-1.0, 2.0);
        guess[0] = pose_in[0];
        guess[1] = pose_in[1];
        guess[2] = pose_in[2];
        guess[3] = pose_in[3];
        guess[4] = uniform(-PI, PI);
        guess[5] = pose_in[4];
    }
    if (chance(10)) q[below(5)] = hostile();
    if (chance(10)) guess[below(6)] = hostile();
    if (chance(5)) guess[4] = uniform(-GT_MAX_ANGLE, GT_MAX_ANGLE);
    if (chance(15)) guess_arg = NULL;
    record("gt_fk");
    record_vector("q", q, 5);
    record_vector("guess6", guess_arg, 6);
    status = gt_fk(q, guess_arg, pose6, iterations_arg);
    count(F_FK, status);
    expect_range(status, valid_q(q) && (guess_arg == NULL || valid_pose6(guess)));
    if (!all_finite(pose6, 6)) fail("a non-finite pose (status %d)", status);
    if (iterations_arg != NULL && (iterations < 0 || iterations > GT_FK_MAX_ITERATIONS)) fail("iterations %d", iterations);
    if (status == GT_OK) {
        int link;
        double error;
        for (i = 3; i < 6; ++i) {
            if (!(pose6[i] > -PI && pose6[i] <= PI)) fail("angle %d = %.17g outside (-pi, pi]", i, pose6[i]);
        }
        if (valid_pose6(pose6)) {
            error = worst_link_error(pose6, q, &link);
            note_error(error);
            if (!(error <= LINK_TOLERANCE)) fail("GT_OK with link %s off by %.3g m", gt_link_name(link), error);
        }
    } else if (!all_zero(pose6, 6)) {
        fail("a failed FK left its pose non-zero");
    }
    if (chance(2) && gt_fk(q, guess_arg, NULL, NULL) != GT_INVALID_INPUT) fail("a NULL pose6 not refused");
}

static void fuzz_names(void)
{
    const int value = chance(50) ? below(20) - 5 : (int)(next_u64() & 0xFFFFFFFFu);
    const char *status_name = gt_status_name((gt_status)value), *link_name = gt_link_name(value);
    record("gt_status_name/gt_link_name");
    record_int("value", value);
    ++calls[F_NAMES];
    ++oks[F_NAMES]; /* no status: "ok" is every name returned */
    if (status_name == NULL || link_name == NULL || strlen(status_name) > 32 || strlen(link_name) > 4) fail("a bad name");
}

/* ---------------------------------------------------------------- the batch functions
 *
 * Each call gets n = 0..BATCH_MAX_N rows of hostile input (independent poses as above, a
 * trajectory from the last solved pose with hostile rows in it, one pose repeated a few ulps
 * apart, or mostly hostile values), a thread count of 0, 1, 2, 3, 8, 100, 64..65 or INT_MAX,
 * and NULL for some optional outputs. Its output arrays hold n + 1 rows filled with SENTINEL
 * bytes (row n is a guard: ASan sees reads beyond the inputs, which hold exactly n rows, the
 * guard writes just beyond the outputs). Every row must equal, bit for bit, what the single-pose
 * function gives for it (called on outputs filled the same way, so what neither writes is
 * equal too), every double must be finite, and the guard row untouched. About one call in six
 * is a bad one - a negative n, a negative thread count or a NULL array that may not be NULL -
 * which must return GT_INVALID_INPUT with every output byte still SENTINEL; n == 0 with NULL
 * arrays (and valid threads) is GT_OK.
 *
 * "ok" in the table, for all six: the call returned GT_OK and at least one of its rows is
 * GT_OK (a row solved and compared). A refused call, n == 0, or a batch with no row solved is a
 * call that is not ok; so 0 < ok < calls says that both solved rows and refusals were met. */

#define BATCH_MAX_N 40
#define SENTINEL 0xA5

static long batch_rows, batch_rows_ok, batch_threaded_calls, batch_refused;

typedef enum { BATCH_GOOD, BATCH_BAD_N, BATCH_BAD_THREADS, BATCH_BAD_NULL } batch_case;

static void out_of_memory(void)
{
    printf("fuzz_kinematics: out of memory\n");
    exit(2);
}

/* an input of exactly rows rows (for ASan to see any read beyond them) */
static void *batch_input(int rows, size_t row_size)
{
    void *p = malloc((size_t)rows * row_size);
    if (p == NULL && rows > 0) out_of_memory();
    return p;
}

/* an output of rows + 1 rows (the last a guard), every byte SENTINEL */
static void *batch_output(int rows, size_t row_size)
{
    void *p = malloc((size_t)(rows + 1) * row_size);
    if (p == NULL) out_of_memory();
    memset(p, SENTINEL, (size_t)(rows + 1) * row_size);
    return p;
}

/* bytes of rows from..rows (the guard included) of an output still all SENTINEL */
static void check_untouched(const void *p, int from, int rows, size_t row_size, const char *what)
{
    const unsigned char *bytes = (const unsigned char *)p;
    size_t k;
    if (p == NULL) return;
    for (k = (size_t)from * row_size; k < (size_t)(rows + 1) * row_size; ++k) {
        if (bytes[k] != SENTINEL) fail("%s: byte %lu (row %lu) written", what, (unsigned long)k, (unsigned long)(k / row_size));
    }
}

static int make_batch_rows(void) { return chance(10) ? 0 : 1 + below(BATCH_MAX_N); }

/* 0 or 1 (the caller's thread) in half the calls: a thread costs about 200 us under ASan */
static int make_batch_threads(void)
{
    static const int usual[20] = { 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 3, 3, 3, 8, 8, 100, 100 };
    if (chance(5)) return chance(50) ? GT_BATCH_MAX_THREADS + below(2) : INT_MAX;
    return usual[below(20)];
}

static batch_case make_batch_case(int has_threads)
{
    const int r = below(100);
    if (r < 6) return BATCH_BAD_N;
    if (r < 10 && has_threads) return BATCH_BAD_THREADS;
    if (r < 16) return BATCH_BAD_NULL;
    return BATCH_GOOD;
}

static int make_negative(void)
{
    switch (below(4)) {
    case 0: return -1;
    case 1: return INT_MIN;
    default: return -1 - below(BATCH_MAX_N);
    }
}

/* the arguments of one call: n and threads as passed, which required array is NULL (-1: none),
 * and whether every array is NULL (n == 0 only) */
typedef struct {
    batch_case kind;
    int rows, n, threads, null_which, all_null;
} batch_arguments;

static batch_arguments make_batch_arguments(int has_threads, int n_required)
{
    batch_arguments a;
    a.kind = make_batch_case(has_threads);
    a.threads = a.kind == BATCH_BAD_THREADS ? make_negative() : (has_threads ? make_batch_threads() : 1);
    /* more threads than poses mostly on few poses: under ASan a thread costs about as much as
     * 20 poses (the more at once, the more: their stacks are not reused) */
    a.rows = a.threads > 8 && chance(80) ? below(12) : make_batch_rows();
    if (a.kind == BATCH_BAD_NULL && a.rows == 0) a.rows = 1 + below(BATCH_MAX_N);
    a.n = a.kind == BATCH_BAD_N ? make_negative() : a.rows;
    a.null_which = a.kind == BATCH_BAD_NULL ? below(n_required) : -1;
    a.all_null = a.kind == BATCH_GOOD && a.rows == 0 && chance(50);
    return a;
}

/* the array as passed: NULL when it is the one made NULL, or all are */
static void *batch_arg(const batch_arguments *a, int which, void *array)
{
    return (a->all_null || a->null_which == which) ? NULL : array;
}

static void *optional_arg(const batch_arguments *a, int present, void *array)
{
    return (a->all_null || !present) ? NULL : array;
}

static void record_batch(const char *function, const batch_arguments *a, int row)
{
    record(function);
    record_int("n", a->n);
    record_int("threads", a->threads);
    record_int("NULL array (-1: none)", a->all_null ? 99 : a->null_which);
    if (row >= 0) record_int("row", row);
}

/* the status returned, and the calls / oks of the table */
static void count_batch(int function, const batch_arguments *a, gt_status returned, const gt_status *status)
{
    int i, any = 0;
    ++calls[function];
    if (a->kind != BATCH_GOOD) {
        ++batch_refused;
        if (returned != GT_INVALID_INPUT) fail("status %d (%s) for a bad argument", returned, gt_status_name(returned));
        return;
    }
    if (returned != GT_OK) fail("status %d (%s) for a valid call", returned, gt_status_name(returned));
    for (i = 0; i < a->rows; ++i) {
        ++batch_rows;
        if (status[i] == GT_OK) {
            ++batch_rows_ok;
            any = 1;
        }
    }
    if (any) ++oks[function];
    if (a->threads > 1 && a->rows > 1) ++batch_threaded_calls;
}

static int same_bits(const void *a, const void *b, size_t size) { return memcmp(a, b, size) == 0; }

/* gt_solution field by field (its padding is no output) */
static int same_solution(const gt_solution *a, const gt_solution *b)
{
    return same_bits(&a->beta, &b->beta, sizeof a->beta) && same_bits(a->q, b->q, sizeof a->q) && a->mode == b->mode;
}

static void check_solution_finite(const gt_solution *s)
{
    if (!isfinite(s->beta) || !all_finite(s->q, 5)) fail("a non-finite solution");
}

static void make_batch_poses(double (*p)[5], int n)
{
    double current[5], step[5];
    int i, k;
    const int style = below(4);
    make_pose(current);
    if (style == 1) {
        memcpy(current, last_ok_pose, sizeof current);
        for (k = 0; k < 5; ++k) step[k] = k < 3 ? uniform(-0.02, 0.02) : uniform(-0.01, 0.01);
    }
    for (i = 0; i < n; ++i) {
        switch (style) {
        case 0: make_pose(p[i]); break; /* independent poses, hostile ones among them */
        case 1:                         /* a trajectory, with a hostile row now and then */
            memcpy(p[i], current, sizeof current);
            for (k = 0; k < 5; ++k) current[k] += step[k];
            if (chance(8)) p[i][below(5)] = hostile();
            break;
        case 2: /* one pose, a few ulps apart */
            memcpy(p[i], current, sizeof current);
            if (chance(50)) p[i][below(5)] = perturb(current[below(5)]);
            break;
        default: /* mostly hostile */
            make_pose(p[i]);
            for (k = 0; k < 5; ++k) {
                if (chance(30)) p[i][k] = hostile();
            }
        }
    }
}

static void fuzz_ik_batch(void)
{
    const batch_arguments a = make_batch_arguments(1, 4);
    const int mode = make_mode();
    double (*poses)[5] = batch_input(a.rows, sizeof *poses);
    gt_solution *solutions = batch_output(a.rows, sizeof *solutions);
    gt_status *status = batch_output(a.rows, sizeof *status);
    int *link = batch_output(a.rows, sizeof *link);
    gt_status returned;
    int i;
    make_batch_poses(poses, a.rows);
    record_batch("gt_ik_batch", &a, -1);
    record_int("mode", mode);
    returned = gt_ik_batch((const double (*)[5])batch_arg(&a, 0, poses), a.n, mode, a.threads, batch_arg(&a, 1, solutions),
                           batch_arg(&a, 2, status), batch_arg(&a, 3, link));
    count_batch(F_IK_BATCH, &a, returned, status);
    check_untouched(solutions, a.kind == BATCH_GOOD ? a.rows : 0, a.rows, sizeof *solutions, "solutions");
    check_untouched(status, a.kind == BATCH_GOOD ? a.rows : 0, a.rows, sizeof *status, "status");
    check_untouched(link, a.kind == BATCH_GOOD ? a.rows : 0, a.rows, sizeof *link, "link");
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        gt_solution s;
        int l;
        gt_status st;
        memset(&s, SENTINEL, sizeof s);
        memset(&l, SENTINEL, sizeof l);
        st = gt_ik(poses[i], mode, &s, &l);
        record_batch("gt_ik_batch", &a, i);
        record_int("mode", mode);
        record_vector("poses[row]", poses[i], 5);
        check_solution_finite(&solutions[i]);
        if (st != status[i] || l != link[i] || !same_solution(&s, &solutions[i])) {
            fail("row differs from gt_ik (batch / gt_ik): status %d / %d, link %d / %d, beta %a / %a", status[i], st, link[i], l,
                 solutions[i].beta, s.beta);
        }
    }
    free(poses);
    free(solutions);
    free(status);
    free(link);
}

static void fuzz_ik_all_batch(void)
{
    const batch_arguments a = make_batch_arguments(1, 5);
    double (*poses)[5] = batch_input(a.rows, sizeof *poses);
    gt_solution (*solutions)[GT_MAX_SOLUTIONS] = batch_output(a.rows, sizeof *solutions);
    int *count_out = batch_output(a.rows, sizeof *count_out);
    gt_status *status = batch_output(a.rows, sizeof *status);
    int *link = batch_output(a.rows, sizeof *link);
    const int from = a.kind == BATCH_GOOD ? a.rows : 0;
    gt_status returned;
    int i, k;
    make_batch_poses(poses, a.rows);
    record_batch("gt_ik_all_batch", &a, -1);
    returned = gt_ik_all_batch((const double (*)[5])batch_arg(&a, 0, poses), a.n, a.threads, batch_arg(&a, 1, solutions),
                               batch_arg(&a, 2, count_out), batch_arg(&a, 3, status), batch_arg(&a, 4, link));
    count_batch(F_IK_ALL_BATCH, &a, returned, status);
    check_untouched(solutions, from, a.rows, sizeof *solutions, "solutions");
    check_untouched(count_out, from, a.rows, sizeof *count_out, "count");
    check_untouched(status, from, a.rows, sizeof *status, "status");
    check_untouched(link, from, a.rows, sizeof *link, "link");
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        gt_solution all[GT_MAX_SOLUTIONS];
        int c, l;
        gt_status st;
        memset(all, SENTINEL, sizeof all);
        memset(&c, SENTINEL, sizeof c);
        memset(&l, SENTINEL, sizeof l);
        st = gt_ik_all(poses[i], all, &c, &l);
        record_batch("gt_ik_all_batch", &a, i);
        record_vector("poses[row]", poses[i], 5);
        if (st != status[i] || c != count_out[i] || l != link[i]) {
            fail("row differs from gt_ik_all (batch / gt_ik_all): status %d / %d, count %d / %d, link %d / %d", status[i], st, count_out[i], c,
                 link[i], l);
        }
        for (k = 0; k < GT_MAX_SOLUTIONS; ++k) {
            check_solution_finite(&solutions[i][k]);
            if (!same_solution(&all[k], &solutions[i][k])) fail("solution %d differs from gt_ik_all's", k);
        }
    }
    free(poses);
    free(solutions);
    free(count_out);
    free(status);
    free(link);
}

static void fuzz_ik_track_batch(void)
{
    const batch_arguments a = make_batch_arguments(0, 4);
    const int mode = chance(70) && have_solution ? last_ok_solution.mode : make_mode();
    const double beta_start = make_beta_previous(last_ok_pose);
    double (*poses)[5] = batch_input(a.rows, sizeof *poses), beta;
    gt_solution *solutions = batch_output(a.rows, sizeof *solutions);
    gt_status *status = batch_output(a.rows, sizeof *status);
    int *link = batch_output(a.rows, sizeof *link);
    const int from = a.kind == BATCH_GOOD ? a.rows : 0;
    gt_status returned;
    int i;
    make_batch_poses(poses, a.rows);
    record_batch("gt_ik_track_batch", &a, -1);
    record_int("mode", mode);
    record_vector("beta_start", &beta_start, 1);
    returned = gt_ik_track_batch((const double (*)[5])batch_arg(&a, 0, poses), a.n, mode, beta_start,
                                 batch_arg(&a, 1, solutions), batch_arg(&a, 2, status), batch_arg(&a, 3, link));
    count_batch(F_IK_TRACK_BATCH, &a, returned, status);
    check_untouched(solutions, from, a.rows, sizeof *solutions, "solutions");
    check_untouched(status, from, a.rows, sizeof *status, "status");
    check_untouched(link, from, a.rows, sizeof *link, "link");
    /* the documented order: each pose from the beta of the last one solved before it */
    beta = beta_start;
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        gt_solution s;
        int l;
        gt_status st;
        memset(&s, SENTINEL, sizeof s);
        memset(&l, SENTINEL, sizeof l);
        record_batch("gt_ik_track_batch", &a, i);
        record_int("mode", mode);
        record_vector("poses[row]", poses[i], 5);
        record_vector("beta_previous of the row", &beta, 1);
        st = gt_ik_track(poses[i], mode, beta, &s, &l);
        check_solution_finite(&solutions[i]);
        if (st != status[i] || l != link[i] || !same_solution(&s, &solutions[i])) {
            fail("row differs from gt_ik_track (batch / gt_ik_track): status %d / %d, link %d / %d, beta %a / %a", status[i], st, link[i], l,
                 solutions[i].beta, s.beta);
        }
        if (st == GT_OK) beta = s.beta;
    }
    free(poses);
    free(solutions);
    free(status);
    free(link);
}

/* solutions for poses: their principal IK (what gt_ik_batch gives), some perturbed or hostile */
static void make_batch_solutions(const double (*poses)[5], gt_solution *s, int n)
{
    int i, k;
    for (i = 0; i < n; ++i) {
        if (chance(90)) {
            gt_ik(poses[i], below(8), &s[i], NULL);
        } else {
            s[i].beta = uniform(-PI, PI);
            for (k = 0; k < 5; ++k) s[i].q[k] = uniform(-1.0, 2.0);
            s[i].mode = below(8);
        }
        if (chance(10)) s[i].beta = chance(50) ? perturb(s[i].beta) : hostile();
        if (chance(10)) {
            k = below(5);
            s[i].q[k] = chance(50) ? perturb(s[i].q[k]) : hostile();
        }
    }
}

static void fuzz_jacobians_batch(void)
{
    const batch_arguments a = make_batch_arguments(1, 3);
    const int with5 = chance(80), with6 = chance(80);
    double (*poses)[5] = batch_input(a.rows, sizeof *poses);
    gt_solution *given = batch_input(a.rows, sizeof *given);
    double (*j5)[25] = batch_output(a.rows, sizeof *j5);
    double (*j6)[30] = batch_output(a.rows, sizeof *j6);
    gt_status *status = batch_output(a.rows, sizeof *status);
    const int from = a.kind == BATCH_GOOD ? a.rows : 0;
    gt_status returned;
    int i;
    make_batch_poses(poses, a.rows);
    make_batch_solutions((const double (*)[5])poses, given, a.rows);
    record_batch("gt_jacobians_batch", &a, -1);
    record_int("with j5x5", with5);
    record_int("with j5x6", with6);
    returned = gt_jacobians_batch((const double (*)[5])batch_arg(&a, 0, poses), batch_arg(&a, 1, given), a.n, a.threads,
                                  optional_arg(&a, with5, j5), optional_arg(&a, with6, j6), batch_arg(&a, 2, status));
    count_batch(F_JACOBIANS_BATCH, &a, returned, status);
    check_untouched(j5, with5 ? from : 0, a.rows, sizeof *j5, "j5x5");
    check_untouched(j6, with6 ? from : 0, a.rows, sizeof *j6, "j5x6");
    check_untouched(status, from, a.rows, sizeof *status, "status");
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        double r5[25], r6[30];
        gt_status st;
        memset(r5, SENTINEL, sizeof r5);
        memset(r6, SENTINEL, sizeof r6);
        st = gt_jacobians(poses[i], &given[i], with5 ? r5 : NULL, with6 ? r6 : NULL);
        record_batch("gt_jacobians_batch", &a, i);
        record_vector("poses[row]", poses[i], 5);
        record_vector("solutions[row].beta", &given[i].beta, 1);
        record_vector("solutions[row].q", given[i].q, 5);
        if ((with5 && !all_finite(j5[i], 25)) || (with6 && !all_finite(j6[i], 30))) fail("a non-finite Jacobian");
        if (st != status[i] || (with5 && !same_bits(r5, j5[i], sizeof r5)) || (with6 && !same_bits(r6, j6[i], sizeof r6))) {
            fail("row differs from gt_jacobians (batch / gt_jacobians): status %d / %d", status[i], st);
        }
    }
    free(poses);
    free(given);
    free(j5);
    free(j6);
    free(status);
}

/* actuator positions along a trajectory (the IK of one, or a drift from the last solution),
 * or at random, with hostile values now and then */
static void make_batch_q(double (*q)[5], int n)
{
    const int style = below(3);
    double (*poses)[5] = batch_input(n, sizeof *poses), drift[5];
    int i, k;
    if (style == 0) make_batch_poses(poses, n);
    for (k = 0; k < 5; ++k) drift[k] = uniform(-1e-3, 1e-3);
    for (i = 0; i < n; ++i) {
        if (style == 0) {
            gt_solution s;
            if (gt_ik(poses[i], have_solution ? last_ok_solution.mode : 0, &s, NULL) == GT_OK || i == 0) {
                memcpy(q[i], s.q, sizeof q[i]);
            } else {
                memcpy(q[i], q[i - 1], sizeof q[i]);
            }
        } else if (style == 1) {
            for (k = 0; k < 5; ++k) q[i][k] = (have_solution ? last_ok_solution.q[k] : 1.0) + i * drift[k];
        } else {
            for (k = 0; k < 5; ++k) q[i][k] = uniform(-1.0, 2.0);
        }
        if (chance(8)) q[i][below(5)] = hostile();
    }
    free(poses);
}

static void fuzz_fk_track_batch(void)
{
    const batch_arguments a = make_batch_arguments(0, 3);
    const int with_iterations = chance(80), with_guess = chance(70);
    double (*q)[5] = batch_input(a.rows, sizeof *q), *guess6 = batch_input(6, sizeof(double));
    double (*poses6)[6] = batch_output(a.rows, sizeof *poses6), last[6];
    int *iterations = batch_output(a.rows, sizeof *iterations);
    gt_status *status = batch_output(a.rows, sizeof *status);
    const int from = a.kind == BATCH_GOOD ? a.rows : 0;
    const double *guess;
    gt_status returned;
    int i, k;
    make_batch_q(q, a.rows);
    guess6[0] = last_ok_pose[0];
    guess6[1] = last_ok_pose[1];
    guess6[2] = last_ok_pose[2];
    guess6[3] = last_ok_pose[3];
    guess6[4] = have_solution ? last_ok_solution.beta : 0.0;
    guess6[5] = last_ok_pose[4];
    for (k = 0; k < 6; ++k) {
        if (chance(30)) guess6[k] += uniform(-0.05, 0.05);
    }
    if (chance(10)) guess6[below(6)] = hostile();
    record_batch("gt_fk_track_batch", &a, -1);
    record_vector("guess6", with_guess ? guess6 : NULL, 6);
    returned = gt_fk_track_batch((const double (*)[5])batch_arg(&a, 0, q), a.n, with_guess ? guess6 : NULL,
                                 batch_arg(&a, 1, poses6), optional_arg(&a, with_iterations, iterations),
                                 batch_arg(&a, 2, status));
    count_batch(F_FK_TRACK_BATCH, &a, returned, status);
    check_untouched(poses6, from, a.rows, sizeof *poses6, "poses6");
    check_untouched(iterations, with_iterations ? from : 0, a.rows, sizeof *iterations, "iterations");
    check_untouched(status, from, a.rows, sizeof *status, "status");
    /* the documented order: each q from the pose of the last one solved before it */
    guess = with_guess ? guess6 : NULL;
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        double p6[6];
        int it;
        gt_status st;
        memset(p6, SENTINEL, sizeof p6);
        memset(&it, SENTINEL, sizeof it);
        record_batch("gt_fk_track_batch", &a, i);
        record_vector("q[row]", q[i], 5);
        record_vector("guess6 of the row", guess, 6);
        st = gt_fk(q[i], guess, p6, with_iterations ? &it : NULL);
        if (!all_finite(poses6[i], 6)) fail("a non-finite pose6");
        if (with_iterations && (iterations[i] < 0 || iterations[i] > GT_FK_MAX_ITERATIONS)) fail("iterations %d", iterations[i]);
        if (st != status[i] || !same_bits(p6, poses6[i], sizeof p6) || (with_iterations && it != iterations[i])) {
            fail("row differs from gt_fk (batch / gt_fk): status %d / %d", status[i], st);
        }
        if (st == GT_OK) {
            memcpy(last, p6, sizeof last);
            guess = last;
        }
    }
    free(q);
    free(guess6);
    free(poses6);
    free(iterations);
    free(status);
}

static void fuzz_constraints_batch(void)
{
    const batch_arguments a = make_batch_arguments(1, 3);
    const int with_phi = chance(85), with_dpose = chance(75), with_dq = chance(75);
    double (*poses)[5] = batch_input(a.rows, sizeof *poses);
    double (*poses6)[6] = batch_input(a.rows, sizeof *poses6), (*q)[5] = batch_input(a.rows, sizeof *q);
    double (*phi)[6] = batch_output(a.rows, sizeof *phi), (*dpose)[36] = batch_output(a.rows, sizeof *dpose);
    double (*dq)[30] = batch_output(a.rows, sizeof *dq);
    gt_status *status = batch_output(a.rows, sizeof *status);
    const int from = a.kind == BATCH_GOOD ? a.rows : 0;
    gt_status returned;
    int i, k;
    make_batch_poses(poses, a.rows);
    for (i = 0; i < a.rows; ++i) {
        gt_solution s;
        const int solved = chance(60) && gt_ik(poses[i], below(8), &s, NULL) == GT_OK;
        for (k = 0; k < 3; ++k) poses6[i][k] = poses[i][k];
        poses6[i][3] = poses[i][3];
        poses6[i][4] = solved ? s.beta : (chance(85) ? uniform(-PI, PI) : hostile());
        poses6[i][5] = poses[i][4];
        for (k = 0; k < 5; ++k) q[i][k] = solved ? s.q[k] : (chance(85) ? uniform(-1.0, 2.0) : hostile());
    }
    record_batch("gt_constraints_batch", &a, -1);
    record_int("outputs (phi, dpose, dq)", with_phi * 4 + with_dpose * 2 + with_dq);
    returned = gt_constraints_batch((const double (*)[6])batch_arg(&a, 0, poses6), (const double (*)[5])batch_arg(&a, 1, q),
                                    a.n, a.threads, optional_arg(&a, with_phi, phi), optional_arg(&a, with_dpose, dpose),
                                    optional_arg(&a, with_dq, dq), batch_arg(&a, 2, status));
    count_batch(F_CONSTRAINTS_BATCH, &a, returned, status);
    check_untouched(phi, with_phi ? from : 0, a.rows, sizeof *phi, "phi");
    check_untouched(dpose, with_dpose ? from : 0, a.rows, sizeof *dpose, "dphi_dpose");
    check_untouched(dq, with_dq ? from : 0, a.rows, sizeof *dq, "dphi_dq");
    check_untouched(status, from, a.rows, sizeof *status, "status");
    for (i = 0; a.kind == BATCH_GOOD && i < a.rows; ++i) {
        double r_phi[6], r_dpose[36], r_dq[30];
        gt_status st;
        memset(r_phi, SENTINEL, sizeof r_phi);
        memset(r_dpose, SENTINEL, sizeof r_dpose);
        memset(r_dq, SENTINEL, sizeof r_dq);
        st = gt_constraints(poses6[i], q[i], with_phi ? r_phi : NULL, with_dpose ? r_dpose : NULL, with_dq ? r_dq : NULL);
        record_batch("gt_constraints_batch", &a, i);
        record_vector("poses6[row]", poses6[i], 6);
        record_vector("q[row]", q[i], 5);
        if ((with_phi && !all_finite(phi[i], 6)) || (with_dpose && !all_finite(dpose[i], 36))
            || (with_dq && !all_finite(dq[i], 30))) {
            fail("a non-finite output");
        }
        if (st != status[i] || (with_phi && !same_bits(r_phi, phi[i], sizeof r_phi))
            || (with_dpose && !same_bits(r_dpose, dpose[i], sizeof r_dpose))
            || (with_dq && !same_bits(r_dq, dq[i], sizeof r_dq))) {
            fail("row differs from gt_constraints (batch / gt_constraints): status %d / %d", status[i], st);
        }
    }
    free(poses);
    free(poses6);
    free(q);
    free(phi);
    free(dpose);
    free(dq);
    free(status);
}

static void fuzz_batch(void)
{
    switch (below(6)) {
    case 0: fuzz_ik_batch(); break;
    case 1: fuzz_ik_all_batch(); break;
    case 2: fuzz_ik_track_batch(); break;
    case 3: fuzz_jacobians_batch(); break;
    case 4: fuzz_fk_track_batch(); break;
    default: fuzz_constraints_batch();
    }
}

/* ---------------------------------------------------------------- the planner */

#define MOVES_CAPACITY (GT_PATH_MAX_POINTS + 4)
static double moves[MOVES_CAPACITY][7];
static gt_path path, corrupt;
static int have_path = 0;

static double make_rate(double usual)
{
    switch (below(10)) {
    case 0: return log_uniform(1.0 / GT_PATH_MAX_RATE, GT_PATH_MAX_RATE);
    case 1: return hostile();
    case 2: return chance(50) ? 1.0 / GT_PATH_MAX_RATE : GT_PATH_MAX_RATE;
    case 3: return nextafter(chance(50) ? 1.0 / GT_PATH_MAX_RATE : GT_PATH_MAX_RATE, chance(50) ? 0.0 : INFINITY);
    default: return usual * uniform(0.5, 2.0);
    }
}

static int valid_rate(double x, int zero_allowed)
{
    if (x == 0.0) return zero_allowed;
    return x >= 1.0 / GT_PATH_MAX_RATE && x <= GT_PATH_MAX_RATE;
}

/* clean: no hostile values, and (for the seed's planner) no move that only turns or repeats,
 * with a speed into the first move when the loops need one */
static void make_moves(int n, int clean, int loops, int seed)
{
    int k, c;
    double p[5] = { uniform(0.4, 1.8), uniform(0.7, 0.9), uniform(0.7, 1.1), uniform(-0.2, 0.2), uniform(-0.2, 0.2) };
    const int style = below(4);
    for (k = 0; k < n; ++k) {
        if (k > 0) {
            const int kind = (clean && seed) ? 5 + below(5) : below(10);
            for (c = 0; c < 5; ++c) {
                double step;
                if (kind == 0) step = 0.0;                                         /* a repeat */
                else if (kind == 1) step = chance(50) ? 0.0 : (nextafter(p[c], INFINITY) - p[c]); /* an ulp */
                else if (kind == 2) step = chance(50) ? 0.0 : (chance(50) ? -1.0 : 1.0) * ldexp(1.0, -below(1080));
                else if (kind == 3 && c >= 3) step = 0.0;                          /* no turn */
                else if (kind == 4 && c < 3) step = 0.0;                           /* a turn on the spot */
                else step = (c < 3 ? uniform(-0.3, 0.3) : uniform(-0.2, 0.2)) * (style == 0 ? 1e-6 : 1.0);
                p[c] += step;
            }
        }
        for (c = 0; c < 5; ++c) moves[k][c] = p[c];
        moves[k][5] = (k == 0 && chance(50) && !(clean && loops >= 2)) ? 0.0
                      : (chance(80) || clean ? uniform(10.0, 200.0) : make_rate(50.0));
        moves[k][6] = chance(30) ? 0.0 : (chance(80) ? uniform(0.0, 80.0) : make_rate(60.0));
        if (clean) continue;
        if (chance(3)) moves[k][below(7)] = hostile();
        if (chance(2)) moves[k][below(3)] = (chance(50) ? -1.0 : 1.0) * uniform(0.9, 1.1) * GT_MAX_LENGTH;
        if (chance(2)) moves[k][3 + below(2)] = (chance(50) ? -1.0 : 1.0) * uniform(0.9, 1.1) * GT_MAX_ANGLE;
    }
}

static int valid_moves(int n, int loops)
{
    int k;
    for (k = 0; k < n; ++k) {
        if (!in_range(moves[k], 3, GT_MAX_LENGTH) || !in_range(moves[k] + 3, 2, GT_MAX_ANGLE)) return 0;
        if (!valid_rate(moves[k][5], k == 0 && loops < 2) || !valid_rate(moves[k][6], 1)) return 0;
    }
    return 1;
}

static void record_path_input(const gt_path_options *options, int n_moves, int loops)
{
    record("gt_path_plan");
    record_int("n_moves", n_moves);
    record_int("loops", loops);
    record_int("seed_compatible", options->seed_compatible);
    {
        const double values[4] = { options->ori_speed, options->ori_accel, options->max_accel, options->seed_tstep };
        record_vector("options (ori_speed, ori_accel, max_accel, seed_tstep)", values, 4);
    }
    input.moves = (const double (*)[7])moves;
    input.n_moves_recorded = n_moves < 0 ? 0 : (n_moves > MOVES_CAPACITY ? MOVES_CAPACITY : n_moves);
}

static void check_path_values(const gt_path *p)
{
    int j;
    if (!isfinite(p->total_time) || p->total_time < 0.0) fail("GT_OK with total_time %.17g", p->total_time);
    if (p->seed_compatible) {
        if (p->n_points < 2 || p->n_points > GT_PATH_MAX_POINTS) fail("n_points %d", p->n_points);
        for (j = 0; j < p->n_points; ++j) {
            if (!isfinite(p->tpoint[j]) || !isfinite(p->tzone[j]) || !all_finite(p->tcp[j], 5)) fail("a non-finite table");
        }
        return;
    }
    if (p->n_pieces < 1 || p->n_pieces > GT_PATH_MAX_PIECES) fail("n_pieces %d", p->n_pieces);
    for (j = 0; j < p->n_pieces; ++j) {
        if (!isfinite(p->start_time[j]) || !isfinite(p->duration[j]) || !isfinite(p->blend[j])
            || !all_finite(p->start[j], 5) || !all_finite(p->velocity[j], 5)) {
            fail("GT_OK with a non-finite piece %d", j);
        }
    }
}

static void evaluate_at(const gt_path *p, double t, int must_succeed, int function)
{
    double pose[5] = { 1, 1, 1, 1, 1 }, velocity[5] = { 1, 1, 1, 1, 1 }, acceleration[5] = { 1, 1, 1, 1, 1 };
    int move = -7;
    const int outputs = below(8);
    gt_status status = gt_path_evaluate(p, t, (outputs & 1) ? NULL : pose, (outputs & 2) ? NULL : velocity,
                                        (outputs & 4) ? NULL : acceleration, chance(80) ? &move : NULL);
    count(function, status);
    if (!all_finite(pose, 5) || !all_finite(velocity, 5) || !all_finite(acceleration, 5)) {
        fail("gt_path_evaluate at t = %.17g (%a): a non-finite output, status %d", t, t, status);
    }
    if (!isfinite(t) && status != GT_INVALID_INPUT) fail("gt_path_evaluate accepted t = %g", t);
    if (must_succeed && isfinite(t) && status != GT_OK) {
        fail("gt_path_evaluate refused a planned path at t = %.17g (%a): status %d", t, t, status);
    }
    if (status != GT_OK && ((!(outputs & 1) && !all_zero(pose, 5)) || (!(outputs & 2) && !all_zero(velocity, 5))
                            || (!(outputs & 4) && !all_zero(acceleration, 5)))) {
        fail("a refused evaluation left its outputs non-zero");
    }
}

static void fuzz_path(void)
{
    gt_path_options options = { 0.5, 1.0, 0.5, 0, 0.01 };
    int n_moves, loops, expect_valid, n_points;
    gt_status status;
    const int size_kind = below(40), clean = chance(50);
    n_moves = size_kind == 0 ? below(3) - 1 : (size_kind == 1 ? GT_PATH_MAX_POINTS - 1 + below(4) : 2 + below(10));
    loops = chance(80) ? 1 + below(3) * (chance(50) ? 0 : 1) : (chance(50) ? below(3) - 1 : (chance(50) ? INT_MAX : 50 + below(300)));
    options.seed_compatible = chance(30) ? (chance(90) ? 1 : 2 + below(100)) : 0;
    make_moves(n_moves < 0 ? 0 : (n_moves > MOVES_CAPACITY ? MOVES_CAPACITY : n_moves), clean, loops,
               options.seed_compatible);
    if (!clean && chance(25)) options.ori_speed = make_rate(0.5);
    if (!clean && chance(25)) options.ori_accel = make_rate(1.0);
    if (!clean && chance(25)) options.max_accel = make_rate(0.5);
    if (chance(20)) options.seed_tstep = chance(50) ? 0.0 : (chance(50) ? make_rate(0.01) : -make_rate(0.01));
    record_path_input(&options, n_moves, loops);
    status = gt_path_plan((const double (*)[7])moves, n_moves, loops, &options, &path);
    count(F_PLAN, status);
    n_points = (n_moves >= 2 && loops >= 1 && loops <= GT_PATH_MAX_POINTS) ? n_moves * loops + (loops >= 2) : 0;
    expect_valid = n_moves >= 2 && loops >= 1 && valid_rate(options.ori_speed, 0) && valid_rate(options.ori_accel, 0)
                   && valid_rate(options.max_accel, 0) && n_points <= GT_PATH_MAX_POINTS && n_moves <= GT_PATH_MAX_POINTS
                   && valid_moves(n_moves, loops)
                   && (!options.seed_compatible || (options.seed_tstep >= 0.0 && options.seed_tstep <= GT_PATH_MAX_RATE));
    if (FUZZ_RANGE_CHECK && !expect_valid && status == GT_OK) fail("GT_OK for a path beyond the documented range");
    if (status == GT_TOO_MANY_POINTS && n_points <= GT_PATH_MAX_POINTS && n_moves >= 2 && loops >= 1 && loops <= GT_PATH_MAX_POINTS) {
        fail("GT_TOO_MANY_POINTS for %d points", n_points);
    }
    if (status == GT_OK) {
        int j, k;
        check_path_values(&path);
        have_path = 1;
        for (k = 0; k < 12; ++k) evaluate_at(&path, uniform(-1.0, path.total_time + 1.0), 1, F_EVALUATE);
        evaluate_at(&path, 0.0, 1, F_EVALUATE);
        evaluate_at(&path, path.total_time, 1, F_EVALUATE);
        evaluate_at(&path, perturb(path.total_time), 1, F_EVALUATE);
        evaluate_at(&path, hostile(), 1, F_EVALUATE);
        for (j = 0; !path.seed_compatible && j + 1 < path.n_pieces; j += 1 + below(3)) {
            const double tau = path.start_time[j + 1], h = path.blend[j];
            evaluate_at(&path, tau, 1, F_EVALUATE);
            evaluate_at(&path, perturb(tau - h), 1, F_EVALUATE);
            evaluate_at(&path, perturb(tau + h), 1, F_EVALUATE);
        }
        for (j = 0; path.seed_compatible && j < path.n_points; j += 1 + below(3)) {
            evaluate_at(&path, perturb(path.tpoint[j]), 1, F_EVALUATE);
            evaluate_at(&path, path.tpoint[j] + path.tzone[j] + path.seed_tstep * uniform(0.0, 1.0), 1, F_EVALUATE);
        }
    }
    if (chance(3)) {
        record_path_input(&options, n_moves, loops);
        if (gt_path_plan(NULL, n_moves, loops, &options, &path) != GT_INVALID_INPUT
            || gt_path_plan((const double (*)[7])moves, n_moves, loops, NULL, &path) != GT_INVALID_INPUT
            || gt_path_plan((const double (*)[7])moves, n_moves, loops, &options, NULL) != GT_INVALID_INPUT) {
            fail("a NULL argument not refused");
        }
        have_path = 0;
        if (gt_path_evaluate(NULL, 0.5, NULL, NULL, NULL, NULL) != GT_INVALID_INPUT) fail("a NULL path not refused");
    }
}

/* A planned path with some of its bytes or fields overwritten: gt_path_evaluate may refuse
 * it, but reads nothing outside it (ASan) and writes nothing non-finite. */
static void fuzz_corrupt_path(void)
{
    int k, n;
    if (!have_path) return;
    corrupt = path;
    n = 1 + below(6);
    for (k = 0; k < n; ++k) {
        switch (below(8)) {
        case 0: corrupt.n_pieces = chance(50) ? below(GT_PATH_MAX_PIECES + 10) - 5 : (int)next_u64(); break;
        case 1: corrupt.n_points = chance(50) ? below(GT_PATH_MAX_POINTS + 10) - 5 : (int)next_u64(); break;
        case 2: corrupt.n_moves = below(10) - 5; break;
        case 3: corrupt.seed_compatible = below(3); break;
        case 4: corrupt.total_time = hostile(); break;
        case 5: corrupt.start_time[below(GT_PATH_MAX_PIECES)] = hostile(); break;
        case 6: corrupt.blend[below(GT_PATH_MAX_PIECES)] = hostile(); break;
        default: {
            unsigned char *bytes = (unsigned char *)&corrupt;
            bytes[next_u64() % sizeof corrupt] = (unsigned char)next_u64();
        }
        }
    }
    record("gt_path_evaluate (corrupted path)");
    for (k = 0; k < 8; ++k) {
        const double t = chance(80) ? uniform(-1.0, path.total_time + 1.0) : hostile();
        record_vector("t", &t, 1);
        evaluate_at(&corrupt, t, 0, F_CORRUPT);
        input.n_vectors = 0;
    }
}

/* ---------------------------------------------------------------- main */

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    long count_limit = 20000, total = 0;
    double seconds = 0.0, start;
    unsigned long long seed = 1;
    int arg = 1, f;
    if (arg < argc && strcmp(argv[arg], "--seconds") == 0 && arg + 1 < argc) {
        seconds = atof(argv[arg + 1]);
        count_limit = -1;
        arg += 2;
    } else if (arg < argc) {
        count_limit = atol(argv[arg++]);
    }
    if (arg < argc) seed = strtoull(argv[arg], NULL, 10);
    rng_state = seed;
    start = seconds_now();
    for (iteration = 0; count_limit < 0 || iteration < count_limit; ++iteration) {
        double pose[5];
        if (count_limit < 0 && (iteration & 255) == 0 && seconds_now() - start >= seconds) break;
        make_pose(pose);
        fuzz_ik(pose);
        if (chance(50)) fuzz_ik_all(pose);
        fuzz_ik_track(pose);
        if (chance(50)) fuzz_beta_roots(pose);
        fuzz_jacobians(pose);
        fuzz_constraints(pose);
        if (chance(50)) fuzz_fk(pose);
        fuzz_names();
        if (chance(10)) fuzz_path();
        if (chance(3)) fuzz_corrupt_path();
        if (below(20) == 0) fuzz_batch(); /* one call in 20 iterations: the run's time stays about the same */
    }
    for (f = 0; f < N_FUNCTIONS; ++f) total += calls[f];
    printf("fuzz_kinematics: %ld iterations (seed %llu) in %.1f s, %ld calls, no failure; worst link error of an ok "
           "answer %.2g m\n", iteration, seed, seconds_now() - start, total, worst_error);
    for (f = 0; f < N_FUNCTIONS; ++f) printf("  %-36s %10ld calls %10ld ok\n", function_names[f], calls[f], oks[f]);
    printf("batch functions: %ld rows compared bit for bit with the single-pose functions (%ld ok), %ld calls on more "
           "than one thread, %ld bad arguments refused\n", batch_rows, batch_rows_ok, batch_threaded_calls, batch_refused);
    return 0;
}
