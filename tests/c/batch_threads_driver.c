/* The threaded batch functions of gantrytau_batch.h under ThreadSanitizer (built with
 * -fsanitize=thread by tests/test_batch_threads.py, and strictly without it).
 *
 *     batch_threads_driver [N [REPEATS]]      N poses (500), each thread count REPEATS times (3)
 *
 * On N poses (a deterministic mix of the workspace, the box around it, and a few NaN, inf and
 * out-of-range rows): each of gt_ik_batch, gt_ik_all_batch, gt_jacobians_batch and
 * gt_constraints_batch on 2, 3 and 8 threads, REPEATS times each, into outputs filled with the
 * same garbage first, must give exactly (memcmp) what it gives on 1 thread. Then four threads of
 * the caller's run all six batch functions at once (the threaded ones on 3 threads each), each
 * into its own outputs, and must give the same again: the library keeps no shared mutable
 * state. The same on pools (gt_pool_start) of 2, 3 and 8 threads, each used REPEATS times
 * and for a batch shorter than its workers, and by the four callers at once on one pool
 * (one batch runs on it, the others start threads of their own). Exit 1, naming the function
 * and thread count, on a difference; TSan reports any race. */
#define _POSIX_C_SOURCE 200112L
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gantrytau.h"
#include "gantrytau_batch.h"

#define GARBAGE 0xA5
#define CALLERS 4

/* the inputs, shared (read only) by every thread */
typedef struct {
    int n;
    double (*poses)[5];
    gt_solution *given;  /* the principal IK of each pose: the Jacobians' input */
    double (*poses6)[6]; /* (pose, beta of that IK): the constraints' input */
    double (*q)[5];
} inputs;

/* the outputs of every batch function */
typedef struct {
    gt_solution *ik;
    gt_status *ik_status;
    int *ik_link;
    gt_solution (*all)[GT_MAX_SOLUTIONS];
    int *all_count;
    gt_status *all_status;
    int *all_link;
    double (*j5)[25];
    double (*j6)[30];
    gt_status *jac_status;
    double (*phi)[6];
    double (*dpose)[36];
    double (*dq)[30];
    gt_status *con_status;
    gt_solution *track;
    gt_status *track_status;
    int *track_link;
    double (*fk)[6];
    int *fk_iterations;
    gt_status *fk_status;
} outputs;

static void *allocate(size_t size)
{
    void *p = malloc(size == 0 ? 1 : size);
    if (p == NULL) {
        printf("out of memory\n");
        exit(2);
    }
    memset(p, GARBAGE, size);
    return p;
}

static void allocate_outputs(outputs *o, int n)
{
    const size_t m = (size_t)n;
    o->ik = allocate(m * sizeof *o->ik);
    o->ik_status = allocate(m * sizeof *o->ik_status);
    o->ik_link = allocate(m * sizeof *o->ik_link);
    o->all = allocate(m * sizeof *o->all);
    o->all_count = allocate(m * sizeof *o->all_count);
    o->all_status = allocate(m * sizeof *o->all_status);
    o->all_link = allocate(m * sizeof *o->all_link);
    o->j5 = allocate(m * sizeof *o->j5);
    o->j6 = allocate(m * sizeof *o->j6);
    o->jac_status = allocate(m * sizeof *o->jac_status);
    o->phi = allocate(m * sizeof *o->phi);
    o->dpose = allocate(m * sizeof *o->dpose);
    o->dq = allocate(m * sizeof *o->dq);
    o->con_status = allocate(m * sizeof *o->con_status);
    o->track = allocate(m * sizeof *o->track);
    o->track_status = allocate(m * sizeof *o->track_status);
    o->track_link = allocate(m * sizeof *o->track_link);
    o->fk = allocate(m * sizeof *o->fk);
    o->fk_iterations = allocate(m * sizeof *o->fk_iterations);
    o->fk_status = allocate(m * sizeof *o->fk_status);
}

static void free_outputs(outputs *o)
{
    free(o->ik);
    free(o->ik_status);
    free(o->ik_link);
    free(o->all);
    free(o->all_count);
    free(o->all_status);
    free(o->all_link);
    free(o->j5);
    free(o->j6);
    free(o->jac_status);
    free(o->phi);
    free(o->dpose);
    free(o->dq);
    free(o->con_status);
    free(o->track);
    free(o->track_status);
    free(o->track_link);
    free(o->fk);
    free(o->fk_iterations);
    free(o->fk_status);
}

/* gt_solution field by field, bit for bit (its padding is no output) */
static int same_solutions(const gt_solution *a, const gt_solution *b, size_t count)
{
    size_t i;
    for (i = 0; i < count; ++i) {
        if (memcmp(&a[i].beta, &b[i].beta, sizeof a[i].beta) != 0 || memcmp(a[i].q, b[i].q, sizeof a[i].q) != 0
            || a[i].mode != b[i].mode) {
            return 0;
        }
    }
    return 1;
}

static int same(const void *a, const void *b, size_t size) { return memcmp(a, b, size) == 0; }

static unsigned long long rng_state = 20261212;

static double uniform(double a, double b)
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return a + (b - a) * ((double)(z >> 11) * (1.0 / 9007199254740992.0));
}

static void make_inputs(inputs *in, int n)
{
    int i, k;
    in->n = n;
    in->poses = allocate((size_t)n * sizeof *in->poses);
    in->given = allocate((size_t)n * sizeof *in->given);
    in->poses6 = allocate((size_t)n * sizeof *in->poses6);
    in->q = allocate((size_t)n * sizeof *in->q);
    for (i = 0; i < n; ++i) {
        double *p = in->poses[i];
        if (i % 5 == 4) { /* the box around the workspace: unreachable and singular poses */
            p[0] = uniform(-3.0, 5.0);
            p[1] = uniform(-1.0, 3.0);
            p[2] = uniform(-1.0, 3.0);
            p[3] = uniform(-4.0, 4.0);
            p[4] = uniform(-4.0, 4.0);
        } else { /* the workspace, as a path through it */
            p[0] = 0.3 + 1.6 * (0.5 + 0.5 * sin(0.05 * i)) + uniform(-0.01, 0.01);
            p[1] = uniform(0.6, 1.0);
            p[2] = uniform(0.65, 1.2);
            p[3] = uniform(-0.3, 0.3);
            p[4] = uniform(-0.3, 0.3);
        }
        if (i % 37 == 11) p[i % 5] = NAN;
        if (i % 53 == 7) p[(i + 2) % 5] = -INFINITY;
        if (i % 61 == 3) p[i % 3] = 1e300;
        gt_ik(p, i % 8, &in->given[i], NULL);
        for (k = 0; k < 3; ++k) in->poses6[i][k] = p[k];
        in->poses6[i][3] = p[3];
        in->poses6[i][4] = in->given[i].beta;
        in->poses6[i][5] = p[4];
        for (k = 0; k < 5; ++k) in->q[i][k] = in->given[i].q[k] + (i % 3 == 0 ? 1e-3 * k : 0.0);
    }
}

static void free_inputs(inputs *in)
{
    free(in->poses);
    free(in->given);
    free(in->poses6);
    free(in->q);
}

#define CONST5(a) ((const double (*)[5])(a))
#define CONST6(a) ((const double (*)[6])(a))

static int failures = 0, compared = 0;

static void expect(int ok, const char *function, int threads, const char *what)
{
    ++compared;
    if (ok) return;
    ++failures;
    printf("FAIL %s on %d threads: %s differs from the 1-thread result\n", function, threads, what);
}

/* Each run_ function calls its batch function on threads, or on pool (its threads) when not NULL. */
static void run_ik(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    if ((pool ? gt_pool_ik_batch(pool, CONST5(in->poses), in->n, 3, o->ik, o->ik_status, o->ik_link)
              : gt_ik_batch(CONST5(in->poses), in->n, 3, threads, o->ik, o->ik_status, o->ik_link)) != GT_OK) {
        printf("FAIL gt_ik_batch refused a valid call\n");
        ++failures;
    }
}

static void run_ik_all(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    if ((pool ? gt_pool_ik_all_batch(pool, CONST5(in->poses), in->n, o->all, o->all_count, o->all_status, o->all_link)
              : gt_ik_all_batch(CONST5(in->poses), in->n, threads, o->all, o->all_count, o->all_status, o->all_link))
        != GT_OK) {
        printf("FAIL gt_ik_all_batch refused a valid call\n");
        ++failures;
    }
}

static void run_jacobians(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    if ((pool ? gt_pool_jacobians_batch(pool, CONST5(in->poses), in->given, in->n, o->j5, o->j6, o->jac_status)
              : gt_jacobians_batch(CONST5(in->poses), in->given, in->n, threads, o->j5, o->j6, o->jac_status)) != GT_OK) {
        printf("FAIL gt_jacobians_batch refused a valid call\n");
        ++failures;
    }
}

static void run_constraints(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    if ((pool ? gt_pool_constraints_batch(pool, CONST6(in->poses6), CONST5(in->q), in->n, o->phi, o->dpose, o->dq,
                                          o->con_status)
              : gt_constraints_batch(CONST6(in->poses6), CONST5(in->q), in->n, threads, o->phi, o->dpose, o->dq,
                                     o->con_status)) != GT_OK) {
        printf("FAIL gt_constraints_batch refused a valid call\n");
        ++failures;
    }
}

static void run_tracking(const inputs *in, outputs *o)
{
    if (gt_ik_track_batch(CONST5(in->poses), in->n, 3, 0.2, o->track, o->track_status, o->track_link) != GT_OK
        || gt_fk_track_batch(CONST5(in->q), in->n, NULL, o->fk, o->fk_iterations, o->fk_status) != GT_OK) {
        printf("FAIL a tracking batch refused a valid call\n");
        ++failures;
    }
}

static void run_all(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    run_ik(in, o, threads, pool);
    run_ik_all(in, o, threads, pool);
    run_jacobians(in, o, threads, pool);
    run_constraints(in, o, threads, pool);
    run_tracking(in, o);
}

static void run_threaded(const inputs *in, outputs *o, int threads, gt_pool *pool)
{
    run_ik(in, o, threads, pool);
    run_ik_all(in, o, threads, pool);
    run_jacobians(in, o, threads, pool);
    run_constraints(in, o, threads, pool);
}

/* each of o's outputs against the reference's; the tracking ones when with_tracking */
static void compare(const outputs *r, const outputs *o, int n, int threads, int with_tracking)
{
    const size_t m = (size_t)n;
    expect(same_solutions(r->ik, o->ik, m), "gt_ik_batch", threads, "solutions");
    expect(same(r->ik_status, o->ik_status, m * sizeof *r->ik_status), "gt_ik_batch", threads, "status");
    expect(same(r->ik_link, o->ik_link, m * sizeof *r->ik_link), "gt_ik_batch", threads, "link");
    expect(same_solutions(r->all[0], o->all[0], m * GT_MAX_SOLUTIONS), "gt_ik_all_batch", threads, "solutions");
    expect(same(r->all_count, o->all_count, m * sizeof *r->all_count), "gt_ik_all_batch", threads, "count");
    expect(same(r->all_status, o->all_status, m * sizeof *r->all_status), "gt_ik_all_batch", threads, "status");
    expect(same(r->all_link, o->all_link, m * sizeof *r->all_link), "gt_ik_all_batch", threads, "link");
    expect(same(r->j5, o->j5, m * sizeof *r->j5), "gt_jacobians_batch", threads, "j5x5");
    expect(same(r->j6, o->j6, m * sizeof *r->j6), "gt_jacobians_batch", threads, "j5x6");
    expect(same(r->jac_status, o->jac_status, m * sizeof *r->jac_status), "gt_jacobians_batch", threads, "status");
    expect(same(r->phi, o->phi, m * sizeof *r->phi), "gt_constraints_batch", threads, "phi");
    expect(same(r->dpose, o->dpose, m * sizeof *r->dpose), "gt_constraints_batch", threads, "dphi_dpose");
    expect(same(r->dq, o->dq, m * sizeof *r->dq), "gt_constraints_batch", threads, "dphi_dq");
    expect(same(r->con_status, o->con_status, m * sizeof *r->con_status), "gt_constraints_batch", threads, "status");
    if (!with_tracking) return;
    expect(same_solutions(r->track, o->track, m), "gt_ik_track_batch", threads, "solutions");
    expect(same(r->track_status, o->track_status, m * sizeof *r->track_status), "gt_ik_track_batch", threads, "status");
    expect(same(r->track_link, o->track_link, m * sizeof *r->track_link), "gt_ik_track_batch", threads, "link");
    expect(same(r->fk, o->fk, m * sizeof *r->fk), "gt_fk_track_batch", threads, "poses6");
    expect(same(r->fk_iterations, o->fk_iterations, m * sizeof *r->fk_iterations), "gt_fk_track_batch", threads,
           "iterations");
    expect(same(r->fk_status, o->fk_status, m * sizeof *r->fk_status), "gt_fk_track_batch", threads, "status");
}

/* the rows solved: a batch of nothing but failures would compare nothing of interest */
static int count_ok(const gt_status *status, int n)
{
    int i, ok = 0;
    for (i = 0; i < n; ++i) ok += status[i] == GT_OK;
    return ok;
}

typedef struct {
    const inputs *in;
    outputs out;
    gt_pool *pool; /* shared by the callers, or NULL */
} caller_job;

static void *caller(void *argument)
{
    caller_job *job = (caller_job *)argument;
    run_all(job->in, &job->out, 3, job->pool);
    return NULL;
}

/* the callers' threads at once, each into its own outputs, on pool when not NULL */
static void run_callers(const inputs *in, const outputs *reference, gt_pool *pool)
{
    caller_job jobs[CALLERS];
    pthread_t callers[CALLERS];
    int k, started[CALLERS];
    for (k = 0; k < CALLERS; ++k) {
        jobs[k].in = in;
        jobs[k].pool = pool;
        allocate_outputs(&jobs[k].out, in->n);
        started[k] = pthread_create(&callers[k], NULL, caller, &jobs[k]) == 0;
        if (!started[k]) caller(&jobs[k]);
    }
    for (k = 0; k < CALLERS; ++k) {
        if (started[k]) pthread_join(callers[k], NULL);
        compare(reference, &jobs[k].out, in->n, 3, 1);
        free_outputs(&jobs[k].out);
    }
}

/* a pool of threads in memory of its own, or NULL (a failure counted) */
static gt_pool *start_pool(int threads)
{
    int bytes = 0;
    gt_pool *pool;
    if (gt_pool_size(threads, &bytes) != GT_OK || bytes <= 0) {
        printf("FAIL gt_pool_size(%d) refused\n", threads);
        ++failures;
        return NULL;
    }
    pool = (gt_pool *)allocate((size_t)bytes);
    if (gt_pool_start(pool, bytes, threads) != GT_OK) {
        printf("FAIL gt_pool_start(%d) refused\n", threads);
        ++failures;
        free(pool);
        return NULL;
    }
    return pool;
}

static void stop_pool(gt_pool *pool, int threads)
{
    expect(gt_pool_stop(pool) == GT_OK, "gt_pool_stop", threads, "status");
    free(pool);
}

/* pools of each thread count: used repeats times, then for a batch of fewer chunks than workers */
static void run_pools(const inputs *in, const outputs *reference, const int *thread_counts, int counts, int repeats)
{
    int t, r;
    for (t = 0; t < counts; ++t) {
        gt_pool *pool = start_pool(thread_counts[t]);
        inputs short_batch = *in;
        outputs out;
        if (pool == NULL)
            continue;
        for (r = 0; r < repeats; ++r) {
            allocate_outputs(&out, in->n);
            run_threaded(in, &out, 0, pool);
            compare(reference, &out, in->n, thread_counts[t], 0);
            free_outputs(&out);
        }
        short_batch.n = in->n < 20 ? in->n : 20; /* 2 chunks */
        allocate_outputs(&out, in->n);
        run_threaded(&short_batch, &out, 0, pool);
        compare(reference, &out, short_batch.n, thread_counts[t], 0);
        free_outputs(&out);
        stop_pool(pool, thread_counts[t]);
    }
}

/* what the pool functions refuse */
static void check_pool_refusals(const inputs *in)
{
    int bytes = -1;
    char *memory;
    outputs out;
    expect(gt_pool_size(0, &bytes) == GT_INVALID_INPUT && bytes == 0, "gt_pool_size", 0, "refusal");
    expect(gt_pool_size(2, NULL) == GT_INVALID_INPUT, "gt_pool_size", 2, "refusal of NULL");
    expect(gt_pool_size(2, &bytes) == GT_OK && bytes > 0, "gt_pool_size", 2, "size");
    memory = (char *)allocate((size_t)bytes + 1);
    expect(gt_pool_start(NULL, bytes, 2) == GT_INVALID_INPUT, "gt_pool_start", 2, "refusal of NULL");
    expect(gt_pool_start((gt_pool *)memory, bytes - 1, 2) == GT_INVALID_INPUT, "gt_pool_start", 2,
           "refusal of too little memory");
    expect(gt_pool_start((gt_pool *)memory, bytes, 0) == GT_INVALID_INPUT, "gt_pool_start", 0, "refusal");
    expect(gt_pool_start((gt_pool *)(void *)(memory + 1), bytes, 2) == GT_INVALID_INPUT, "gt_pool_start", 2,
           "refusal of misaligned memory");
    free(memory);
    expect(gt_pool_stop(NULL) == GT_INVALID_INPUT, "gt_pool_stop", 0, "refusal of NULL");
    allocate_outputs(&out, in->n);
    expect(gt_pool_ik_batch(NULL, CONST5(in->poses), in->n, 3, out.ik, out.ik_status, out.ik_link)
           == GT_INVALID_INPUT, "gt_pool_ik_batch", 0, "refusal of NULL");
    free_outputs(&out);
}

int main(int argc, char **argv)
{
    static const int thread_counts[3] = { 2, 3, 8 };
    const int n = argc > 1 ? atoi(argv[1]) : 500, repeats = argc > 2 ? atoi(argv[2]) : 3;
    inputs in;
    outputs reference, out;
    gt_pool *shared;
    int t, r;
    if (n < 1 || repeats < 1) {
        printf("usage: batch_threads_driver [N [REPEATS]]\n");
        return 2;
    }
    make_inputs(&in, n);
    allocate_outputs(&reference, n);
    run_all(&in, &reference, 1, NULL);
    for (t = 0; t < 3; ++t) {
        for (r = 0; r < repeats; ++r) {
            allocate_outputs(&out, n);
            run_threaded(&in, &out, thread_counts[t], NULL);
            compare(&reference, &out, n, thread_counts[t], 0);
            free_outputs(&out);
        }
    }
    run_callers(&in, &reference, NULL);
    run_pools(&in, &reference, thread_counts, 3, repeats);
    shared = start_pool(3);
    if (shared != NULL) {
        run_callers(&in, &reference, shared);
        stop_pool(shared, 3);
    }
    check_pool_refusals(&in);
    printf("batch_threads_driver: %d poses, threads 2, 3, 8 x %d and %d callers at once, on threads and on pools: "
           "%d comparisons, %d failures; rows ok: ik %d, ik_all %d, jacobians %d, constraints %d, ik_track %d, "
           "fk_track %d\n",
           n, repeats, CALLERS, compared, failures, count_ok(reference.ik_status, n), count_ok(reference.all_status, n),
           count_ok(reference.jac_status, n), count_ok(reference.con_status, n), count_ok(reference.track_status, n),
           count_ok(reference.fk_status, n));
    free_outputs(&reference);
    free_inputs(&in);
    return failures ? 1 : 0;
}
