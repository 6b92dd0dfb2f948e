/*
 * The batch functions of gantrytau_batch.h: loops over the single-pose functions of
 * gantrytau.c, shared among POSIX threads when asked.
 *
 * Every pose of an IK, Jacobian or constraint batch is solved on its own, so any sharing gives
 * the same results as one thread. The caller's thread and its workers take chunks of
 * GT_BATCH_CHUNK poses in turn from a shared counter, so a worker that starts late does less
 * rather than holding the caller up. Tracking and warm-started FK depend on the pose before,
 * so they run in order in the caller. A thread that cannot be started is not an error: the
 * caller takes its chunks.
 *
 * Linux puts a new thread on its creator's CPU, where it waits until the caller is done (so a
 * batch on 2 threads would take as long as on 1). So on Linux each worker starts on
 * another CPU of the process's set and then takes the whole set back, and the caller waits for
 * the workers' end polling (gt_join).
 *
 * Starting a thread costs its creator tens of microseconds, and the new one starts tens later:
 * not small beside a batch of a thousand poses. A gt_pool keeps its workers between calls,
 * asleep on a condition variable; a batch on it wakes them instead. On Linux a waking thread
 * goes to its waker's CPU when it may (so it would wait there as a new one does), so each pool
 * worker is held to another CPU than its caller's, and moved when a call comes from another.
 */
#if defined(__linux__)
#define _GNU_SOURCE
#include <sched.h>
#else
#define _POSIX_C_SOURCE 200112L
#endif
#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <stddef.h>
#include <stdint.h>

#include "gantrytau_batch.h"
#include "gantrytau_threads.inc"

static gt_job gt_empty_job(gt_job_kind kind, gt_status status[])
{
    gt_job job = { GT_JOB_IK, NULL, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL };
    job.kind = kind;
    job.status = status;
    return job;
}

static gt_status gt_ik_batch_on(gt_pool *pool, const double poses[][5], int n, int mode, int threads,
                                gt_solution solutions[], gt_status status[], int link[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || status == NULL || link == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_IK, status);
    job.poses = poses;
    job.mode = mode;
    job.solutions = solutions;
    job.link = link;
    gt_run(&job, n, threads, pool);
    return GT_OK;
}

static gt_status gt_ik_all_batch_on(gt_pool *pool, const double poses[][5], int n, int threads,
                                    gt_solution solutions[][GT_MAX_SOLUTIONS], int count[], gt_status status[],
                                    int link[])
{
    gt_job job;
    if (n < 0 || threads < 0
        || (n > 0 && (poses == NULL || solutions == NULL || count == NULL || status == NULL || link == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_IK_ALL, status);
    job.poses = poses;
    job.all_solutions = solutions;
    job.count = count;
    job.link = link;
    gt_run(&job, n, threads, pool);
    return GT_OK;
}

gt_status gt_ik_track_batch(const double poses[][5], int n, int mode, double beta_start, gt_solution solutions[],
                            gt_status status[], int link[])
{
    double beta = beta_start;
    int i;
    if (n < 0 || (n > 0 && (poses == NULL || solutions == NULL || status == NULL || link == NULL)))
        return GT_INVALID_INPUT;
    for (i = 0; i < n; ++i) {
        status[i] = gt_ik_track(poses[i], mode, beta, &solutions[i], &link[i]);
        if (status[i] == GT_OK)
            beta = solutions[i].beta;
    }
    return GT_OK;
}

static gt_status gt_jacobians_batch_on(gt_pool *pool, const double poses[][5], const gt_solution solutions[], int n,
                                       int threads, double j5x5[][25], double j5x6[][30], gt_status status[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_JACOBIANS, status);
    job.poses = poses;
    job.given = solutions;
    job.j5x5 = j5x5;
    job.j5x6 = j5x6;
    gt_run(&job, n, threads, pool);
    return GT_OK;
}

static gt_status gt_limit_margins_batch_on(gt_pool *pool, const double poses[][5], const gt_solution solutions[],
                                           int n, int threads, double margins[][GT_LIMIT_COUNT], gt_status status[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || margins == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_LIMIT_MARGINS, status);
    job.poses = poses;
    job.given = solutions;
    job.margins = margins;
    gt_run(&job, n, threads, pool);
    return GT_OK;
}

gt_status gt_fk_track_batch(const double q[][5], int n, const double guess6[6], double poses6[][6], int iterations[],
                            gt_status status[])
{
    double last[6];
    const double *guess = guess6;
    int i, k;
    if (n < 0 || (n > 0 && (q == NULL || poses6 == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    for (i = 0; i < n; ++i) {
        status[i] = gt_fk(q[i], guess, poses6[i], iterations ? &iterations[i] : NULL);
        if (status[i] == GT_OK) {
            for (k = 0; k < 6; ++k)
                last[k] = poses6[i][k];
            guess = last;
        }
    }
    return GT_OK;
}

static gt_status gt_constraints_batch_on(gt_pool *pool, const double poses6[][6], const double q[][5], int n,
                                         int threads, double phi[][6], double dphi_dpose[][36], double dphi_dq[][30],
                                         gt_status status[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses6 == NULL || q == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_CONSTRAINTS, status);
    job.poses6 = poses6;
    job.q = q;
    job.phi = phi;
    job.dphi_dpose = dphi_dpose;
    job.dphi_dq = dphi_dq;
    gt_run(&job, n, threads, pool);
    return GT_OK;
}

gt_status gt_ik_batch(const double poses[][5], int n, int mode, int threads, gt_solution solutions[],
                      gt_status status[], int link[])
{
    return gt_ik_batch_on(NULL, poses, n, mode, threads, solutions, status, link);
}

gt_status gt_pool_ik_batch(gt_pool *pool, const double poses[][5], int n, int mode, gt_solution solutions[],
                           gt_status status[], int link[])
{
    return pool == NULL ? GT_INVALID_INPUT : gt_ik_batch_on(pool, poses, n, mode, pool->threads, solutions, status,
                                                            link);
}

gt_status gt_ik_all_batch(const double poses[][5], int n, int threads, gt_solution solutions[][GT_MAX_SOLUTIONS],
                          int count[], gt_status status[], int link[])
{
    return gt_ik_all_batch_on(NULL, poses, n, threads, solutions, count, status, link);
}

gt_status gt_pool_ik_all_batch(gt_pool *pool, const double poses[][5], int n,
                               gt_solution solutions[][GT_MAX_SOLUTIONS], int count[], gt_status status[], int link[])
{
    return pool == NULL ? GT_INVALID_INPUT : gt_ik_all_batch_on(pool, poses, n, pool->threads, solutions, count,
                                                                status, link);
}

gt_status gt_jacobians_batch(const double poses[][5], const gt_solution solutions[], int n, int threads,
                             double j5x5[][25], double j5x6[][30], gt_status status[])
{
    return gt_jacobians_batch_on(NULL, poses, solutions, n, threads, j5x5, j5x6, status);
}

gt_status gt_pool_jacobians_batch(gt_pool *pool, const double poses[][5], const gt_solution solutions[], int n,
                                  double j5x5[][25], double j5x6[][30], gt_status status[])
{
    return pool == NULL ? GT_INVALID_INPUT : gt_jacobians_batch_on(pool, poses, solutions, n, pool->threads, j5x5,
                                                                   j5x6, status);
}

gt_status gt_limit_margins_batch(const double poses[][5], const gt_solution solutions[], int n, int threads,
                                 double margins[][GT_LIMIT_COUNT], gt_status status[])
{
    return gt_limit_margins_batch_on(NULL, poses, solutions, n, threads, margins, status);
}

gt_status gt_pool_limit_margins_batch(gt_pool *pool, const double poses[][5], const gt_solution solutions[], int n,
                                      double margins[][GT_LIMIT_COUNT], gt_status status[])
{
    return pool == NULL ? GT_INVALID_INPUT : gt_limit_margins_batch_on(pool, poses, solutions, n, pool->threads,
                                                                       margins, status);
}

gt_status gt_constraints_batch(const double poses6[][6], const double q[][5], int n, int threads, double phi[][6],
                               double dphi_dpose[][36], double dphi_dq[][30], gt_status status[])
{
    return gt_constraints_batch_on(NULL, poses6, q, n, threads, phi, dphi_dpose, dphi_dq, status);
}

gt_status gt_pool_constraints_batch(gt_pool *pool, const double poses6[][6], const double q[][5], int n,
                                    double phi[][6], double dphi_dpose[][36], double dphi_dq[][30], gt_status status[])
{
    return pool == NULL ? GT_INVALID_INPUT : gt_constraints_batch_on(pool, poses6, q, n, pool->threads, phi,
                                                                     dphi_dpose, dphi_dq, status);
}
