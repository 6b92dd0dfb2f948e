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
    if (status != GT_OK) {
        m->integers[FMU_INTEGER_status] = (int)status;
        fmu_log(m, FMU_WARNING, "t = %g: forward kinematics %s after %d iterations; the tool pose is held", m->time,
                gt_status_name(status), iterations);
        return FMU_WARNING;
    }
    for (i = 0; i < 6; ++i) m->reals[FMU_REAL_tcp + i] = pose[i];
    {
        /* the machine's limits at the measured pose: a cart past its track's end, a joint past its
         * cone or links overlapping is the status (7 joint_limit, 8 collision), logged when it starts */
        const double pose5[5] = { pose[0], pose[1], pose[2], pose[3], pose[5] };
        double margins[GT_LIMIT_COUNT];
        gt_solution solution;
        gt_status verdict;
        int first;
        memset(&solution, 0, sizeof solution);
        solution.beta = pose[4];
        for (i = 0; i < 5; ++i) solution.q[i] = q[i];
        verdict = gt_limit_margins(pose5, &solution, margins, &first);
        if (verdict != GT_OK && m->integers[FMU_INTEGER_status] != (int)verdict)
            fmu_log(m, FMU_WARNING, "t = %g: the machine is past a limit: %s %s by %g", m->time, gt_status_name(verdict),
                    gt_limit_name(first), first >= 0 ? -margins[first] : 0.0);
        m->integers[FMU_INTEGER_status] = (int)verdict;
    }
    return FMU_OK;
}

fmu_status model_initialize(fmu_instance *m)
{
    int i;
    /* T_v, w_max, belt_ratio and lead are positive, q_start and w_cmd bounded: the core holds
     * every parameter and input in its range (gantrytau/fmu/variables.py) */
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
