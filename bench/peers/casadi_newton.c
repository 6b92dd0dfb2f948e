/*
 * CasADi's own generated C (casadi_peers.c, written by bench/peers.py from the independent
 * CasADi derivation, gantrytau/derive/casadi_model.py, with CasADi's CSE) and what a CasADi user would
 * write around it:
 *   tracking IK: plain Newton in (beta, q3) on the D and E link equations (the residual and
 *   its 2x2 Jacobian in one generated function, evaluated once per iteration), from the pose
 *   before's beta and q3 (a tracking controller has both; gt_ik_track is given beta alone),
 *   stopped as gt_ik_track stops (both steps below 1e-12, at most 8 iterations); then q1, q2,
 *   q4, q5 from the actuator formulas (eq. 2.47-2.51, generated);
 *   Jacobians: the generated J5x5, or J5x5 and J5x6 from one function.
 */
#include <math.h>
#include <stddef.h>

#include "casadi_peers.h"
#include "peers.h"

#define WORK 256
#define MAX_ITERATIONS 8
#define STEP_TOLERANCE 1e-12

typedef int (*casadi_function)(const casadi_real **arg, casadi_real **res, casadi_int *iw, casadi_real *w, int mem);
typedef int (*casadi_work)(casadi_int *sz_arg, casadi_int *sz_res, casadi_int *sz_iw, casadi_int *sz_w);

static casadi_int iwork[WORK];
static casadi_real work[WORK];

int casadi_ready(void)
{
    static const casadi_work sizes[] = { casadi_de_residual_work, casadi_actuators_work, casadi_j5x5_work,
                                         casadi_j5x5_j5x6_work };
    unsigned k;
    for (k = 0; k < sizeof sizes / sizeof sizes[0]; ++k) {
        casadi_int n_arg, n_res, n_iw, n_w;
        sizes[k](&n_arg, &n_res, &n_iw, &n_w);
        if (n_arg > 4 || n_res > 2 || n_iw > WORK || n_w > WORK) return 0;
    }
    return 1;
}

static void call(casadi_function f, const casadi_real **arg, casadi_real **res) { f(arg, res, iwork, work, 0); }

void casadi_de_residual_at(const double pose5[5], double beta, double q3, double phi[2], double jacobian[4])
{
    const casadi_real *arg[3] = { pose5, &beta, &q3 };
    casadi_real *res[2] = { phi, jacobian };
    call(casadi_de_residual, arg, res);
}

void casadi_actuators_at(const double pose5[5], double beta, double q3, const double signs[2], double q[4])
{
    const casadi_real *arg[4] = { pose5, &beta, &q3, signs };
    casadi_real *res[1] = { q };
    call(casadi_actuators, arg, res);
}

int casadi_track(const double pose5[5], int mode, double beta, double q3, gt_solution *solution)
{
    const double signs[2] = { (mode & 4) ? 1.0 : -1.0, (mode & 2) ? 1.0 : -1.0 };
    double phi[2], j[4], q[4];
    int it, converged = 0;
    for (it = 0; it < MAX_ITERATIONS && !converged; ++it) {
        double det, step_beta, step_q3;
        casadi_de_residual_at(pose5, beta, q3, phi, j);
        /* column-major: j = [dD/dbeta dE/dbeta dD/dq3 dE/dq3] */
        det = j[0] * j[3] - j[2] * j[1];
        step_beta = -(phi[0] * j[3] - j[2] * phi[1]) / det;
        step_q3 = -(j[0] * phi[1] - j[1] * phi[0]) / det;
        beta += step_beta;
        q3 += step_q3;
        converged = fabs(step_beta) <= STEP_TOLERANCE && fabs(step_q3) <= STEP_TOLERANCE;
    }
    casadi_actuators_at(pose5, beta, q3, signs, q);
    solution->beta = beta;
    solution->q[0] = q[0];
    solution->q[1] = q[1];
    solution->q[2] = q3;
    solution->q[3] = q[2];
    solution->q[4] = q[3];
    solution->mode = mode;
    return converged;
}

void casadi_jacobians(const double pose5[5], double beta, const double signs[3], double j5x5[25], double j5x6[30])
{
    const casadi_real *arg[3] = { pose5, &beta, signs };
    casadi_real *res[2] = { j5x5, j5x6 };
    call(j5x6 != NULL ? casadi_j5x5_j5x6 : casadi_j5x5, arg, res);
}
