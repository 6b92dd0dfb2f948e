/*
 * The batch functions of gantrytau_batch.h: loops over the single-pose functions of
 * gantrytau.c, split over POSIX threads when asked.
 *
 * Every pose of an IK, Jacobian or constraint batch is solved on its own, so any split gives
 * the same results as one thread; the split is contiguous (part k of T holds poses
 * n*k/T .. n*(k+1)/T - 1) and the caller's thread does part 0. Tracking and warm-started FK
 * depend on the pose before, so they run in order in the caller. A thread that cannot be
 * started is not an error: its part runs in the caller.
 */
#define _POSIX_C_SOURCE 200112L
#include <pthread.h>
#include <stddef.h>

#include "gantrytau_batch.h"

typedef enum { GT_JOB_IK, GT_JOB_IK_ALL, GT_JOB_JACOBIANS, GT_JOB_LIMIT_MARGINS, GT_JOB_CONSTRAINTS } gt_job_kind;

/* One batch call's arguments; each part of it runs gt_run_pose over its own range. */
typedef struct {
    gt_job_kind kind;
    const double (*poses)[5];
    int mode;
    gt_solution *solutions;
    gt_solution (*all_solutions)[GT_MAX_SOLUTIONS];
    const gt_solution *given;
    int *count;
    int *link;
    double (*j5x5)[25];
    double (*j5x6)[30];
    const double (*poses6)[6];
    const double (*q)[5];
    double (*phi)[6];
    double (*dphi_dpose)[36];
    double (*dphi_dq)[30];
    double (*margins)[GT_LIMIT_COUNT];
    gt_status *status;
} gt_job;

typedef struct {
    const gt_job *job;
    int begin, end;
} gt_part;

static void gt_run_pose(const gt_job *job, int i)
{
    switch (job->kind) {
    case GT_JOB_IK:
        job->status[i] = gt_ik(job->poses[i], job->mode, &job->solutions[i], &job->link[i]);
        break;
    case GT_JOB_IK_ALL:
        job->status[i] = gt_ik_all(job->poses[i], job->all_solutions[i], &job->count[i], &job->link[i]);
        break;
    case GT_JOB_JACOBIANS:
        job->status[i] = gt_jacobians(job->poses[i], &job->given[i], job->j5x5 ? job->j5x5[i] : NULL,
                                      job->j5x6 ? job->j5x6[i] : NULL);
        break;
    case GT_JOB_LIMIT_MARGINS:
        job->status[i] = gt_limit_margins(job->poses[i], &job->given[i], job->margins[i], NULL);
        break;
    case GT_JOB_CONSTRAINTS:
        job->status[i] = gt_constraints(job->poses6[i], job->q[i], job->phi ? job->phi[i] : NULL,
                                        job->dphi_dpose ? job->dphi_dpose[i] : NULL,
                                        job->dphi_dq ? job->dphi_dq[i] : NULL);
        break;
    }
}

static void *gt_run_part(void *argument)
{
    const gt_part *part = (const gt_part *)argument;
    int i;
    for (i = part->begin; i < part->end; ++i)
        gt_run_pose(part->job, i);
    return NULL;
}

static void gt_run(const gt_job *job, int n, int threads)
{
    gt_part parts[GT_BATCH_MAX_THREADS];
    pthread_t workers[GT_BATCH_MAX_THREADS];
    int started[GT_BATCH_MAX_THREADS];
    int k;
    if (threads > GT_BATCH_MAX_THREADS)
        threads = GT_BATCH_MAX_THREADS;
    if (threads > n)
        threads = n;
    if (threads < 1)
        threads = 1;
    for (k = 0; k < threads; ++k) {
        parts[k].job = job;
        parts[k].begin = (int)((long long)n * k / threads);
        parts[k].end = (int)((long long)n * (k + 1) / threads);
        started[k] = 0;
    }
    for (k = 1; k < threads; ++k)
        started[k] = pthread_create(&workers[k], NULL, gt_run_part, &parts[k]) == 0;
    gt_run_part(&parts[0]);
    for (k = 1; k < threads; ++k) {
        if (started[k])
            pthread_join(workers[k], NULL);
        else
            gt_run_part(&parts[k]);
    }
}

static gt_job gt_empty_job(gt_job_kind kind, gt_status status[])
{
    gt_job job = { GT_JOB_IK, NULL, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL };
    job.kind = kind;
    job.status = status;
    return job;
}

gt_status gt_ik_batch(const double poses[][5], int n, int mode, int threads, gt_solution solutions[], gt_status status[],
                      int link[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || status == NULL || link == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_IK, status);
    job.poses = poses;
    job.mode = mode;
    job.solutions = solutions;
    job.link = link;
    gt_run(&job, n, threads);
    return GT_OK;
}

gt_status gt_ik_all_batch(const double poses[][5], int n, int threads, gt_solution solutions[][GT_MAX_SOLUTIONS],
                          int count[], gt_status status[], int link[])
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
    gt_run(&job, n, threads);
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

gt_status gt_jacobians_batch(const double poses[][5], const gt_solution solutions[], int n, int threads,
                             double j5x5[][25], double j5x6[][30], gt_status status[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_JACOBIANS, status);
    job.poses = poses;
    job.given = solutions;
    job.j5x5 = j5x5;
    job.j5x6 = j5x6;
    gt_run(&job, n, threads);
    return GT_OK;
}

gt_status gt_limit_margins_batch(const double poses[][5], const gt_solution solutions[], int n, int threads,
                                 double margins[][GT_LIMIT_COUNT], gt_status status[])
{
    gt_job job;
    if (n < 0 || threads < 0 || (n > 0 && (poses == NULL || solutions == NULL || margins == NULL || status == NULL)))
        return GT_INVALID_INPUT;
    job = gt_empty_job(GT_JOB_LIMIT_MARGINS, status);
    job.poses = poses;
    job.given = solutions;
    job.margins = margins;
    gt_run(&job, n, threads);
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

gt_status gt_constraints_batch(const double poses6[][6], const double q[][5], int n, int threads, double phi[][6],
                               double dphi_dpose[][36], double dphi_dq[][30], gt_status status[])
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
    gt_run(&job, n, threads);
    return GT_OK;
}
