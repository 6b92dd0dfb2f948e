/* The drive train both FMUs share (motor -> belt -> ball screw), from their belt_ratio and lead
 * parameters; gantrytau/model/drive_train.py (DriveTrain.motor_speed_per_actuator_speed) is the same
 * in Python. */
#ifndef GANTRYTAU_DRIVE_TRAIN_H
#define GANTRYTAU_DRIVE_TRAIN_H

#include "fmu_core.h"

#define DRIVE_TRAIN_PI 3.14159265358979323846

/* rad/s of motor per m/s of actuator i (0-based): 2 pi belt_ratio / lead */
static inline double drive_gain(const fmu_instance *m, int i)
{
    return 2.0 * DRIVE_TRAIN_PI * m->reals[FMU_REAL_belt_ratio + i] / m->reals[FMU_REAL_lead + i];
}

#endif
