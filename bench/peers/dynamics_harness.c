/*
 * bench/dynamics_bench.py's C harness (issue 28 item 8): the library's inverse dynamics beside
 * CasADi's generated C of an independent derivation (bench/dynamics_reference.py: Lagrange's
 * equations of the bodies' energies by AD), on the motions of the file given (pose5, rates5,
 * accels5 per row), mode 000, the same inertial parameters, tube lengths and gravity for both,
 * passed as arguments.
 *
 * The CasADi peer at an IK solution (z from gt_ik, as gt_inverse_dynamics_at has it): its
 * generated dPhi/dz, curvature and tau_z, around them dense LU with partial pivoting (the 6x6
 * for S and z'', the 5x5 of J5x5^T): the library's linear algebra before it took Phi_dep's
 * sparsity and Lagrange's multipliers (runtime/c/gantrytau_dynamics.inc), so the difference is
 * the generated code and that algebra; the kernels are also timed alone. First every motion's CasADi forces are checked against
 * gt_inverse_dynamics_at's to 1e-9 relative (the run stops, naming the motion, if not); then
 * each of REPEATS repeats runs every entry once over all motions, in turn, timed with the
 * thread's CPU clock. Prints JSON: per entry its ns per motion in each repeat.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gantrytau.h"
#include "gantrytau_dynamics_kernels.h"
#include "casadi_dynamics.h"
#include "peers.h"

#define REPEATS 21
#define TOLERANCE 1e-9
#define WORK 4096

/* not static, not const: as a caller's run-time values, never folded into the code (a kernel
 * inlined here could otherwise be specialised to them) */
double inertial[21] = { 11, 10, 14, 1.2, 1.0, 1.2, 1.2, 0.8, 0.5, 0.8, 0.5, 4.5, 0, 0, -0.18, 0.0372, 0.0372, 0.02, 0, 0, 0 };
double tubes[4] = { 0.7, 0.6, 0.7, 0.6 };
double gravity[3] = { 0.0, 0.0, -9.81 };
static const int independent[5] = { 0, 1, 2, 3, 5 }, dependent[6] = { 4, 6, 7, 8, 9, 10 };

typedef struct {
    double pose[5], rates[5], accels[5];
} motion;

static motion *motions;
static int n_motions;
static gt_solution *solution;
static double (*trig)[9], (*z_dot)[11], (*z_ddot)[11]; /* at each solution, for the kernels alone */
static volatile double sink;
/* not static: for all gcc knows it is read, so no kernel output is dead code */
double kernel_out[GT_TREE_FORCES_SIZE];
static casadi_int iwork[WORK];
static casadi_real work[WORK];

static void fail(const char *message)
{
    fprintf(stderr, "dynamics_harness: %s\n", message);
    exit(1);
}

static double cpu_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

/* ---------------------------------------------------------------- CasADi's peer */

/* runtime/c/gantrytau_dynamics.inc's gt_lu_factor and gt_lu_solve as they were, copied
 * (GT_SINGULAR_DETERMINANT from the dynamics kernels' header) */
static inline int lu_factor(double *a, int n, int perm[6], double inverse[6])
{
    int i, j, k;
    for (k = 0; k < n; ++k) {
        int p = k;
        double best = fabs(a[k * n + k]);
        for (i = k + 1; i < n; ++i) {
            const double size = fabs(a[i * n + k]);
            if (size > best) {
                best = size;
                p = i;
            }
        }
        if (!(best > GT_SINGULAR_DETERMINANT)) return 0;
        perm[k] = p;
        if (p != k) {
            for (j = 0; j < n; ++j) {
                const double t = a[k * n + j];
                a[k * n + j] = a[p * n + j];
                a[p * n + j] = t;
            }
        }
        inverse[k] = 1.0 / a[k * n + k];
        for (i = k + 1; i < n; ++i) {
            const double l = a[i * n + k] * inverse[k];
            a[i * n + k] = l;
            for (j = k + 1; j < n; ++j) a[i * n + j] -= l * a[k * n + j];
        }
    }
    return 1;
}

/* b := a^-1 b for m right-hand sides (b n x m, row-major) with a's factors from lu_factor:
 * the m columns are independent chains, side by side. */
static inline void lu_solve(const double *lu, int n, const int perm[6], const double inverse[6], double *b, int m)
{
    int i, j, c;
    for (i = 0; i < n; ++i) {
        if (perm[i] != i) {
            for (c = 0; c < m; ++c) {
                const double t = b[i * m + c];
                b[i * m + c] = b[perm[i] * m + c];
                b[perm[i] * m + c] = t;
            }
        }
    }
    for (i = 1; i < n; ++i) {
        for (j = 0; j < i; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * n + j] * b[j * m + c];
        }
    }
    for (i = n - 1; i >= 0; --i) {
        for (j = i + 1; j < n; ++j) {
            for (c = 0; c < m; ++c) b[i * m + c] -= lu[i * n + j] * b[j * m + c];
        }
        for (c = 0; c < m; ++c) b[i * m + c] *= inverse[i];
    }
}

/* f at z (pose6 and q) for the rates and accelerations of x: 1, or 0 where a pivot fails */
static int casadi_forces(const double z[11], const double x_dot[5], const double x_ddot[5], double force[5])
{
    double phi_z[66], dep[36], s[6][5], zd[11], zdd[11], gamma[6], tau[11], jt[25], inverse6[6], inverse5[6];
    int perm6[6], perm5[6], i, j, k;
    {
        const casadi_real *arg[1] = { z };
        casadi_real *res[1] = { phi_z };
        casadi_phi_z(arg, res, iwork, work, 0);
    }
    /* column-major 6 x 11 */
    for (i = 0; i < 6; ++i) {
        for (j = 0; j < 6; ++j) dep[i * 6 + j] = phi_z[dependent[j] * 6 + i];
    }
    if (!lu_factor(dep, 6, perm6, inverse6)) return 0;
    for (i = 0; i < 6; ++i) {
        for (k = 0; k < 5; ++k) s[i][k] = -phi_z[independent[k] * 6 + i];
    }
    lu_solve(dep, 6, perm6, inverse6, &s[0][0], 5);
    for (k = 0; k < 5; ++k) {
        zd[independent[k]] = x_dot[k];
        zdd[independent[k]] = x_ddot[k];
    }
    for (i = 0; i < 6; ++i) {
        double rate = 0.0;
        for (k = 0; k < 5; ++k) rate += s[i][k] * x_dot[k];
        zd[dependent[i]] = rate;
    }
    {
        const casadi_real *arg[2] = { z, zd };
        casadi_real *res[1] = { gamma };
        casadi_curvature(arg, res, iwork, work, 0);
    }
    lu_solve(dep, 6, perm6, inverse6, gamma, 1);
    for (i = 0; i < 6; ++i) {
        double accel = -gamma[i];
        for (k = 0; k < 5; ++k) accel += s[i][k] * x_ddot[k];
        zdd[dependent[i]] = accel;
    }
    {
        const casadi_real *arg[6] = { z, zd, zdd, inertial, tubes, gravity };
        casadi_real *res[1] = { tau };
        casadi_tau(arg, res, iwork, work, 0);
    }
    for (i = 0; i < 5; ++i) {
        for (j = 0; j < 5; ++j) jt[i * 5 + j] = s[1 + j][i];
        force[i] = tau[independent[i]] + s[0][i] * tau[4];
    }
    if (!lu_factor(jt, 5, perm5, inverse5)) return 0;
    lu_solve(jt, 5, perm5, inverse5, force, 1);
    for (i = 0; i < 5; ++i) force[i] += tau[6 + i];
    return 1;
}

static void z_of(int i, double z[11])
{
    int k;
    for (k = 0; k < 4; ++k) z[k] = motions[i].pose[k];
    z[4] = solution[i].beta;
    z[5] = motions[i].pose[4];
    for (k = 0; k < 5; ++k) z[6 + k] = solution[i].q[k];
}

/* ---------------------------------------------------------------- the entries */

static double run_gt_inverse_dynamics(void)
{
    gt_dynamics d;
    int i, link;
    for (i = 0; i < n_motions; ++i) {
        gt_inverse_dynamics(motions[i].pose, motions[i].rates, motions[i].accels, 0, inertial, tubes, gravity, &d, &link);
        sink = d.force[0];
    }
    return n_motions;
}

static double run_gt_inverse_dynamics_unlimited(void)
{
    gt_dynamics d;
    int i, link;
    for (i = 0; i < n_motions; ++i) {
        gt_unlimited_inverse_dynamics(motions[i].pose, motions[i].rates, motions[i].accels, 0, inertial, tubes, gravity,
                                      &d, &link);
        sink = d.force[0];
    }
    return n_motions;
}

static double run_gt_inverse_dynamics_at(void)
{
    gt_dynamics d;
    int i;
    for (i = 0; i < n_motions; ++i) {
        gt_inverse_dynamics_at(motions[i].pose, &solution[i], motions[i].rates, motions[i].accels, inertial, tubes,
                               gravity, &d);
        sink = d.force[0];
    }
    return n_motions;
}

static double run_casadi_inverse_dynamics_at(void)
{
    double z[11], force[5];
    int i;
    for (i = 0; i < n_motions; ++i) {
        z_of(i, z);
        casadi_forces(z, motions[i].rates, motions[i].accels, force);
        sink = force[0];
    }
    return n_motions;
}

static double run_gt_ik(void)
{
    gt_solution s;
    int i, link;
    for (i = 0; i < n_motions; ++i) {
        gt_ik(motions[i].pose, 0, &s, &link);
        sink = s.q[0];
    }
    return n_motions;
}

static double run_kernel_tree_forces(void)
{
    int i;
    for (i = 0; i < n_motions; ++i) gt_kernel_tree_forces(trig[i], solution[i].q, z_dot[i], z_ddot[i], inertial, tubes, gravity, kernel_out);
    return n_motions;
}

static double run_casadi_tau(void)
{
    double z[11];
    int i;
    for (i = 0; i < n_motions; ++i) {
        const casadi_real *arg[6] = { z, z_dot[i], z_ddot[i], inertial, tubes, gravity };
        casadi_real *res[1] = { kernel_out };
        z_of(i, z);
        casadi_tau(arg, res, iwork, work, 0);
    }
    return n_motions;
}

static double run_kernel_constraint_curvature(void)
{
    int i;
    for (i = 0; i < n_motions; ++i) gt_kernel_constraint_curvature(trig[i], solution[i].q, z_dot[i], kernel_out);
    return n_motions;
}

static double run_casadi_curvature(void)
{
    double z[11];
    int i;
    for (i = 0; i < n_motions; ++i) {
        const casadi_real *arg[2] = { z, z_dot[i] };
        casadi_real *res[1] = { kernel_out };
        z_of(i, z);
        casadi_curvature(arg, res, iwork, work, 0);
    }
    return n_motions;
}

typedef struct {
    const char *name;
    double (*run)(void);
} bench_entry;

static const bench_entry entries[] = {
    { "gt_inverse_dynamics", run_gt_inverse_dynamics },
    { "gt_inverse_dynamics_unlimited", run_gt_inverse_dynamics_unlimited },
    { "gt_inverse_dynamics_at", run_gt_inverse_dynamics_at },
    { "casadi_inverse_dynamics_at", run_casadi_inverse_dynamics_at },
    { "gt_ik_dynamics_poses", run_gt_ik },
    { "kernel_tree_forces", run_kernel_tree_forces },
    { "casadi_tau", run_casadi_tau },
    { "kernel_constraint_curvature", run_kernel_constraint_curvature },
    { "casadi_curvature", run_casadi_curvature },
};
#define N_ENTRIES ((int)(sizeof entries / sizeof entries[0]))

static void check_work(void)
{
    static int (*const sizes[])(casadi_int *, casadi_int *, casadi_int *, casadi_int *) = {
        casadi_phi_z_work, casadi_curvature_work, casadi_tau_work };
    unsigned k;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; ++k) {
        casadi_int n_arg, n_res, n_iw, n_w;
        sizes[k](&n_arg, &n_res, &n_iw, &n_w);
        if (n_arg > 6 || n_res > 1 || n_iw > WORK || n_w > WORK) fail("a CasADi function needs more work space");
    }
}

static void read_motions(const char *path)
{
    FILE *file = fopen(path, "rb");
    long size;
    if (file == NULL) fail("cannot open the motions file");
    fseek(file, 0, SEEK_END);
    size = ftell(file);
    fseek(file, 0, SEEK_SET);
    n_motions = (int)(size / (long)sizeof(motion));
    motions = malloc((size_t)n_motions * sizeof *motions);
    solution = malloc((size_t)n_motions * sizeof *solution);
    trig = malloc((size_t)n_motions * sizeof *trig);
    z_dot = malloc((size_t)n_motions * sizeof *z_dot);
    z_ddot = malloc((size_t)n_motions * sizeof *z_ddot);
    if (n_motions < 1 || !motions || !solution || !trig || !z_dot || !z_ddot) fail("no motions, or no memory");
    if (fread(motions, sizeof(motion), (size_t)n_motions, file) != (size_t)n_motions) fail("short motions file");
    fclose(file);
}

int main(int argc, char **argv)
{
    static double times[N_ENTRIES][REPEATS];
    double worst = 0.0;
    int i, k, e, r, link;
    if (argc != 2) fail("usage: dynamics_harness MOTIONS_FILE");
    check_work();
    read_motions(argv[1]);
    for (i = 0; i < n_motions; ++i) {
        gt_dynamics d;
        double z[11], force[5], scale = 1.0, off = 0.0;
        if (gt_ik(motions[i].pose, 0, &solution[i], &link) != GT_OK) fail("a motion's pose has no principal IK");
        if (gt_inverse_dynamics_at(motions[i].pose, &solution[i], motions[i].rates, motions[i].accels, inertial, tubes,
                                   gravity, &d) != GT_OK) fail("gt_inverse_dynamics_at refused a motion");
        z_of(i, z);
        if (!casadi_forces(z, motions[i].rates, motions[i].accels, force)) fail("CasADi's peer met a zero pivot");
        for (k = 0; k < 5; ++k) scale = fmax(scale, fabs(d.force[k]));
        for (k = 0; k < 5; ++k) off = fmax(off, fabs(force[k] - d.force[k]) / scale);
        if (!(off <= TOLERANCE)) {
            fprintf(stderr, "dynamics_harness: motion %d: CasADi's forces differ from ours by %.3g\n", i, off);
            return 1;
        }
        worst = fmax(worst, off);
        /* the kernels' own inputs, for timing them alone */
        trig[i][GT_POSE_X] = z[0], trig[i][GT_POSE_Y] = z[1], trig[i][GT_POSE_Z] = z[2];
        trig[i][GT_POSE_CA] = cos(z[3]), trig[i][GT_POSE_SA] = sin(z[3]);
        trig[i][GT_POSE_CG] = cos(z[5]), trig[i][GT_POSE_SG] = sin(z[5]);
        trig[i][GT_POSE_CB] = cos(z[4]), trig[i][GT_POSE_SB] = sin(z[4]);
        for (k = 0; k < 5; ++k) {
            z_dot[i][independent[k]] = motions[i].rates[k];
            z_ddot[i][independent[k]] = motions[i].accels[k];
        }
        z_dot[i][4] = d.beta_dot, z_ddot[i][4] = d.beta_ddot;
        for (k = 0; k < 5; ++k) z_dot[i][6 + k] = d.q_dot[k], z_ddot[i][6 + k] = d.q_ddot[k];
    }
    for (r = 0; r < REPEATS; ++r) {
        for (e = 0; e < N_ENTRIES; ++e) {
            const double start = cpu_ns();
            const double units = entries[e].run();
            times[e][r] = (cpu_ns() - start) / units;
        }
    }
    printf("{\"motions\": %d, \"repeats\": %d, \"tolerance\": %g, \"casadi_deviation\": %.3e,\n \"entries\": {\n",
           n_motions, REPEATS, TOLERANCE, worst);
    for (e = 0; e < N_ENTRIES; ++e) {
        printf("  \"%s\": [", entries[e].name);
        for (r = 0; r < REPEATS; ++r) printf("%s%.6g", r ? ", " : "", times[e][r]);
        printf("]%s\n", e + 1 < N_ENTRIES ? "," : "");
    }
    printf(" }\n}\n");
    return 0;
}
