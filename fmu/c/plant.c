/*
 * GantryTauPlant: five servo axes, each a first-order velocity loop (time constant T_v) on a
 * speed-limited motor driving a belt and a ball screw, integrated exactly over each step with
 * the command held; forward kinematics of the actuator positions gives the tool pose (the
 * seed's laser tracker).
 */
#include <math.h>
#include <string.h>

#include "drive_train.h"
#include "fmu_core.h"

void model_reset(fmu_instance *m)
{
    memset(&m->model, 0, sizeof m->model);
}

static fmu_status measure(fmu_instance *m, int warm_start)
{
    double q[5], guess[6], pose[6];
    int i, iterations;
    gt_status status;
    for (i = 0; i < 5; ++i) q[i] = m->reals[FMU_REAL_q + i];
    for (i = 0; i < 6; ++i) guess[i] = m->reals[FMU_REAL_tcp + i];
    status = gt_fk(q, warm_start ? guess : NULL, pose, &iterations);
    m->integers[FMU_INTEGER_status] = (int)status;
    if (status != GT_OK) {
        fmu_log(m, FMU_WARNING, "t = %g: forward kinematics %s after %d iterations; the tool pose is held", m->time,
                gt_status_name(status), iterations);
        return FMU_WARNING;
    }
    for (i = 0; i < 6; ++i) m->reals[FMU_REAL_tcp + i] = pose[i];
    return FMU_OK;
}

fmu_status model_initialize(fmu_instance *m)
{
    int i;
    /* T_v, w_max, belt_ratio and lead are positive, q_start and w_cmd bounded: the core holds
     * every parameter and input in its range (fmu/variables.py) */
    for (i = 0; i < 5; ++i) {
        m->reals[FMU_REAL_q + i] = m->reals[FMU_REAL_q_start + i];
        m->model.omega[i] = 0.0;
    }
    if (measure(m, 0) != FMU_OK) {
        fmu_log(m, FMU_ERROR, "q_start has no forward kinematics solution near the home pose");
        return FMU_ERROR;
    }
    return FMU_OK;
}

fmu_status model_do_step(fmu_instance *m, double time, double step)
{
    const double tau = m->reals[FMU_REAL_T_v], w_max = m->reals[FMU_REAL_w_max];
    const double decay = exp(-step / tau);
    int i;
    (void)time;
    for (i = 0; i < 5; ++i) {
        const double gain = drive_gain(m, i);
        const double command = fmax(-w_max, fmin(w_max, m->reals[FMU_REAL_w_cmd + i]));
        const double omega = m->model.omega[i];
        /* exact solution of tau w' = command - w with the command held over the step */
        m->reals[FMU_REAL_q + i] += (command * step + (omega - command) * tau * (1.0 - decay)) / gain;
        m->model.omega[i] = command + (omega - command) * decay;
    }
    return measure(m, 1);
}
