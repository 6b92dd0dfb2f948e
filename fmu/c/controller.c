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
#include <stdlib.h>
#include <string.h>

#include "fmu_core.h"

#define PI 3.14159265358979323846

void model_reset(fmu_instance *m)
{
    memset(&m->model.path, 0, sizeof m->model.path);
    m->model.beta = NAN;
    m->model.ahead_valid = 0;
}

/* A path program as written by fmu/build.py: "gantrytau-path 1", "loops N", "options
 * ori_speed ori_accel max_accel seed_compatible", "moves N", then N lines of 7 numbers. */
static fmu_status load_path(fmu_instance *m, const char *file)
{
    static double moves[GT_PATH_MAX_POINTS][7];
    gt_path_options options;
    char word[32];
    int version = 0, loops = 0, n = 0, seed = 0, i, k;
    gt_status status;
    FILE *handle = fopen(file, "r");
    if (handle == NULL) {
        fmu_log(m, FMU_ERROR, "path: cannot open %s (is \"%s\" a path program in the resources?)", file,
                m->strings[FMU_STRING_path]);
        return FMU_ERROR;
    }
    memset(&options, 0, sizeof options);
    if (fscanf(handle, "%31s %d", word, &version) != 2 || strcmp(word, "gantrytau-path") != 0 || version != 1
        || fscanf(handle, "%31s %d", word, &loops) != 2 || strcmp(word, "loops") != 0
        || fscanf(handle, "%31s %lf %lf %lf %d", word, &options.ori_speed, &options.ori_accel, &options.max_accel,
                  &seed) != 5 || strcmp(word, "options") != 0
        || fscanf(handle, "%31s %d", word, &n) != 2 || strcmp(word, "moves") != 0 || n < 2 || n > GT_PATH_MAX_POINTS) {
        fclose(handle);
        fmu_log(m, FMU_ERROR, "path: %s is not a gantrytau-path 1 file", file);
        return FMU_ERROR;
    }
    for (i = 0; i < n; ++i) {
        for (k = 0; k < 7; ++k) {
            if (fscanf(handle, "%lf", &moves[i][k]) != 1) {
                fclose(handle);
                fmu_log(m, FMU_ERROR, "path: %s: move %d, value %d is missing or not a number", file, i, k + 1);
                return FMU_ERROR;
            }
        }
    }
    fclose(handle);
    options.seed_compatible = seed;
    options.seed_tstep = 0.001;
    status = gt_path_plan((const double(*)[7])moves, n, loops, &options, &m->model.path);
    if (status != GT_OK) {
        fmu_log(m, FMU_ERROR, "path: the planner refuses %s: %s", file, gt_status_name(status));
        return FMU_ERROR;
    }
    return FMU_OK;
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
        const double gain = 2.0 * PI * m->reals[FMU_REAL_belt_ratio + i] / m->reals[FMU_REAL_lead + i];
        m->reals[FMU_REAL_w_cmd + i] = gain * (feedforward[i] + m->reals[FMU_REAL_Kv] * error[i]);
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
    if (!(m->reals[FMU_REAL_Kv] >= 0.0)) {
        fmu_log(m, FMU_ERROR, "Kv must not be negative, got %g", m->reals[FMU_REAL_Kv]);
        return FMU_ERROR;
    }
    if (m->integers[FMU_INTEGER_feedforward] < 0 || m->integers[FMU_INTEGER_feedforward] > 2) {
        fmu_log(m, FMU_ERROR, "feedforward must be 0, 1 or 2, got %d", m->integers[FMU_INTEGER_feedforward]);
        return FMU_ERROR;
    }
    if (!(m->reals[FMU_REAL_T_v] >= 0.0)) {
        fmu_log(m, FMU_ERROR, "T_v must not be negative, got %g", m->reals[FMU_REAL_T_v]);
        return FMU_ERROR;
    }
    for (i = 0; i < 5; ++i) {
        if (!(m->reals[FMU_REAL_belt_ratio + i] > 0.0) || !(m->reals[FMU_REAL_lead + i] > 0.0)) {
            fmu_log(m, FMU_ERROR, "belt_ratio[%d] and lead[%d] must be positive", i + 1, i + 1);
            return FMU_ERROR;
        }
    }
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

fmu_status model_do_step(fmu_instance *m, double time, double step)
{
    controller_reference next, after;
    double feedforward[5], error[5];
    const int mode = m->integers[FMU_INTEGER_feedforward];
    gt_status status = GT_OK;
    int i;
    for (i = 0; i < 5; ++i) error[i] = m->reals[FMU_REAL_q_ref + i] - m->reals[FMU_REAL_q_meas + i];
    if (m->model.ahead_valid && fabs(m->model.ahead.time - (time + step)) <= 1e-12 * fmax(1.0, time)) {
        next = m->model.ahead;
    } else {
        status = reference_at(m, time + step, &next);
    }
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
