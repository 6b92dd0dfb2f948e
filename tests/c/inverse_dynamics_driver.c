/* gt_inverse_dynamics, gt_inverse_dynamics_at and gt_inverse_dynamics_regressor_at over a
 * deterministic grid of poses and motions, edge values and bad input; built with
 * -fsanitize=address,undefined by tests/test_inverse_dynamics_c.py. Fails (exit 1) on a NaN or
 * inf in an output, an output not zeroed on failure, a status other than the documented ones, a
 * bad input not refused, gt_inverse_dynamics differing from gt_ik + gt_inverse_dynamics_at, a
 * status differing from gt_jacobians', or a regressor whose product with the parameters is not
 * the force. Prints "inverse dynamics: N calls (M solved), all outputs finite" on success. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gantrytau.h"

static const double inertial[21] = { 11, 10, 14, 1.2, 1.0, 1.2, 1.2, 0.8, 0.5, 0.8, 0.5, 4.5, 0, 0, -0.18,
                                     0.0372, 0.0372, 0.02, 0, 0, 0 };
static const double tubes[4] = { 0.7, 0.6, 0.7, 0.6 };
static const double gravity[3] = { 0.0, 0.0, -9.81 };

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

static int dynamics_finite(const gt_dynamics *d)
{
    return finite_all(&d->beta, 1) && finite_all(d->q, 5) && finite_all(&d->beta_dot, 1) && finite_all(d->q_dot, 5)
           && finite_all(&d->beta_ddot, 1) && finite_all(d->q_ddot, 5) && finite_all(d->force, 5);
}

static int dynamics_zero(const gt_dynamics *d)
{
    return d->beta == 0.0 && zero_all(d->q, 5) && d->beta_dot == 0.0 && zero_all(d->q_dot, 5) && d->beta_ddot == 0.0
           && zero_all(d->q_ddot, 5) && zero_all(d->force, 5);
}

static long calls, solved; /* calls, and those GT_OK */

/* One motion at one pose: every check above. 1 on a failure. */
static int check(const double pose[5], const double rates[5], const double accels[5], int mode)
{
    gt_dynamics d, at;
    gt_solution solution;
    double y[105], j5[25];
    gt_status status, ik_status, at_status, j_status;
    int link = -7, ik_link, i, k, bad = 0;
    memset(&d, 0xA5, sizeof d);
    status = gt_inverse_dynamics(pose, rates, accels, mode, inertial, tubes, gravity, &d, &link);
    ++calls;
    solved += status == GT_OK;
    bad |= !(status == GT_OK || status == GT_UNREACHABLE || status == GT_NO_SOLUTION_FOR_MODE || status == GT_SINGULAR
             || status == GT_INVALID_INPUT || status == GT_JOINT_LIMIT || status == GT_COLLISION);
    bad |= !dynamics_finite(&d);
    if (status != GT_OK) bad |= !dynamics_zero(&d);
    ik_status = gt_ik(pose, mode, &solution, &ik_link);
    if (status != GT_INVALID_INPUT) {
        if (ik_status != GT_OK) {
            bad |= status != ik_status || link != ik_link;
        } else {
            memset(&at, 0x5A, sizeof at);
            at_status = gt_inverse_dynamics_at(pose, &solution, rates, accels, inertial, tubes, gravity, &at);
            bad |= at_status != status || memcmp(&at, &d, sizeof d) != 0;
            j_status = gt_jacobians(pose, &solution, j5, NULL);
            if (j_status != GT_OK) bad |= status != j_status;
            if (status == GT_OK) {
                bad |= gt_inverse_dynamics_regressor_at(pose, &solution, rates, accels, tubes, gravity, y) != GT_OK;
                bad |= !finite_all(y, 105);
                for (i = 0; i < 5; ++i) {
                    double f = 0.0;
                    for (k = 0; k < 21; ++k) f += y[i * 21 + k] * inertial[k];
                    bad |= !(fabs(f - d.force[i]) <= 1e-9 * (1.0 + fabs(d.force[i])));
                }
            }
        }
    }
    if (bad) {
        printf("failed at pose %.17g %.17g %.17g %.17g %.17g mode %d: status %d\n", pose[0], pose[1], pose[2], pose[3],
               pose[4], mode, (int)status);
    }
    return bad;
}

int main(void)
{
    static const double edges[] = { 0.0, 1.0, -1.0, 100.0, -100.0, 1e4, -1e4, 100.0000001, 1e4 * 1.0000001, NAN,
                                    INFINITY, -INFINITY, 1e300, 5e-324 };
    const int n_edges = (int)(sizeof edges / sizeof edges[0]);
    double pose[5], rates[5], accels[5], bad_inertial[21], bad_tubes[4], bad_gravity[3], y[105];
    gt_dynamics d;
    gt_solution solution;
    int ix, iy, iz, ia, e, k, mode, link, bad = 0;
    /* a grid around the home pose, with a few unreachable and invalid poses among it */
    for (ix = 0; ix < 6; ++ix) {
        for (iy = 0; iy < 3; ++iy) {
            for (iz = 0; iz < 4; ++iz) {
                for (ia = 0; ia < 3; ++ia) {
                    pose[0] = 0.4 + 0.25 * ix;
                    pose[1] = 0.70 + 0.08 * iy;
                    pose[2] = 0.70 + 0.15 * iz;
                    pose[3] = -0.25 + 0.25 * ia;
                    pose[4] = 0.2 - 0.2 * ia;
                    for (k = 0; k < 5; ++k) {
                        rates[k] = 0.3 * sin(1.0 + ix + 2.0 * k + iz);
                        accels[k] = 4.0 * cos(2.0 + iy + 3.0 * k + ia);
                    }
                    mode = (ix + iz) % 8;
                    bad |= check(pose, rates, accels, mode);
                    bad |= check(pose, rates, accels, 0);
                }
            }
        }
    }
    /* edge values in each rate and acceleration at the home pose */
    pose[0] = 0.6542, pose[1] = 0.7964, pose[2] = 1.0886, pose[3] = 0.0, pose[4] = 0.0;
    for (e = 0; e < n_edges; ++e) {
        for (k = 0; k < 5; ++k) {
            int j;
            for (j = 0; j < 5; ++j) rates[j] = accels[j] = 0.1;
            rates[k] = edges[e];
            bad |= check(pose, rates, accels, 0);
            if (!(fabs(edges[e]) <= 100.0)) {
                bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
            }
            rates[k] = 0.1;
            accels[k] = edges[e];
            bad |= check(pose, rates, accels, 0);
            if (!(fabs(edges[e]) <= 1e4)) {
                bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
            }
        }
        for (k = 0; k < 5; ++k) pose[k] = (k == e % 5) ? edges[e] : pose[k];
        bad |= check(pose, rates, accels, 0);
        pose[0] = 0.6542, pose[1] = 0.7964, pose[2] = 1.0886, pose[3] = 0.0, pose[4] = 0.0;
    }
    for (k = 0; k < 5; ++k) rates[k] = accels[k] = 0.1;
    /* bad mass model, bad mode, NULL arguments: invalid input, zeroed */
    for (k = 0; k < 21; ++k) {
        memcpy(bad_inertial, inertial, sizeof bad_inertial);
        bad_inertial[k] = NAN;
        bad |= gt_inverse_dynamics(pose, rates, accels, 0, bad_inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
        bad |= !dynamics_zero(&d);
        bad_inertial[k] = 2e6;
        bad |= gt_inverse_dynamics(pose, rates, accels, 0, bad_inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    }
    for (k = 0; k < 4; ++k) {
        memcpy(bad_tubes, tubes, sizeof bad_tubes);
        bad_tubes[k] = INFINITY;
        bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, bad_tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    }
    for (k = 0; k < 3; ++k) {
        memcpy(bad_gravity, gravity, sizeof bad_gravity);
        bad_gravity[k] = -NAN;
        bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, bad_gravity, &d, &link) != GT_INVALID_INPUT;
    }
    bad |= gt_inverse_dynamics(pose, rates, accels, 8, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, -1, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(NULL, rates, accels, 0, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, NULL, accels, 0, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, NULL, 0, inertial, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, 0, NULL, tubes, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, NULL, gravity, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, NULL, &d, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, gravity, NULL, &link) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics(pose, rates, accels, 0, inertial, tubes, gravity, &d, NULL) != GT_OK;
    bad |= gt_inverse_dynamics_at(pose, NULL, rates, accels, inertial, tubes, gravity, &d) != GT_INVALID_INPUT;
    bad |= gt_inverse_dynamics_regressor_at(pose, NULL, rates, accels, tubes, gravity, y) != GT_INVALID_INPUT;
    bad |= !zero_all(y, 105);
    /* a solution made by hand: a telescopic link of zero length (q4 = 0 is C's pivot at 0 when
     * its encoder offset is 0), beta out of range, q out of range */
    bad |= gt_ik(pose, 0, &solution, &link) != GT_OK;
    bad |= gt_inverse_dynamics_regressor_at(pose, &solution, rates, accels, tubes, gravity, NULL) != GT_INVALID_INPUT;
    solution.beta = 101.0;
    bad |= gt_inverse_dynamics_at(pose, &solution, rates, accels, inertial, tubes, gravity, &d) != GT_INVALID_INPUT;
    bad |= !dynamics_zero(&d);
    solution.beta = 0.6;
    solution.q[3] = 0.0;
    bad |= gt_inverse_dynamics_at(pose, &solution, rates, accels, inertial, tubes, gravity, &d)
           != gt_jacobians(pose, &solution, y, NULL);
    bad |= !dynamics_finite(&d);
    solution.q[2] = 1e3;
    bad |= gt_inverse_dynamics_at(pose, &solution, rates, accels, inertial, tubes, gravity, &d) != GT_INVALID_INPUT;
    if (bad) {
        printf("inverse dynamics: failed\n");
        return 1;
    }
    printf("inverse dynamics: %ld calls (%ld solved), all outputs finite\n", calls, solved);
    return 0;
}
