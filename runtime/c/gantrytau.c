/*
 * Gantry-Tau 5-DoF kinematics (see gantrytau.h): the root finder, the IK, Jacobian and FK
 * solvers. Hand-written source; what is derived from the model (the expression kernels, the
 * geometry constants, the numerical settings) comes from the generated gantrytau_kernels.h.
 * gantrytau/kinematics/python_twin.py is the same algorithm in Python, step for step.
 *
 * One translation unit (a unity build) in parts by concern, each included below in the order
 * they use each other, and gantrytau_internal.h, which they share. The solvers call each other's
 * static functions on every hot path, and the compiler inlines and specialises them only within
 * a unit: compiled as separate units, those calls would stay calls, with their arguments and
 * results through memory, on the IK's hot paths. One unit also keeps every internal function
 * static, out of the library's symbols, and compiles the generated kernels (static functions)
 * once. So a build compiles this file alone and finds the parts beside it; they end in .inc, so
 * that no build that compiles every .c of a folder compiles them twice.
 */
#include "gantrytau_internal.h"

#include "gantrytau_roots.inc"
#include "gantrytau_arm3.inc"
#include "gantrytau_limits.inc"
#include "gantrytau_actuators.inc"
#include "gantrytau_ik.inc"
#include "gantrytau_jacobians.inc"
#include "gantrytau_fk.inc"
#include "gantrytau_dynamics.inc"
#include "gantrytau_forward_dynamics.inc"

const char *gt_geometry_hash(void) { return GT_GEOMETRY_HASH; }

const char *gt_status_name(gt_status status)
{
    const int count = (int)(sizeof gt_status_names / sizeof gt_status_names[0]);
    return ((int)status >= 0 && (int)status < count) ? gt_status_names[status] : "unknown";
}

const char *gt_link_name(int link)
{
    const int count = (int)(sizeof gt_link_labels / sizeof gt_link_labels[0]);
    return (link >= 0 && link < count) ? gt_link_labels[link] : "";
}

const char *gt_limit_name(int limit)
{
    const int count = (int)(sizeof gt_limit_labels / sizeof gt_limit_labels[0]);
    return (limit >= 0 && limit < count) ? gt_limit_labels[limit] : "";
}
