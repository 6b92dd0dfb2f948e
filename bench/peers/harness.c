/*
 * bench/peers.py's C harness: this project's C entry points and kernels beside the peers'
 * (seed.c, seed_gsl.c, casadi_newton.c) on the poses of the file given, all at mode 000.
 * seed_gsl.c's entries are built with -DBENCH_HAVE_GSL only (where GSL is installed).
 *
 * First every peer is checked to give our answers to 1e-9 (beta and q; Jacobian entries
 * relative to max(1, |entry|)); the first that does not is named and the run stops (exit 1).
 * Then each of REPEATS repeats runs every entry once over all poses, in turn, so a slow spell
 * of the machine falls on all alike, each timed with the thread's CPU clock. Prints JSON: per
 * entry its ns per unit (a pose; an operation for the multiply-add loop) in each repeat, in
 * order (so that entries can be compared repeat by repeat), and each peer's largest deviation
 * from ours.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "gantrytau.h"
#include "gantrytau_kernels.h"
#include "peers.h"

#define REPEATS 21
#define TOLERANCE 1e-9
#define KERNEL_ROW 64          /* doubles of one kernel call's outputs (the largest has 61) */
#define KERNEL_ROWS 8          /* kernel outputs go to these rows in turn, all in the L1 cache */
#define MULTIPLY_ADD_STEPS 200000

/* the pose, and the pose 1 ms before it at 50 mm/s along a line (tracking starts there) */
typedef struct {
    double pose[5], previous[5];
} bench_pose;

static bench_pose *poses;
static int n_poses;
static gt_solution *solution, *before; /* gt_ik at each pose and at the pose before it */
static double (*trig)[9];              /* the kernels' pose input at each solution */
static double (*arm3)[GT_ARM3_COEFFICIENTS_SIZE]; /* links D and E in beta at each pose */
static double (*w_coefficients)[9];    /* c0..c8 of P(W) at each pose (the seed's, expanded) */
double kernel_rows[KERNEL_ROWS][KERNEL_ROW]; /* not static: for all gcc knows, it is read, so no output is dead code */
static const double right_hand[3] = { -1.0, -1.0, -1.0 };
static volatile double sink;
static long solutions_compared; /* gt_ik_all's solutions over all poses, each checked against each peer's */
static volatile double multiply_add_factor = 0.999, multiply_add_term = 1e-3;

/* ---------------------------------------------------------------- the entries */

static double run_gt_ik(void)
{
    gt_solution s;
    int i, link;
    for (i = 0; i < n_poses; ++i) {
        gt_ik(poses[i].pose, 0, &s, &link);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_gt_ik_all(void)
{
    gt_solution all[GT_MAX_SOLUTIONS];
    int i, count, link;
    for (i = 0; i < n_poses; ++i) {
        gt_ik_all(poses[i].pose, all, &count, &link);
        sink = all[0].q[0];
    }
    return n_poses;
}

static double run_gt_ik_track(void)
{
    gt_solution s;
    int i, link;
    for (i = 0; i < n_poses; ++i) {
        gt_ik_track(poses[i].pose, 0, before[i].beta, &s, &link);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_gt_jacobians_5x5(void)
{
    double j5[25];
    int i;
    for (i = 0; i < n_poses; ++i) {
        gt_jacobians(poses[i].pose, &solution[i], j5, NULL);
        sink = j5[0];
    }
    return n_poses;
}

static double run_gt_jacobians_5x5_5x6(void)
{
    double j5[25], j6[30];
    int i;
    for (i = 0; i < n_poses; ++i) {
        gt_jacobians(poses[i].pose, &solution[i], j5, j6);
        sink = j5[0] + j6[0];
    }
    return n_poses;
}

/* the same without the limits (unlimited.c) */
static double run_gt_ik_unlimited(void)
{
    gt_solution s;
    int i, link;
    for (i = 0; i < n_poses; ++i) {
        gt_unlimited_ik(poses[i].pose, 0, &s, &link);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_gt_ik_all_unlimited(void)
{
    gt_solution all[GT_MAX_SOLUTIONS];
    int i, count, link;
    for (i = 0; i < n_poses; ++i) {
        gt_unlimited_ik_all(poses[i].pose, all, &count, &link);
        sink = all[0].q[0];
    }
    return n_poses;
}

static double run_gt_ik_track_unlimited(void)
{
    gt_solution s;
    int i, link;
    for (i = 0; i < n_poses; ++i) {
        gt_unlimited_ik_track(poses[i].pose, 0, before[i].beta, &s, &link);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_gt_limit_margins(void)
{
    double margins[GT_LIMIT_COUNT];
    int i;
    for (i = 0; i < n_poses; ++i) {
        gt_limit_margins(poses[i].pose, &solution[i], margins, NULL);
        sink = margins[0];
    }
    return n_poses;
}

/* forward kinematics from the pose before (and its beta) */
static void previous_pose6(int i, double guess6[6])
{
    const double *p = poses[i].previous;
    guess6[0] = p[0];
    guess6[1] = p[1];
    guess6[2] = p[2];
    guess6[3] = p[3];
    guess6[4] = before[i].beta;
    guess6[5] = p[4];
}

static double run_gt_fk_warm(void)
{
    double guess6[6], pose6[6];
    int i, iterations;
    for (i = 0; i < n_poses; ++i) {
        previous_pose6(i, guess6);
        gt_fk(solution[i].q, guess6, pose6, &iterations);
        sink = pose6[0];
    }
    return n_poses;
}

static double run_seed_ik(void)
{
    gt_solution s;
    int i;
    for (i = 0; i < n_poses; ++i) {
        seed_ik(poses[i].pose, 0, &s);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_seed_ik_all(void)
{
    gt_solution all[GT_MAX_SOLUTIONS];
    int i, count;
    for (i = 0; i < n_poses; ++i) {
        seed_ik_all(poses[i].pose, all, &count);
        sink = all[0].q[0];
    }
    return n_poses;
}

#ifdef BENCH_HAVE_GSL
static double run_seed_gsl_ik(void)
{
    gt_solution s;
    int i;
    for (i = 0; i < n_poses; ++i) {
        seed_gsl_ik(poses[i].pose, 0, &s);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_seed_gsl_ik_all(void)
{
    gt_solution all[GT_MAX_SOLUTIONS];
    int i, count;
    for (i = 0; i < n_poses; ++i) {
        seed_gsl_ik_all(poses[i].pose, all, &count);
        sink = all[0].q[0];
    }
    return n_poses;
}
#endif

/* The steps of the IK apart: P(W)'s real roots from its coefficients by each peer's solver, and
 * ours from the pose (the coefficients, the roots, each polished with its q3) */
static double run_seed_roots(void)
{
    double w[8];
    int i;
    for (i = 0; i < n_poses; ++i) sink = seed_real_roots(w_coefficients[i], w) > 0 ? w[0] : 0.0;
    return n_poses;
}

#ifdef BENCH_HAVE_GSL
static double run_seed_gsl_roots(void)
{
    double w[8];
    int i;
    for (i = 0; i < n_poses; ++i) sink = seed_gsl_real_roots(w_coefficients[i], w) > 0 ? w[0] : 0.0;
    return n_poses;
}
#endif

static double run_gt_beta_roots(void)
{
    double beta[GT_MAX_BETA_ROOTS], q3[GT_MAX_BETA_ROOTS];
    int i, count;
    for (i = 0; i < n_poses; ++i) {
        gt_beta_roots(poses[i].pose, beta, q3, &count);
        sink = beta[0];
    }
    return n_poses;
}

static double run_casadi_track(void)
{
    gt_solution s;
    int i;
    for (i = 0; i < n_poses; ++i) {
        casadi_track(poses[i].pose, 0, before[i].beta, before[i].q[2], &s);
        sink = s.q[0];
    }
    return n_poses;
}

static double run_casadi_j5x5(void)
{
    double j5[25];
    int i;
    for (i = 0; i < n_poses; ++i) {
        casadi_jacobians(poses[i].pose, solution[i].beta, right_hand, j5, NULL);
        sink = j5[0];
    }
    return n_poses;
}

static double run_casadi_j5x5_j5x6(void)
{
    double j5[25], j6[30];
    int i;
    for (i = 0; i < n_poses; ++i) {
        casadi_jacobians(poses[i].pose, solution[i].beta, right_hand, j5, j6);
        sink = j5[0] + j6[0];
    }
    return n_poses;
}

/* The kernels alone, on the solution's pose (ours are inlined here as in the library). */
static double run_kernel_w_poly_coefficients(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_w_poly_coefficients(trig[i], kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_kernel_arm3_coefficients(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_arm3_coefficients(trig[i], kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

/* As a polish uses it: several betas per pose's coefficients (this beta and the next poses'),
 * so that the time is the 32-op kernel's rather than a cache miss per call on arm3[] */
static double run_kernel_arm3_equations(void)
{
    int i, j;
    for (i = 0; i < n_poses; ++i) {
        for (j = 0; j < 4; ++j) {
            gt_kernel_arm3_equations(arm3[i], &trig[(i + j) % n_poses][GT_POSE_CB], kernel_rows[(i + j) % KERNEL_ROWS]);
        }
    }
    return 4.0 * n_poses;
}

static double run_kernel_actuators(void)
{
    static const double signs[2] = { -1.0, -1.0 };
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_actuators(trig[i], signs, &solution[i].q[2], kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_kernel_jacobians(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_jacobians(trig[i], solution[i].q, kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_kernel_constraints(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_constraints(trig[i], solution[i].q, kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_kernel_constraints_dq(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_constraints_dq(trig[i], solution[i].q, kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_kernel_joints(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) gt_kernel_joints(trig[i], solution[i].q, kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

static double run_seed_coefficients(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) seed_coefficients(trig[i], kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}

#ifdef BENCH_HAVE_GSL
static double run_seed_cse_coefficients(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) seed_cse_coefficients(trig[i], kernel_rows[i % KERNEL_ROWS]);
    return n_poses;
}
#endif

static double run_casadi_de_residual(void)
{
    int i;
    for (i = 0; i < n_poses; ++i) {
        double *out = kernel_rows[i % KERNEL_ROWS];
        casadi_de_residual_at(poses[i].pose, solution[i].beta, solution[i].q[2], out, out + 2);
    }
    return n_poses;
}

static double run_casadi_actuators(void)
{
    static const double signs[2] = { -1.0, -1.0 };
    int i;
    for (i = 0; i < n_poses; ++i) {
        casadi_actuators_at(poses[i].pose, solution[i].beta, solution[i].q[2], signs, kernel_rows[i % KERNEL_ROWS]);
    }
    return n_poses;
}

/* The machine's pace for such code: 10 independent chains of a multiply and an add (2
 * operations), compiled as the kernels are (gcc -O2, no -mfma: no fused instruction). */
static double run_multiply_add(void)
{
    const double x = multiply_add_factor, y = multiply_add_term;
    double a0 = 0.0, a1 = 0.1, a2 = 0.2, a3 = 0.3, a4 = 0.4, a5 = 0.5, a6 = 0.6, a7 = 0.7, a8 = 0.8, a9 = 0.9;
    long k;
    for (k = 0; k < MULTIPLY_ADD_STEPS; ++k) {
        a0 = a0 * x + y;
        a1 = a1 * x + y;
        a2 = a2 * x + y;
        a3 = a3 * x + y;
        a4 = a4 * x + y;
        a5 = a5 * x + y;
        a6 = a6 * x + y;
        a7 = a7 * x + y;
        a8 = a8 * x + y;
        a9 = a9 * x + y;
    }
    sink = a0 + a1 + a2 + a3 + a4 + a5 + a6 + a7 + a8 + a9;
    return 20.0 * MULTIPLY_ADD_STEPS;
}

typedef struct {
    const char *name;
    double (*run)(void); /* returns the units done: poses, or operations */
} bench_entry;

static const bench_entry entries[] = {
    { "gt_ik", run_gt_ik },
    { "gt_ik_all", run_gt_ik_all },
    { "gt_ik_track", run_gt_ik_track },
    { "gt_jacobians_5x5", run_gt_jacobians_5x5 },
    { "gt_jacobians_5x5_5x6", run_gt_jacobians_5x5_5x6 },
    { "gt_fk_warm", run_gt_fk_warm },
    { "gt_ik_unlimited", run_gt_ik_unlimited },
    { "gt_ik_all_unlimited", run_gt_ik_all_unlimited },
    { "gt_ik_track_unlimited", run_gt_ik_track_unlimited },
    { "gt_limit_margins", run_gt_limit_margins },
    { "seed_ik", run_seed_ik },
    { "seed_ik_all", run_seed_ik_all },
#ifdef BENCH_HAVE_GSL
    { "seed_gsl_ik", run_seed_gsl_ik },
    { "seed_gsl_ik_all", run_seed_gsl_ik_all },
    { "seed_gsl_roots", run_seed_gsl_roots },
    { "seed_cse_coefficients", run_seed_cse_coefficients },
#endif
    { "seed_roots", run_seed_roots },
    { "gt_beta_roots", run_gt_beta_roots },
    { "casadi_track", run_casadi_track },
    { "casadi_j5x5", run_casadi_j5x5 },
    { "casadi_j5x5_j5x6", run_casadi_j5x5_j5x6 },
    { "kernel_w_poly_coefficients", run_kernel_w_poly_coefficients },
    { "kernel_arm3_coefficients", run_kernel_arm3_coefficients },
    { "kernel_arm3_equations", run_kernel_arm3_equations },
    { "kernel_actuators", run_kernel_actuators },
    { "kernel_jacobians", run_kernel_jacobians },
    { "kernel_constraints", run_kernel_constraints },
    { "kernel_constraints_dq", run_kernel_constraints_dq },
    { "kernel_joints", run_kernel_joints },
    { "seed_coefficients", run_seed_coefficients },
    { "casadi_de_residual", run_casadi_de_residual },
    { "casadi_actuators", run_casadi_actuators },
    { "multiply_add_loop", run_multiply_add },
};
#define N_ENTRIES ((int)(sizeof entries / sizeof entries[0]))

/* ---------------------------------------------------------------- the checks */

typedef struct {
    const char *name;
    double worst;
} deviation;

static deviation deviations[] = {
    { "seed_ik", 0.0 }, { "seed_ik_all", 0.0 }, { "casadi_track", 0.0 }, { "casadi_j5x5", 0.0 },
    { "casadi_j5x5_j5x6", 0.0 }, { "gt_ik_track", 0.0 }, { "gt_fk_warm", 0.0 },
#ifdef BENCH_HAVE_GSL
    { "seed_gsl_ik", 0.0 }, { "seed_gsl_ik_all", 0.0 },
#endif
};
enum { SEED_IK, SEED_IK_ALL, CASADI_TRACK, CASADI_J5X5, CASADI_J5X5_J5X6, GT_IK_TRACK, GT_FK_WARM,
#ifdef BENCH_HAVE_GSL
       SEED_GSL_IK, SEED_GSL_IK_ALL,
#endif
       N_CHECKS };

/* the run stops at the first answer off by more than TOLERANCE */
static void agree(int check, int i, double off)
{
    const double *p = poses[i].pose;
    if (!(off <= TOLERANCE)) {
        fprintf(stderr, "%s differs from ours by %.3g (more than %g) at pose %d (%.6f, %.6f, %.6f, %.6f, %.6f)\n",
                deviations[check].name, off, TOLERANCE, i, p[0], p[1], p[2], p[3], p[4]);
        exit(1);
    }
    if (off > deviations[check].worst) deviations[check].worst = off;
}

static double solution_off(const gt_solution *ours, const gt_solution *theirs)
{
    double off = fabs(ours->beta - theirs->beta);
    int k;
    if (ours->mode != theirs->mode) return INFINITY;
    for (k = 0; k < 5; ++k) off = fmax(off, fabs(ours->q[k] - theirs->q[k]));
    return off;
}

/* ours row-major, theirs column-major (CasADi's dense layout) */
static double matrix_off(const double *ours, const double *theirs, int rows, int columns)
{
    double off = 0.0;
    int r, c;
    for (r = 0; r < rows; ++r) {
        for (c = 0; c < columns; ++c) {
            const double a = ours[r * columns + c];
            off = fmax(off, fabs(a - theirs[c * rows + r]) / fmax(1.0, fabs(a)));
        }
    }
    return off;
}

/* every solution of a peer against gt_ik_all's, in the same order (both sort by beta) */
static double all_off(const gt_solution *ours, int n_ours, const gt_solution *theirs, int n_theirs)
{
    double off = n_ours == n_theirs ? 0.0 : INFINITY;
    int k;
    for (k = 0; k < n_ours && k < n_theirs; ++k) off = fmax(off, solution_off(&ours[k], &theirs[k]));
    return off;
}

static void check_ik(int i)
{
    gt_solution s, ours[GT_MAX_SOLUTIONS], theirs[GT_MAX_SOLUTIONS];
    int n_ours, n_theirs, link;
    agree(SEED_IK, i, seed_ik(poses[i].pose, 0, &s) ? solution_off(&solution[i], &s) : INFINITY);
    gt_ik_all(poses[i].pose, ours, &n_ours, &link);
    solutions_compared += n_ours;
    seed_ik_all(poses[i].pose, theirs, &n_theirs);
    agree(SEED_IK_ALL, i, all_off(ours, n_ours, theirs, n_theirs));
#ifdef BENCH_HAVE_GSL
    agree(SEED_GSL_IK, i, seed_gsl_ik(poses[i].pose, 0, &s) ? solution_off(&solution[i], &s) : INFINITY);
    seed_gsl_ik_all(poses[i].pose, theirs, &n_theirs);
    agree(SEED_GSL_IK_ALL, i, all_off(ours, n_ours, theirs, n_theirs));
#endif
}

static void check_tracking(int i)
{
    gt_solution s;
    double guess6[6], pose6[6], off;
    int k, link, iterations;
    gt_ik_track(poses[i].pose, 0, before[i].beta, &s, &link);
    agree(GT_IK_TRACK, i, solution_off(&solution[i], &s));
    agree(CASADI_TRACK, i, casadi_track(poses[i].pose, 0, before[i].beta, before[i].q[2], &s)
                               ? solution_off(&solution[i], &s) : INFINITY);
    /* forward kinematics must give back the pose and its beta */
    previous_pose6(i, guess6);
    off = gt_fk(solution[i].q, guess6, pose6, &iterations) == GT_OK ? fabs(pose6[4] - solution[i].beta) : INFINITY;
    for (k = 0; k < 5; ++k) off = fmax(off, fabs(pose6[k < 4 ? k : 5] - poses[i].pose[k]));
    agree(GT_FK_WARM, i, off);
}

static void check_jacobians(int i)
{
    double ours5[25], ours6[30], theirs5[25], theirs6[30];
    gt_jacobians(poses[i].pose, &solution[i], ours5, ours6);
    casadi_jacobians(poses[i].pose, solution[i].beta, right_hand, theirs5, NULL);
    agree(CASADI_J5X5, i, matrix_off(ours5, theirs5, 5, 5));
    casadi_jacobians(poses[i].pose, solution[i].beta, right_hand, theirs5, theirs6);
    agree(CASADI_J5X5_J5X6, i, fmax(matrix_off(ours5, theirs5, 5, 5), matrix_off(ours6, theirs6, 5, 6)));
}

/* ---------------------------------------------------------------- set-up and timing */

static void fail(const char *message)
{
    fprintf(stderr, "%s\n", message);
    exit(1);
}

static void read_poses(const char *file)
{
    FILE *f = fopen(file, "rb");
    long size;
    if (f == NULL || fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) <= 0) fail("cannot read the poses file");
    rewind(f);
    n_poses = (int)(size / (long)sizeof(bench_pose));
    poses = malloc((size_t)n_poses * sizeof *poses);
    if (poses == NULL || fread(poses, sizeof *poses, (size_t)n_poses, f) != (size_t)n_poses) fail("short poses file");
    fclose(f);
}

/* our principal solutions (the answers every peer must give) and the kernels' inputs there */
static void solve_poses(void)
{
    int i, link;
    solution = malloc((size_t)n_poses * sizeof *solution);
    before = malloc((size_t)n_poses * sizeof *before);
    trig = malloc((size_t)n_poses * sizeof *trig);
    arm3 = malloc((size_t)n_poses * sizeof *arm3);
    w_coefficients = malloc((size_t)n_poses * sizeof *w_coefficients);
    if (solution == NULL || before == NULL || trig == NULL || arm3 == NULL || w_coefficients == NULL) {
        fail("out of memory");
    }
    for (i = 0; i < n_poses; ++i) {
        const double *p = poses[i].pose;
        if (gt_ik(p, 0, &solution[i], &link) != GT_OK || gt_ik(poses[i].previous, 0, &before[i], &link) != GT_OK) {
            fail("a pose of the poses file has no principal solution");
        }
        trig[i][GT_POSE_X] = p[0];
        trig[i][GT_POSE_Y] = p[1];
        trig[i][GT_POSE_Z] = p[2];
        trig[i][GT_POSE_CA] = cos(p[3]);
        trig[i][GT_POSE_SA] = sin(p[3]);
        trig[i][GT_POSE_CG] = cos(p[4]);
        trig[i][GT_POSE_SG] = sin(p[4]);
        trig[i][GT_POSE_CB] = cos(solution[i].beta);
        trig[i][GT_POSE_SB] = sin(solution[i].beta);
        gt_kernel_arm3_coefficients(trig[i], arm3[i]);
        seed_coefficients(trig[i], w_coefficients[i]);
    }
}

static double cpu_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    static double times[N_ENTRIES][REPEATS];
    int i, e, r;
    if (argc != 2) fail("usage: harness POSES_FILE");
    if (!casadi_ready()) fail("a CasADi function needs more work space than casadi_newton.c has");
#ifdef BENCH_HAVE_GSL
    if (!seed_gsl_ready()) fail("GSL's polynomial workspace cannot be allocated");
#endif
    read_poses(argv[1]);
    solve_poses();
    for (i = 0; i < n_poses; ++i) {
        check_ik(i);
        check_tracking(i);
        check_jacobians(i);
    }
    for (r = 0; r < REPEATS; ++r) {
        for (e = 0; e < N_ENTRIES; ++e) {
            const double start = cpu_ns();
            const double units = entries[e].run();
            times[e][r] = (cpu_ns() - start) / units;
        }
    }
    printf("{\"poses\": %d, \"repeats\": %d, \"tolerance\": %g, \"solutions_compared\": %ld,\n \"deviations\": {",
           n_poses, REPEATS, TOLERANCE, solutions_compared);
    for (i = 0; i < N_CHECKS; ++i) printf("%s\"%s\": %.3e", i ? ", " : "", deviations[i].name, deviations[i].worst);
    printf("},\n \"entries\": {\n");
    for (e = 0; e < N_ENTRIES; ++e) {
        printf("  \"%s\": [", entries[e].name);
        for (r = 0; r < REPEATS; ++r) printf("%s%.6g", r ? ", " : "", times[e][r]);
        printf("]%s\n", e + 1 < N_ENTRIES ? "," : "");
    }
    printf(" }\n}\n");
    return 0;
}
