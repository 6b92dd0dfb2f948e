/* GantryTauController's internal state (besides its variables): the path program, the path
 * planned from it and the look-ahead reference one step ahead. */
#ifndef GANTRYTAU_CONTROLLER_H
#define GANTRYTAU_CONTROLLER_H

#include "gantrytau.h"
#include "gantrytau_path.h"

/* The path program as read from the resources, kept to plan a seed_compatible path again with
 * the communication step as Appendix C's Tstep (options.seed_tstep, the Tstep planned with). */
typedef struct {
    double moves[GT_PATH_MAX_POINTS][7];
    int n_moves;
    int loops;
    gt_path_options options;
} controller_program;

typedef struct {
    double time;
    double pose[5];
    double q[5];
    double qd[5];
    double beta;
} controller_reference;

typedef struct model_state {
    controller_program program;
    gt_path path;
    double beta;               /* last beta, for tracking IK; NaN before the first solve */
    controller_reference ahead; /* the reference at ahead.time, computed one step early */
    int ahead_valid;
} model_state;

#endif
