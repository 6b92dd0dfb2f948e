/* GantryTauController's internal state (besides its variables): the planned path and the
 * look-ahead reference one step ahead. */
#ifndef GANTRYTAU_CONTROLLER_H
#define GANTRYTAU_CONTROLLER_H

#include "gantrytau.h"
#include "gantrytau_path.h"

typedef struct {
    double time;
    double pose[5];
    double q[5];
    double qd[5];
    double beta;
} controller_reference;

typedef struct model_state {
    gt_path path;
    double beta;               /* last beta, for tracking IK; NaN before the first solve */
    controller_reference ahead; /* the reference at ahead.time, computed one step early */
    int ahead_valid;
} model_state;

#endif
