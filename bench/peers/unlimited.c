/*
 * The library again, built without the machine's limits (GT_HAS_LIMITS 0: the mechanism's
 * kinematics alone), its public functions renamed gt_unlimited_*: the harness times them beside
 * the real ones in the same run, so the cost of the limit checks is their difference.
 */
#define GT_HAS_LIMITS 0
#define gt_ik_all gt_unlimited_ik_all
#define gt_ik gt_unlimited_ik
#define gt_ik_track gt_unlimited_ik_track
#define gt_beta_roots gt_unlimited_beta_roots
#define gt_jacobians gt_unlimited_jacobians
#define gt_link_velocities gt_unlimited_link_velocities
#define gt_fk gt_unlimited_fk
#define gt_constraints gt_unlimited_constraints
#define gt_limit_margins gt_unlimited_limit_margins
#define gt_inverse_dynamics_at gt_unlimited_inverse_dynamics_at
#define gt_inverse_dynamics_regressor_at gt_unlimited_inverse_dynamics_regressor_at
#define gt_inverse_dynamics gt_unlimited_inverse_dynamics
#define gt_geometry_hash gt_unlimited_geometry_hash
#define gt_status_name gt_unlimited_status_name
#define gt_link_name gt_unlimited_link_name
#define gt_limit_name gt_unlimited_limit_name

#include "../../runtime/c/gantrytau.c"
