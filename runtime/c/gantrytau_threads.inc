/*
 * The threads of the batch functions (part of gantrytau_batch.c, one translation unit with it;
 * never compiled alone): a batch's job and its chunks, the workers started per call, and the
 * pools (gt_pool) that keep them between calls. gantrytau_batch.c says why they run as they do.
 */

/* Poses per turn: small enough to share a 1000-pose batch evenly, big enough that taking a
 * turn (a mutex) costs nothing beside the chunk's work. */
#define GT_BATCH_CHUNK 16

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

/* One batch call shared among threads: the next chunk to take, under lock. */
typedef struct {
    const gt_job *job;
    int n, next;
    pthread_mutex_t lock;
#if defined(__linux__)
    cpu_set_t cpus; /* the process's CPUs, which each worker takes back once started */
    int has_cpus;
#endif
} gt_share;

/* A pool worker: its thread, and its pool and index among the workers (its thread's argument). */
typedef struct {
    pthread_t thread;
    gt_pool *pool;
    int index;
} gt_pool_worker_slot;

/* Workers kept between batch calls, in the caller's memory (gt_pool_start). A batch wakes them
 * by publishing its share and a new generation; each worker takes chunks and then counts itself
 * out of `active`. */
struct gt_pool {
    pthread_mutex_t lock;    /* guards share, generation, active, quit */
    pthread_cond_t wake;     /* the workers wait here for a new generation (or quit) */
    pthread_mutex_t in_use;  /* held by the batch running on the pool: one at a time */
    gt_share *share;         /* the running batch's */
    unsigned long generation;
    int active;              /* workers still in the running batch */
    int quit;
    int threads;             /* the caller and its workers */
    int workers;             /* started: threads - 1, or fewer if some could not be */
    int wanted;              /* workers 0..wanted-1 take part in the running batch */
#if defined(__linux__)
    cpu_set_t cpus;          /* the process's CPUs when the pool started */
    int has_cpus;
    int placed_for;          /* the caller's CPU the workers were last placed for (-1: none yet) */
#endif
    gt_pool_worker_slot worker[]; /* threads - 1 of them */
};

/* The alignment the pool's memory must have: that of any scalar (C99 has no max_align_t). */
typedef union {
    long double l;
    void *p;
    long long i;
} gt_aligned;
typedef struct {
    char c;
    gt_aligned a;
} gt_aligned_probe; /* named: a type defined inside offsetof is an extension (clang -Wpedantic) */
#define GT_POOL_ALIGNMENT (offsetof(gt_aligned_probe, a))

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

/* Takes chunks until none is left. */
static void gt_take_chunks(gt_share *share)
{
    int begin, end, i;
    for (;;) {
        pthread_mutex_lock(&share->lock);
        begin = share->next;
        share->next = begin < share->n - GT_BATCH_CHUNK ? begin + GT_BATCH_CHUNK : share->n;
        end = share->next;
        pthread_mutex_unlock(&share->lock);
        if (begin >= end)
            return;
        for (i = begin; i < end; ++i)
            gt_run_pose(share->job, i);
    }
}

static void *gt_worker(void *argument)
{
    gt_share *share = (gt_share *)argument;
#if defined(__linux__)
    if (share->has_cpus)
        pthread_setaffinity_np(pthread_self(), sizeof share->cpus, &share->cpus);
#endif
    gt_take_chunks(share);
    return NULL;
}

#if defined(__linux__)
/* The set of just the k-th CPU of cpus after here (k = 1, 2, ..., counting on round them, past
 * here again; here itself skipped), so that the workers of callers on different CPUs spread out
 * rather than all taking the lowest; 0 when cpus has no other. */
static int gt_other_cpu(const cpu_set_t *cpus, int here, int k, cpu_set_t *one)
{
    /* from the CPU after here (from CPU 0 when sched_getcpu failed), once round */
    const int start = here >= 0 && here < CPU_SETSIZE ? here : CPU_SETSIZE - 1;
    int others = 0, cpu = 0, step, seen = 0;
    for (cpu = 0; cpu < CPU_SETSIZE; ++cpu)
        others += CPU_ISSET(cpu, cpus) && cpu != here;
    if (others == 0)
        return 0;
    for (step = 1; step <= CPU_SETSIZE; ++step) {
        cpu = (start + step) % CPU_SETSIZE;
        if (CPU_ISSET(cpu, cpus) && cpu != here && seen++ == (k - 1) % others)
            break;
    }
    CPU_ZERO(one);
    CPU_SET(cpu, one);
    return 1;
}
#endif

/* Attributes that start worker k (1, 2, ...) on the k-th CPU of the process's set other than
 * the caller's, where there is one; plain attributes elsewhere. */
static int gt_worker_attributes(gt_share *share, int k, pthread_attr_t *attributes)
{
    if (pthread_attr_init(attributes) != 0)
        return 0;
#if defined(__linux__)
    {
        cpu_set_t start;
        if (share->has_cpus && gt_other_cpu(&share->cpus, sched_getcpu(), k, &start))
            pthread_attr_setaffinity_np(attributes, sizeof start, &start);
    }
#else
    (void)share;
    (void)k;
#endif
    return 1;
}

/* Waits for a worker to end. With glibc the caller polls instead of sleeping in pthread_join:
 * the worker is at most a chunk from done, and waking a caller that sleeps in the kernel takes
 * several times longer than polling through that last chunk, on every batch. */
static void gt_join(pthread_t worker)
{
#if defined(__GLIBC__)
    while (pthread_tryjoin_np(worker, NULL) == EBUSY)
        sched_yield();
#else
    pthread_join(worker, NULL);
#endif
}

/* A pool worker: asleep until a batch (a new generation) wants it, then its chunks of it. */
static void *gt_pool_worker(void *argument)
{
    const gt_pool_worker_slot *seat = (const gt_pool_worker_slot *)argument;
    gt_pool *pool = seat->pool;
    unsigned long seen = 0;
    gt_share *share;
    pthread_mutex_lock(&pool->lock);
    for (;;) {
        while (pool->generation == seen && !pool->quit)
            pthread_cond_wait(&pool->wake, &pool->lock);
        if (pool->quit)
            break;
        seen = pool->generation;
        if (seat->index >= pool->wanted)
            continue; /* a batch too short for every worker: not counted in it */
        share = pool->share;
        pthread_mutex_unlock(&pool->lock);
        gt_take_chunks(share);
        pthread_mutex_lock(&pool->lock);
        --pool->active;
    }
    pthread_mutex_unlock(&pool->lock);
    return NULL;
}

/* Holds worker k to the k-th CPU other than the caller's (only when the caller's has changed:
 * the workers stay where they were put). */
static void gt_place_workers(gt_pool *pool)
{
#if defined(__linux__)
    const int here = sched_getcpu();
    cpu_set_t one;
    int k;
    if (!pool->has_cpus || here == pool->placed_for)
        return;
    for (k = 0; k < pool->workers; ++k) {
        if (gt_other_cpu(&pool->cpus, here, k + 1, &one))
            pthread_setaffinity_np(pool->worker[k].thread, sizeof one, &one);
    }
    pool->placed_for = here;
#else
    (void)pool;
#endif
}

/* The batch on the pool's first threads - 1 workers and the caller, who holds pool->in_use. */
static void gt_run_on_pool(gt_pool *pool, gt_share *share, int threads)
{
    int busy = 1;
    gt_place_workers(pool);
    pthread_mutex_lock(&pool->lock);
    pool->share = share;
    pool->wanted = threads - 1;
    pool->active = threads - 1;
    ++pool->generation;
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->lock);
    gt_take_chunks(share);
    /* polled, as gt_join: each worker is at most a chunk from done */
    while (busy) {
        pthread_mutex_lock(&pool->lock);
        busy = pool->active > 0;
        pthread_mutex_unlock(&pool->lock);
        if (busy)
            sched_yield();
    }
}

static void gt_run(const gt_job *job, int n, int threads, gt_pool *pool)
{
    gt_share share;
    pthread_t workers[GT_BATCH_MAX_THREADS];
    int started[GT_BATCH_MAX_THREADS];
    int k, i;
    if (threads > GT_BATCH_MAX_THREADS)
        threads = GT_BATCH_MAX_THREADS;
    if (threads > (n + GT_BATCH_CHUNK - 1) / GT_BATCH_CHUNK)
        threads = (n + GT_BATCH_CHUNK - 1) / GT_BATCH_CHUNK;
    if (threads <= 1 || pthread_mutex_init(&share.lock, NULL) != 0) {
        for (i = 0; i < n; ++i)
            gt_run_pose(job, i);
        return;
    }
    share.job = job;
    share.n = n;
    share.next = 0;
    if (pool != NULL && pthread_mutex_trylock(&pool->in_use) == 0) {
        gt_run_on_pool(pool, &share, threads <= pool->workers + 1 ? threads : pool->workers + 1);
        pthread_mutex_unlock(&pool->in_use);
        pthread_mutex_destroy(&share.lock);
        return;
    }
    /* no pool, or one busy with another caller's batch: threads of this call's own */
#if defined(__linux__)
    share.has_cpus = sched_getaffinity(0, sizeof share.cpus, &share.cpus) == 0;
#endif
    for (k = 1; k < threads; ++k) {
        pthread_attr_t attributes;
        started[k] = gt_worker_attributes(&share, k, &attributes);
        if (started[k]) {
            started[k] = pthread_create(&workers[k], &attributes, gt_worker, &share) == 0;
            pthread_attr_destroy(&attributes);
        }
    }
    gt_take_chunks(&share);
    for (k = 1; k < threads; ++k) {
        if (started[k])
            gt_join(workers[k]);
    }
    pthread_mutex_destroy(&share.lock);
}

/* the bytes a pool of threads (1..GT_BATCH_MAX_THREADS) takes */
static size_t gt_pool_bytes(int threads)
{
    return sizeof(gt_pool) + (size_t)(threads - 1) * sizeof(gt_pool_worker_slot);
}

gt_status gt_pool_size(int threads, int *bytes)
{
    if (bytes == NULL)
        return GT_INVALID_INPUT;
    *bytes = 0;
    if (threads < 1)
        return GT_INVALID_INPUT;
    *bytes = (int)gt_pool_bytes(threads < GT_BATCH_MAX_THREADS ? threads : GT_BATCH_MAX_THREADS);
    return GT_OK;
}

gt_status gt_pool_start(gt_pool *pool, int bytes, int threads)
{
    int k, ok;
    if (pool == NULL || threads < 1 || (uintptr_t)pool % GT_POOL_ALIGNMENT != 0)
        return GT_INVALID_INPUT;
    if (threads > GT_BATCH_MAX_THREADS)
        threads = GT_BATCH_MAX_THREADS;
    if (bytes < 0 || (size_t)bytes < gt_pool_bytes(threads))
        return GT_INVALID_INPUT;
    ok = pthread_mutex_init(&pool->lock, NULL) == 0;
    if (ok && pthread_mutex_init(&pool->in_use, NULL) != 0) {
        pthread_mutex_destroy(&pool->lock);
        ok = 0;
    }
    if (ok && pthread_cond_init(&pool->wake, NULL) != 0) {
        pthread_mutex_destroy(&pool->in_use);
        pthread_mutex_destroy(&pool->lock);
        ok = 0;
    }
    if (!ok)
        return GT_INVALID_INPUT;
    pool->share = NULL;
    pool->generation = 0;
    pool->active = pool->wanted = pool->quit = 0;
    pool->threads = threads;
    pool->workers = 0;
#if defined(__linux__)
    pool->has_cpus = sched_getaffinity(0, sizeof pool->cpus, &pool->cpus) == 0;
    pool->placed_for = -1;
#endif
    /* a worker that cannot be started is not an error: the caller takes its chunks */
    for (k = 0; k < threads - 1; ++k) {
        pool->worker[k].pool = pool;
        pool->worker[k].index = k;
        if (pthread_create(&pool->worker[k].thread, NULL, gt_pool_worker, &pool->worker[k]) != 0)
            break;
        ++pool->workers;
    }
    return GT_OK;
}

gt_status gt_pool_stop(gt_pool *pool)
{
    int k;
    if (pool == NULL)
        return GT_INVALID_INPUT;
    pthread_mutex_lock(&pool->lock);
    pool->quit = 1;
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->lock);
    for (k = 0; k < pool->workers; ++k)
        pthread_join(pool->worker[k].thread, NULL);
    pthread_cond_destroy(&pool->wake);
    pthread_mutex_destroy(&pool->in_use);
    pthread_mutex_destroy(&pool->lock);
    return GT_OK;
}
