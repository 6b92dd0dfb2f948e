/* GantryTauPlant's internal state: the motor speeds of the five servo axes. */
#ifndef GANTRYTAU_PLANT_H
#define GANTRYTAU_PLANT_H

#include "gantrytau.h"

typedef struct model_state {
    double omega[5]; /* rad/s, motor speed after the velocity loop */
} model_state;

#endif
