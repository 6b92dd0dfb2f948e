/* The peers bench/peers.py times beside this project's C: what a user would pick instead. */
#ifndef BENCH_PEERS_H
#define BENCH_PEERS_H

#include "gantrytau.h"

/* The seed's way as the seed had it (seed.c: expanded, LAPACK's dhseqr). Each returns 1 when it found the solution, else 0. */
int seed_ik(const double pose5[5], int mode, gt_solution *solution);
int seed_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count);
/* its coefficients alone, from the kernels' pose input (X, Y, Z, ca, sa, cg, sg, ...), and its
 * root finder alone: the real roots of c0 + ... + c8 W^8 into w, their count (-1 on failure) */
void seed_coefficients(const double pose[9], double c[9]);
int seed_real_roots(const double c[9], double w[8]);

/* The seed's way in its strongest form (seed_gsl.c: expand and CSE, GSL's gsl_poly_complex_solve),
 * built where GSL is (BENCH_HAVE_GSL); seed_gsl_ready first (1 when GSL's workspace is made). */
int seed_gsl_ready(void);
int seed_gsl_ik(const double pose5[5], int mode, gt_solution *solution);
int seed_gsl_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count);
void seed_cse_coefficients(const double pose[9], double c[9]);
int seed_gsl_real_roots(const double c[9], double w[8]);

/* CasADi's generated C (casadi_newton.c): 1 when its work arrays fit every generated function */
int casadi_ready(void);
/* tracking IK: Newton in (beta, q3) from the pose before's (beta, q3), then q1, q2, q4, q5 */
int casadi_track(const double pose5[5], int mode, double beta, double q3, gt_solution *solution);
/* the Jacobians at (pose5, beta) on the branch signs (-1 right-hand), column-major; j5x6 may be NULL */
void casadi_jacobians(const double pose5[5], double beta, const double signs[3], double j5x5[25], double j5x6[30]);
/* the generated functions alone */
void casadi_de_residual_at(const double pose5[5], double beta, double q3, double phi[2], double jacobian[4]);
void casadi_actuators_at(const double pose5[5], double beta, double q3, const double signs[2], double q[4]);

/* the library without the machine's limits (unlimited.c): the cost of the checks, by difference */
gt_status gt_unlimited_ik(const double pose5[5], int mode, gt_solution *solution, int *link);
gt_status gt_unlimited_ik_all(const double pose5[5], gt_solution solutions[GT_MAX_SOLUTIONS], int *count, int *link);
gt_status gt_unlimited_ik_track(const double pose5[5], int mode, double beta_previous, gt_solution *solution,
                                int *link);

/* the inverse dynamics without the limits (the IK's limit checks are the only difference) */
gt_status gt_unlimited_inverse_dynamics(const double pose5[5], const double rates5[5], const double accels5[5], int mode,
                                        const double inertial[21], const double tubes[4], const double gravity[3],
                                        gt_dynamics *result, int *link);

#endif
