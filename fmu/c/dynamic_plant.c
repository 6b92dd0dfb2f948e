/*
 * GantryTauDynamicPlant (issue 29, items 1 and 2; design/dynamic-plant.md): the mechanism's
 * dynamics in actuator space with five servo drives, integrated by RK4 inside doStep.
 *
 * State: q, q_dot (outputs), the velocity loops' integrals e_int and, with T_current > 0, the
 * current loops' torques. Per drive, with w_cmd and tau_ff held over the communication step and
 * w = n q_dot the motor speed (n = 2 pi belt_ratio / lead, rad/m):
 *   tau_cmd = tau_ff + Kp_w (w_cmd - w) + Ki_w e_int
 *   tau_sat = tau_cmd clamped to +-peak_torque
 *   e_int'  = w_cmd - w, but 0 while saturated with the error driving further in (anti-windup)
 *   tau     = tau_sat (T_current = 0), or tau' = (tau_sat - tau) / T_current
 * and the mechanism with the drive (gt_forward_dynamics, the pose by warm FK):
 *   (M_q + J_r n^2) q_ddot = n tau - b q_dot - c tanh(q_dot / v_band) - b_q(q, q_dot).
 * With Kp_w = Ki_w = 0 and T_current = 0 the motor torque is tau_ff exactly (within peak_torque).
 *
 * Substeps: the fastest linear mode at q_start, lambda = the largest eigenvalue of
 * (M_q + J_r n^2)^-1 diag(Kp_w n^2 + b + c / v_band) (power iteration), times 1.3 for the
 * workspace, plus 1 / T_current; substeps = max(1, ceil(step lambda / 0.8)).
 *
 * Stopping: where the right-hand side fails (FK does not converge, a singular pose) the substep
 * is retried once in two halves; if that fails too, the state stays at the step's start, status
 * says why, the FMU logs it and doStep returns Discard, with terminateSimulation (FMI 3) and
 * fmi2Terminated (FMI 2) true. A limit (joint_limit, collision) and saturation are reported in
 * status, not stopped at.
 */
#include <math.h>
#include <string.h>

#include "dynamic_plant_data.h"
#include "fmu_core.h"

#define DP_STATES 20
#define DP_MAX_SUBSTEPS 10000
#define DP_RATE_MARGIN 1.3      /* the rate at q_start, for the workspace */
#define DP_STEP_RATE 0.8        /* h lambda per substep */
#define DP_POWER_ITERATIONS 60
#define DP_SATURATED 9          /* status: a drive's command past peak_torque (gantrytau/fmu/variables.py) */

typedef struct {
    double w_cmd[5], tau_ff[5], kp[5], ki[5], t_current;
} dp_inputs;

static void dp_inputs_of(const fmu_instance *m, dp_inputs *in)
{
    int i;
    for (i = 0; i < 5; ++i) {
        in->w_cmd[i] = m->reals[FMU_REAL_w_cmd + i];
        in->tau_ff[i] = m->reals[FMU_REAL_tau_ff + i];
        in->kp[i] = m->reals[FMU_REAL_Kp_w + i];
        in->ki[i] = m->reals[FMU_REAL_Ki_w + i];
    }
    in->t_current = m->reals[FMU_REAL_T_current];
}

/* the servo drives at (q_dot, e_int): the saturated command, the integrators' rates, and which
 * drives are saturated */
static void dp_drive(const dp_inputs *in, const double q_dot[5], const double e_int[5], double tau_sat[5],
                     double e_rate[5], int saturated[5])
{
    int i;
    for (i = 0; i < 5; ++i) {
        const double error = in->w_cmd[i] - DP_GAIN[i] * q_dot[i];
        const double command = in->tau_ff[i] + in->kp[i] * error + in->ki[i] * e_int[i];
        const double peak = DP_PEAK_TORQUE[i];
        if (command > peak) {
            tau_sat[i] = peak;
            saturated[i] = 1;
            e_rate[i] = error > 0.0 ? 0.0 : error;
        } else if (command < -peak) {
            tau_sat[i] = -peak;
            saturated[i] = 1;
            e_rate[i] = error < 0.0 ? 0.0 : error;
        } else {
            tau_sat[i] = command;
            saturated[i] = 0;
            e_rate[i] = error;
        }
    }
}

/* y = (q, q_dot, e_int, current): dy, and guess updated to the pose at y */
static gt_status dp_rates(const dp_inputs *in, const double y[DP_STATES], double guess[6], double dy[DP_STATES])
{
    double tau_sat[5], e_rate[5], pose[6], q_ddot[5];
    int saturated[5], i;
    gt_status status;
    dp_drive(in, y + 5, y + 10, tau_sat, e_rate, saturated);
    status = gt_forward_dynamics(guess, y, y + 5, in->t_current > 0.0 ? y + 15 : tau_sat, DP_INERTIAL, DP_TUBES,
                                 DP_GRAVITY, DP_ROTOR_INERTIA, DP_VISCOUS, DP_COULOMB, DP_V_BAND, DP_GAIN, pose, q_ddot,
                                 NULL, NULL);
    if (status != GT_OK) return status;
    for (i = 0; i < 6; ++i) guess[i] = pose[i];
    for (i = 0; i < 5; ++i) {
        dy[i] = y[5 + i];
        dy[5 + i] = q_ddot[i];
        dy[10 + i] = e_rate[i];
        dy[15 + i] = in->t_current > 0.0 ? (tau_sat[i] - y[15 + i]) / in->t_current : 0.0;
    }
    return GT_OK;
}

/* one classical RK4 step of h; y and guess unchanged when a stage fails */
static gt_status dp_rk4(const dp_inputs *in, double y[DP_STATES], double guess[6], double h)
{
    double k1[DP_STATES], k2[DP_STATES], k3[DP_STATES], k4[DP_STATES], stage[DP_STATES], pose[6];
    gt_status status;
    int i;
    memcpy(pose, guess, sizeof pose);
    status = dp_rates(in, y, pose, k1);
    for (i = 0; i < DP_STATES && status == GT_OK; ++i) stage[i] = y[i] + 0.5 * h * k1[i];
    if (status == GT_OK) status = dp_rates(in, stage, pose, k2);
    for (i = 0; i < DP_STATES && status == GT_OK; ++i) stage[i] = y[i] + 0.5 * h * k2[i];
    if (status == GT_OK) status = dp_rates(in, stage, pose, k3);
    for (i = 0; i < DP_STATES && status == GT_OK; ++i) stage[i] = y[i] + h * k3[i];
    if (status == GT_OK) status = dp_rates(in, stage, pose, k4);
    if (status != GT_OK) return status;
    for (i = 0; i < DP_STATES; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    memcpy(guess, pose, sizeof pose);
    return GT_OK;
}

/* a substep, retried once in two halves where it fails (a stage off the reachable set can be the
 * step size's doing); y and guess unchanged when both fail */
static gt_status dp_substep(const dp_inputs *in, double y[DP_STATES], double guess[6], double h)
{
    double saved_y[DP_STATES], saved_guess[6];
    gt_status status = dp_rk4(in, y, guess, h);
    if (status == GT_OK) return GT_OK;
    memcpy(saved_y, y, sizeof saved_y);
    memcpy(saved_guess, guess, sizeof saved_guess);
    status = dp_rk4(in, y, guess, 0.5 * h);
    if (status == GT_OK) status = dp_rk4(in, y, guess, 0.5 * h);
    if (status != GT_OK) {
        memcpy(y, saved_y, sizeof saved_y);
        memcpy(guess, saved_guess, sizeof saved_guess);
    }
    return status;
}

/* The outputs at the state in the instance (q, q_dot, the drives' states), the pose by FK from
 * guess: tcp, tau, saturated, status (the limits' verdict, else saturation, else 0). FK's status
 * when it fails (nothing written then). */
static gt_status dp_measure(fmu_instance *m, const double guess[6])
{
    double q[5], q_dot[5], pose[6], tau_sat[5], e_rate[5], margins[GT_LIMIT_COUNT];
    int saturated[5], any = 0, first, i, iterations;
    dp_inputs in;
    gt_solution solution;
    gt_status status, verdict;
    for (i = 0; i < 5; ++i) {
        q[i] = m->reals[FMU_REAL_q + i];
        q_dot[i] = m->reals[FMU_REAL_q_dot + i];
    }
    status = gt_fk(q, guess, pose, &iterations);
    if (status != GT_OK) return status;
    dp_inputs_of(m, &in);
    dp_drive(&in, q_dot, m->model.e_int, tau_sat, e_rate, saturated);
    for (i = 0; i < 6; ++i) {
        m->reals[FMU_REAL_tcp + i] = pose[i];
        m->model.pose6[i] = pose[i];
    }
    for (i = 0; i < 5; ++i) {
        m->reals[FMU_REAL_tau + i] = in.t_current > 0.0 ? m->model.current[i] : tau_sat[i];
        m->booleans[FMU_BOOLEAN_saturated + i] = saturated[i];
        any |= saturated[i];
    }
    memset(&solution, 0, sizeof solution);
    solution.beta = pose[4];
    for (i = 0; i < 5; ++i) solution.q[i] = q[i];
    {
        const double pose5[5] = { pose[0], pose[1], pose[2], pose[3], pose[5] };
        verdict = gt_limit_margins(pose5, &solution, margins, &first);
    }
    if (verdict != GT_OK) {
        if (m->integers[FMU_INTEGER_status] != (int)verdict)
            fmu_log(m, FMU_WARNING, "t = %g: the machine is past a limit: %s %s by %g", m->time, gt_status_name(verdict),
                    gt_limit_name(first), first >= 0 ? -margins[first] : 0.0);
        m->integers[FMU_INTEGER_status] = (int)verdict;
    } else if (any) {
        if (m->integers[FMU_INTEGER_status] != DP_SATURATED)
            fmu_log(m, FMU_WARNING, "t = %g: a drive's torque command is past its peak torque: saturated", m->time);
        m->integers[FMU_INTEGER_status] = DP_SATURATED;
    } else {
        m->integers[FMU_INTEGER_status] = 0;
    }
    return GT_OK;
}

/* x := a^-1 x for the 5x5 a (copied), partial pivoting; 0 when singular */
static int dp_solve5(const double a_in[25], double x[5])
{
    double a[25];
    int i, j, k;
    memcpy(a, a_in, sizeof a);
    for (k = 0; k < 5; ++k) {
        int p = k;
        for (i = k + 1; i < 5; ++i) {
            if (fabs(a[i * 5 + k]) > fabs(a[p * 5 + k])) p = i;
        }
        if (!(fabs(a[p * 5 + k]) > 0.0)) return 0;
        if (p != k) {
            double t;
            for (j = 0; j < 5; ++j) {
                t = a[k * 5 + j];
                a[k * 5 + j] = a[p * 5 + j];
                a[p * 5 + j] = t;
            }
            t = x[k];
            x[k] = x[p];
            x[p] = t;
        }
        for (i = k + 1; i < 5; ++i) {
            const double l = a[i * 5 + k] / a[k * 5 + k];
            for (j = k; j < 5; ++j) a[i * 5 + j] -= l * a[k * 5 + j];
            x[i] -= l * x[k];
        }
    }
    for (i = 4; i >= 0; --i) {
        for (j = i + 1; j < 5; ++j) x[i] -= a[i * 5 + j] * x[j];
        x[i] /= a[i * 5 + i];
    }
    return 1;
}

/* the substep rule's rate at q (pose6 its FK): see the top */
static double dp_rate(const fmu_instance *m, const double q[5], const double pose6[6])
{
    static const double zero5[5] = { 0.0, 0.0, 0.0, 0.0, 0.0 };
    double pose[6], q_ddot[5], m_q[25], b_q[5], d[5], v[5], lambda = 0.0;
    int i, k;
    if (gt_forward_dynamics(pose6, q, zero5, zero5, DP_INERTIAL, DP_TUBES, DP_GRAVITY, DP_ROTOR_INERTIA, DP_VISCOUS,
                            DP_COULOMB, DP_V_BAND, DP_GAIN, pose, q_ddot, m_q, b_q) != GT_OK) {
        lambda = 1e6; /* unknown: as many substeps as allowed */
    } else {
        for (i = 0; i < 5; ++i) {
            m_q[i * 6] += DP_ROTOR_INERTIA[i] * DP_GAIN[i] * DP_GAIN[i];
            d[i] = m->reals[FMU_REAL_Kp_w + i] * DP_GAIN[i] * DP_GAIN[i] + DP_VISCOUS[i] + DP_COULOMB[i] / DP_V_BAND;
            v[i] = 1.0;
        }
        /* M^-1 D has real, non-negative eigenvalues (similar to D^1/2 M^-1 D^1/2) */
        for (k = 0; k < DP_POWER_ITERATIONS; ++k) {
            double size = 0.0;
            for (i = 0; i < 5; ++i) v[i] *= d[i];
            if (!dp_solve5(m_q, v)) break;
            for (i = 0; i < 5; ++i) size = fmax(size, fabs(v[i]));
            if (!(size > 0.0) || !isfinite(size)) break;
            lambda = size;
            for (i = 0; i < 5; ++i) v[i] /= size;
        }
        lambda *= DP_RATE_MARGIN;
    }
    if (m->reals[FMU_REAL_T_current] > 0.0) lambda += 1.0 / m->reals[FMU_REAL_T_current];
    return lambda;
}

void model_reset(fmu_instance *m)
{
    memset(&m->model, 0, sizeof m->model);
}

fmu_status model_initialize(fmu_instance *m)
{
    double tau_sat[5], e_rate[5], pose[6];
    int saturated[5], i, iterations;
    dp_inputs in;
    gt_status status;
    model_reset(m);
    for (i = 0; i < 5; ++i) {
        m->reals[FMU_REAL_q + i] = m->reals[FMU_REAL_q_start + i];
        m->reals[FMU_REAL_q_dot + i] = 0.0;
    }
    status = gt_fk(m->reals + FMU_REAL_q, NULL, pose, &iterations);
    if (status != GT_OK) {
        m->integers[FMU_INTEGER_status] = (int)status;
        fmu_log(m, FMU_ERROR, "q_start has no forward kinematics solution near the home pose (%s)",
                gt_status_name(status));
        return FMU_ERROR;
    }
    /* the current loops start at the command (at rest): tau = tau_sat at t = 0 */
    dp_inputs_of(m, &in);
    dp_drive(&in, m->reals + FMU_REAL_q_dot, m->model.e_int, tau_sat, e_rate, saturated);
    for (i = 0; i < 5; ++i) m->model.current[i] = tau_sat[i];
    m->model.rate = dp_rate(m, m->reals + FMU_REAL_q, pose);
    m->integers[FMU_INTEGER_status] = 0;
    if (dp_measure(m, pose) != GT_OK) {
        fmu_log(m, FMU_ERROR, "q_start: forward kinematics failed");
        return FMU_ERROR;
    }
    return FMU_OK;
}

fmu_status model_do_step(fmu_instance *m, double time, double step)
{
    double y[DP_STATES], guess[6], substeps_real;
    int substeps, k, i;
    dp_inputs in;
    gt_status status = GT_OK;
    if (m->model.terminate_simulation) {
        fmu_log(m, FMU_DISCARD, "t = %g: the plant stopped before (status %d): no further steps", time,
                m->integers[FMU_INTEGER_status]);
        return FMU_DISCARD;
    }
    dp_inputs_of(m, &in);
    for (i = 0; i < 5; ++i) {
        y[i] = m->reals[FMU_REAL_q + i];
        y[5 + i] = m->reals[FMU_REAL_q_dot + i];
        y[10 + i] = m->model.e_int[i];
        y[15 + i] = m->model.current[i];
    }
    memcpy(guess, m->model.pose6, sizeof guess);
    substeps_real = ceil(step * m->model.rate / DP_STEP_RATE);
    substeps = !(substeps_real >= 1.0) ? 1 : substeps_real > DP_MAX_SUBSTEPS ? DP_MAX_SUBSTEPS : (int)substeps_real;
    for (k = 0; k < substeps && status == GT_OK; ++k) status = dp_substep(&in, y, guess, step / substeps);
    if (status == GT_OK) {
        double saved[20];
        for (i = 0; i < 5; ++i) {
            saved[i] = m->reals[FMU_REAL_q + i];
            saved[5 + i] = m->reals[FMU_REAL_q_dot + i];
            saved[10 + i] = m->model.e_int[i];
            saved[15 + i] = m->model.current[i];
        }
        for (i = 0; i < 5; ++i) {
            m->reals[FMU_REAL_q + i] = y[i];
            m->reals[FMU_REAL_q_dot + i] = y[5 + i];
            m->model.e_int[i] = y[10 + i];
            m->model.current[i] = y[15 + i];
        }
        status = dp_measure(m, guess);
        if (status != GT_OK) { /* the end of the step has no pose: back to its start */
            for (i = 0; i < 5; ++i) {
                m->reals[FMU_REAL_q + i] = saved[i];
                m->reals[FMU_REAL_q_dot + i] = saved[5 + i];
                m->model.e_int[i] = saved[10 + i];
                m->model.current[i] = saved[15 + i];
            }
        }
    }
    if (status != GT_OK) {
        m->integers[FMU_INTEGER_status] = (int)status;
        m->model.terminate_simulation = 1;
        fmu_log(m, FMU_DISCARD, "t = %g: the plant stopped: %s in the step of %g s (the motion left the reachable set); "
                "the state of t = %g is kept", time, gt_status_name(status), step, time);
        return FMU_DISCARD;
    }
    return FMU_OK;
}
