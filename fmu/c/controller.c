/*
 * GantryTauController: path planner -> tracking IK -> feed-forward through the 5x5 Jacobian
 * -> P position loop per actuator -> motor speed commands (seed chapter 4, Fig. 4.1).
 *
 * Timing (a Jacobi master: both FMUs step from the values exchanged at t_k): the plant holds
 * over [t_k, t_k+1] the command output at t_k. So doStep(t_k, h) computes the command for
 * [t_k+1, t_k+2]: feed-forward from the reference over that interval, and the P term on the
 * position error measured at t_k against the reference at t_k.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "drive_train.h"
#include "fmu_core.h"

void model_reset(fmu_instance *m)
{
    memset(&m->model, 0, sizeof m->model);
    m->model.beta = NAN;
}

/* The layout PathProgram.resource_text writes (gantrytau/path/program.py documents it). The
 * values are the planner's to check (gt_path_plan); the count only against the buffer. */
static int read_program(FILE *handle, controller_program *program)
{
    gt_path_options *options = &program->options;
    char word[32];
    int version = 0, i, k;
    if (fscanf(handle, "%31s %d", word, &version) != 2 || strcmp(word, "gantrytau-path") != 0 || version != 1
        || fscanf(handle, "%31s %d", word, &program->loops) != 2 || strcmp(word, "loops") != 0
        || fscanf(handle, "%31s %lf %lf %lf %d", word, &options->ori_speed, &options->ori_accel, &options->max_accel,
                  &options->seed_compatible) != 5 || strcmp(word, "options") != 0
        || fscanf(handle, "%31s %d", word, &program->n_moves) != 2 || strcmp(word, "moves") != 0
        || program->n_moves > GT_PATH_MAX_POINTS) {
        return 0;
    }
    for (i = 0; i < program->n_moves; ++i) {
        for (k = 0; k < 7; ++k) {
            if (fscanf(handle, "%lf", &program->moves[i][k]) != 1) return 0;
        }
    }
    return 1;
}

/* tstep is Appendix C's Tstep; only a seed_compatible path uses it */
static gt_status plan_path(fmu_instance *m, double tstep)
{
    controller_program *program = &m->model.program;
    program->options.seed_tstep = tstep;
    return gt_path_plan((const double(*)[7])program->moves, program->n_moves, program->loops, &program->options,
                        &m->model.path);
}

static fmu_status load_path(fmu_instance *m, const char *file)
{
    gt_status status;
    int readable;
    FILE *handle = fopen(file, "r");
    if (handle == NULL) {
        fmu_log(m, FMU_ERROR, "path: no path program \"%s\" in the resources (cannot open %s); available: %s",
                m->strings[FMU_STRING_path], file, FMU_PATH_PROGRAMS);
        return FMU_ERROR;
    }
    readable = read_program(handle, &m->model.program);
    fclose(handle);
    if (!readable) {
        fmu_log(m, FMU_ERROR, "path: %s is not a gantrytau-path 1 file (PathProgram.resource_text)", file);
        return FMU_ERROR;
    }
    /* Tstep is the communication step, unknown before the first doStep, which plans a
     * seed_compatible path again with it; the outputs at the start time use Tstep = 0 */
    status = plan_path(m, 0.0);
    if (status != GT_OK) {
        fmu_log(m, FMU_ERROR, "path: the planner refuses %s: %s", file, gt_status_name(status));
        return FMU_ERROR;
    }
    return FMU_OK;
}

/* Appendix C's Tstep is its sampling period, so a seed_compatible path takes the step's. */
static gt_status plan_for_step(fmu_instance *m, double step)
{
    const gt_path_options *options = &m->model.program.options;
    if (!options->seed_compatible || options->seed_tstep == step) return GT_OK;
    m->model.ahead_valid = 0; /* evaluated with the previous Tstep */
    return plan_path(m, step);
}

/* The reference at time t: pose from the planner, q by tracking IK, qd = J5x5 * velocity. */
static gt_status reference_at(fmu_instance *m, double t, controller_reference *r)
{
    double velocity[5], acceleration[5], j5x5[25];
    gt_solution solution;
    int link = GT_LINK_NONE, row, col;
    gt_status status;
    gt_path_evaluate(&m->model.path, t, r->pose, velocity, acceleration, NULL);
    status = isnan(m->model.beta) ? gt_ik(r->pose, 0, &solution, &link)
                                  : gt_ik_track(r->pose, 0, m->model.beta, &solution, &link);
    if (status == GT_OK) status = gt_jacobians(r->pose, &solution, j5x5, NULL);
    if (status != GT_OK) {
        if (status == GT_JOINT_LIMIT || status == GT_COLLISION) /* which limit, and by how much (m or rad) */
            fmu_log(m, FMU_WARNING, "t = %g: the reference pose (%g, %g, %g, %g, %g) is past a limit: %s %s by %g", t,
                    r->pose[0], r->pose[1], r->pose[2], r->pose[3], r->pose[4], gt_status_name(status),
                    gt_limit_name(solution.limit), solution.excess);
        else
            fmu_log(m, FMU_WARNING, "t = %g: the reference pose (%g, %g, %g, %g, %g) has no usable IK: %s %s", t,
                    r->pose[0], r->pose[1], r->pose[2], r->pose[3], r->pose[4], gt_status_name(status),
                    gt_link_name(link));
        return status;
    }
    m->model.beta = solution.beta;
    r->time = t;
    r->beta = solution.beta;
    for (row = 0; row < 5; ++row) {
        r->q[row] = solution.q[row];
        r->qd[row] = 0.0;
        for (col = 0; col < 5; ++col) r->qd[row] += j5x5[5 * row + col] * velocity[col];
    }
    return GT_OK;
}

static void publish(fmu_instance *m, const controller_reference *r, double t)
{
    int i;
    for (i = 0; i < 5; ++i) {
        m->reals[FMU_REAL_q_ref + i] = r->q[i];
        m->reals[FMU_REAL_qd_ref + i] = r->qd[i];
        m->reals[FMU_REAL_tcp_ref + i] = r->pose[i];
    }
    m->reals[FMU_REAL_beta_ref] = r->beta;
    m->booleans[FMU_BOOLEAN_done] = t >= m->model.path.total_time;
}

/* w_cmd over the next interval: gain * (feed-forward + Kv * position error). */
static void command(fmu_instance *m, const double feedforward[5], const double error[5])
{
    int i;
    for (i = 0; i < 5; ++i) {
        m->reals[FMU_REAL_w_cmd + i] = drive_gain(m, i) * (feedforward[i] + m->reals[FMU_REAL_Kv] * error[i]);
    }
}

static void stop(fmu_instance *m, gt_status status)
{
    int i;
    for (i = 0; i < 5; ++i) m->reals[FMU_REAL_w_cmd + i] = 0.0;
    m->integers[FMU_INTEGER_status] = (int)status;
}

fmu_status model_initialize(fmu_instance *m)
{
    char file[1400];
    const char *dir = m->resource_directory;
    const size_t length = strlen(dir);
    controller_reference now;
    double feedforward[5], error[5];
    gt_status status;
    int i;
    /* Kv, feedforward, T_v, belt_ratio, lead and q_meas are in their ranges (gantrytau/fmu/variables.py):
     * the core refuses any other value when it is set */
    if (strchr(m->strings[FMU_STRING_path], '/') != NULL || strstr(m->strings[FMU_STRING_path], "..") != NULL) {
        fmu_log(m, FMU_ERROR, "path: \"%s\" must name a path program in the resources, not a file path",
                m->strings[FMU_STRING_path]);
        return FMU_ERROR;
    }
    snprintf(file, sizeof file, "%s%s%s.path", dir, (length > 0 && dir[length - 1] == '/') ? "" : "/",
             m->strings[FMU_STRING_path]);
    if (load_path(m, file) != FMU_OK) return FMU_ERROR;
    m->model.beta = NAN;
    m->model.ahead_valid = 0;
    status = reference_at(m, m->time, &now);
    if (status != GT_OK) {
        fmu_log(m, FMU_ERROR, "the path's start has no IK solution: %s", gt_status_name(status));
        return FMU_ERROR;
    }
    publish(m, &now, m->time);
    for (i = 0; i < 5; ++i) {
        feedforward[i] = m->integers[FMU_INTEGER_feedforward] > 0 ? now.qd[i] : 0.0;
        error[i] = now.q[i] - m->reals[FMU_REAL_q_meas + i];
    }
    command(m, feedforward, error);
    m->integers[FMU_INTEGER_status] = 0;
    m->model.ahead_valid = 0;
    return FMU_OK;
}

/* The reference at time + step: the previous step's look-ahead when it was computed for then. */
static gt_status next_reference(fmu_instance *m, double time, double step, controller_reference *r)
{
    if (m->model.ahead_valid && fabs(m->model.ahead.time - (time + step)) <= 1e-12 * fmax(1.0, time)) {
        *r = m->model.ahead;
        return GT_OK;
    }
    return reference_at(m, time + step, r);
}

fmu_status model_do_step(fmu_instance *m, double time, double step)
{
    controller_reference next, after;
    double feedforward[5], error[5];
    const int mode = m->integers[FMU_INTEGER_feedforward];
    gt_status status = plan_for_step(m, step);
    int i;
    for (i = 0; i < 5; ++i) error[i] = m->reals[FMU_REAL_q_ref + i] - m->reals[FMU_REAL_q_meas + i];
    if (status == GT_OK) status = next_reference(m, time, step, &next);
    if (status == GT_OK) status = reference_at(m, time + 2.0 * step, &after);
    if (status != GT_OK) {
        stop(m, status);
        m->model.ahead_valid = 0;
        return FMU_WARNING;
    }
    for (i = 0; i < 5; ++i) {
        /* the mean speed over [t + h, t + 2h] (trapezoid), and the first-order drive lag */
        feedforward[i] = mode >= 1 ? 0.5 * (next.qd[i] + after.qd[i]) : 0.0;
        if (mode == 2) feedforward[i] += m->reals[FMU_REAL_T_v] * (after.qd[i] - next.qd[i]) / step;
    }
    publish(m, &next, time + step);
    command(m, feedforward, error);
    m->integers[FMU_INTEGER_status] = 0;
    m->model.ahead = after;
    m->model.ahead_valid = 1;
    return FMU_OK;
}
