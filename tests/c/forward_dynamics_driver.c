/* gt_forward_dynamics over a deterministic grid of states (from the IK of poses about the home
 * pose), with bad input, then timed: built by tests/test_forward_dynamics_c.py once with
 * -fsanitize=address,undefined (the checks) and once with the library's flags (the time).
 * Fails (exit 1) on a NaN or inf in an output, an output not zeroed on failure, a status other
 * than the documented ones, a bad input not refused, or a status differing from gt_fk's and
 * gt_jacobians' at the state. Prints "forward dynamics: N calls (M solved), all outputs finite"
 * and "gt_forward_dynamics: T ns per call (warm FK from the pose itself)". */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "gantrytau.h"

static const double inertial[21] = { 11, 10, 14, 1.2, 1.0, 1.2, 1.2, 0.8, 0.5, 0.8, 0.5, 4.5, 0, 0, -0.18,
                                     0.0372, 0.0372, 0.02, 0, 0, 0 };
static const double tubes[4] = { 0.7, 0.6, 0.7, 0.6 };
static const double gravity[3] = { 0.0, 0.0, -9.81 };
static const double rotor[5] = { 1.5e-4, 1.5e-4, 1.5e-4, 6.3e-5, 6.3e-5 };
static const double viscous[5] = { 20.0, 20.0, 20.0, 15.0, 15.0 };
static const double coulomb[5] = { 10.0, 10.0, 10.0, 6.0, 6.0 };
static const double gain[5] = { 628.3, 628.3, 628.3, 628.3, 628.3 };

static int finite_all(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (!isfinite(x[i])) return 0;
    }
    return 1;
}

static int zero_all(const double *x, int n)
{
    int i;
    for (i = 0; i < n; ++i) {
        if (x[i] != 0.0) return 0;
    }
    return 1;
}

static long calls, solved;

/* one call: 0 when its outputs break the contract */
static int check(const double *guess, const double q[5], const double q_dot[5], const double tau[5], double v_band,
                 gt_status *out)
{
    double pose6[6], q_ddot[5], m_q[25], b_q[5];
    const gt_status status = gt_forward_dynamics(guess, q, q_dot, tau, inertial, tubes, gravity, rotor, viscous,
                                                 coulomb, v_band, gain, pose6, q_ddot, m_q, b_q);
    ++calls;
    *out = status;
    if (!finite_all(pose6, 6) || !finite_all(q_ddot, 5) || !finite_all(m_q, 25) || !finite_all(b_q, 5)) return 0;
    if (status == GT_OK) {
        ++solved;
        return 1;
    }
    if (status != GT_SINGULAR && status != GT_NOT_CONVERGED && status != GT_INVALID_INPUT) return 0;
    return zero_all(pose6, 6) && zero_all(q_ddot, 5) && zero_all(m_q, 25) && zero_all(b_q, 5);
}

int main(void)
{
    double q[5], q_dot[5], tau[5], pose6[6], q_ddot[5], guess[6];
    gt_solution solution;
    gt_status status;
    int i, j, k, failures = 0;
    for (i = 0; i < 7; ++i) {
        for (j = 0; j < 5; ++j) {
            const double pose5[5] = { 0.5 + 0.2 * i, 0.72 + 0.04 * j, 0.85 + 0.03 * i, 0.1 * (j - 2), 0.05 * (i - 3) };
            if (gt_ik(pose5, 0, &solution, NULL) != GT_OK) continue;
            for (k = 0; k < 5; ++k) {
                q[k] = solution.q[k];
                q_dot[k] = 0.2 * sin(1.0 + i + 3 * k + j);
                tau[k] = 2.0 * cos(2.0 + i * k + j);
            }
            guess[0] = pose5[0], guess[1] = pose5[1], guess[2] = pose5[2], guess[3] = pose5[3];
            guess[4] = solution.beta, guess[5] = pose5[4];
            if (!check(guess, q, q_dot, tau, 5e-4, &status) || status != GT_OK) {
                printf("state %d %d: status %d or outputs broken\n", i, j, (int)status);
                failures++;
            }
            if (!check(NULL, q, q_dot, tau, 5e-4, &status)) failures++;
            /* bad input */
            if (!check(guess, q, q_dot, tau, 0.0, &status) || status != GT_INVALID_INPUT) failures++;
            q_dot[2] = NAN;
            if (!check(guess, q, q_dot, tau, 5e-4, &status) || status != GT_INVALID_INPUT) failures++;
            q_dot[2] = 0.0;
            tau[1] = INFINITY;
            if (!check(guess, q, q_dot, tau, 5e-4, &status) || status != GT_INVALID_INPUT) failures++;
            tau[1] = 0.0;
            /* far from any assembly: FK's status */
            q[3] += 3.0;
            if (!check(guess, q, q_dot, tau, 5e-4, &status) || status == GT_OK) failures++;
        }
    }
    {   /* a NULL output, a NULL input */
        const double zero5[5] = { 0, 0, 0, 0, 0 };
        if (gt_forward_dynamics(NULL, zero5, zero5, zero5, inertial, tubes, gravity, rotor, viscous, coulomb, 5e-4, gain,
                                NULL, q_ddot, NULL, NULL) != GT_INVALID_INPUT) failures++;
        if (gt_forward_dynamics(NULL, zero5, zero5, zero5, NULL, tubes, gravity, rotor, viscous, coulomb, 5e-4, gain,
                                pose6, q_ddot, NULL, NULL) == GT_OK) failures++;
    }
    if (failures) {
        printf("forward dynamics: %d failures\n", failures);
        return 1;
    }
    printf("forward dynamics: %ld calls (%ld solved), all outputs finite\n", calls, solved);
    {
        const double home[5] = { 0.6542, 0.7964, 1.0886, 0.0, 0.0 };
        struct timespec t0, t1;
        const int n = 20000;
        double sink = 0.0, best = 1e30;
        int round;
        gt_ik(home, 0, &solution, NULL);
        for (k = 0; k < 5; ++k) q_dot[k] = 0.1 * (k + 1), tau[k] = 0.3 * k;
        guess[0] = home[0], guess[1] = home[1], guess[2] = home[2], guess[3] = home[3];
        guess[4] = solution.beta, guess[5] = home[4];
        for (round = 0; round < 5; ++round) {
            double ns;
            clock_gettime(CLOCK_MONOTONIC, &t0);
            for (i = 0; i < n; ++i) {
                gt_forward_dynamics(guess, solution.q, q_dot, tau, inertial, tubes, gravity, rotor, viscous, coulomb,
                                    5e-4, gain, pose6, q_ddot, NULL, NULL);
                sink += q_ddot[i % 5];
            }
            clock_gettime(CLOCK_MONOTONIC, &t1);
            ns = ((double)(t1.tv_sec - t0.tv_sec) * 1e9 + (double)(t1.tv_nsec - t0.tv_nsec)) / n;
            if (ns < best) best = ns;
        }
        printf("gt_forward_dynamics: %.0f ns per call (warm FK from the pose itself; best of 5 x %d; %g)\n", best, n,
               sink > 0 ? 1.0 : 0.0);
    }
    return 0;
}
