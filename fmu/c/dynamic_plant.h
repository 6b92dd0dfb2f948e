/* GantryTauDynamicPlant's internal state (fmu/c/dynamic_plant.c): the drives' states besides q and
 * q_dot (which are outputs), the warm start of forward kinematics, the substep rule's rate, and
 * whether the FMU stopped. */
#ifndef GANTRYTAU_DYNAMIC_PLANT_H
#define GANTRYTAU_DYNAMIC_PLANT_H

#include "gantrytau.h"

/* the wrappers answer terminateSimulation (FMI 3) and fmi2Terminated (FMI 2) from
 * model.terminate_simulation for this model */
#define FMU_MODEL_TERMINATES 1

typedef struct model_state {
    double e_int[5];     /* rad: the velocity loop's integral of (w_cmd - w) */
    double current[5];   /* N m: the current loop's state, the motor torque (T_current > 0) */
    double pose6[6];     /* the pose at the last communication point: FK's warm start */
    double rate;         /* 1/s: the fastest mode at the start (the substep rule) */
    int terminate_simulation; /* the motion left the reachable set: the FMU stopped */
} model_state;

#endif
