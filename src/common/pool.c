/*
** Fork-join worker pool (see pool.h).
**
** A task is n parts, n the pool's size; every thread, the caller
** included, claims parts until none is left, and the caller returns when
** all n are done. Parts are claimed, not assigned, because the machine is
** shared: a worker that another process keeps off its core for a time
** slice (milliseconds, against a part of tens of microseconds) would
** otherwise hold every step at the barrier, and two threads beside one
** busy process ran a small bed 10-70x slower than one thread. Now the
** caller runs the parts no one has taken, and only a worker preempted in
** the middle of a part is waited for. Which thread runs a part changes no
** bit: a part's buffers are indexed by the part, never by the thread.
**
** Workers sleep on a condition variable between tasks, but spin briefly
** first: a DEM step runs a few short parallel phases, and waking a sleeping
** thread costs more than a whole phase on a small bed. With more workers
** than cores nobody spins: a spinning thread would hold the core that the
** thread it waits for needs.
*/
#include "common/pool.h"

#include <pthread.h>
#include <stdbool.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

#define SPIN_ITERATIONS 20000

struct dt_pool {
    int workers;
    int spin;                 /* spin iterations before sleeping; 0 when
                              ** there are more workers than cores */
    pthread_t *threads;
    pthread_mutex_t mutex;
    pthread_cond_t wake;
    pthread_cond_t done_signal; /* a worker finished the task's last part */
    dt_pool_task task;
    void *context;
    atomic_uint generation;   /* incremented for each posted task */
    /* the next part to claim, with the task's generation in the high 32
    ** bits, so that a worker that wakes late cannot claim a part of a task
    ** already finished: a claim succeeds only while that part is not done,
    ** so the task and context it reads are still those of its generation */
    _Atomic unsigned long long claim;
    atomic_int done;          /* parts finished of the current task */
    atomic_bool stopping;
};

typedef struct worker_start {
    dt_pool *pool;
    int index;
} worker_start;

static void cpu_relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
}

/* Claim and run parts of the posted task until none is left. A worker that
** finishes the last part wakes the caller, who may be asleep on `done`
** (signalled under the mutex, so the wake cannot fall between its check
** and its wait). */
static void run_parts(dt_pool *pool, bool worker)
{
    unsigned long long c = atomic_load_explicit(&pool->claim, memory_order_acquire);
    while ((int)(c & 0xffffffffu) < pool->workers) {
        if (!atomic_compare_exchange_weak_explicit(&pool->claim, &c, c + 1, memory_order_acq_rel,
                                                   memory_order_acquire))
            continue;
        pool->task(pool->context, (int)(c & 0xffffffffu), pool->workers);
        if (atomic_fetch_add_explicit(&pool->done, 1, memory_order_acq_rel) == pool->workers - 1 && worker) {
            pthread_mutex_lock(&pool->mutex);
            pthread_cond_signal(&pool->done_signal);
            pthread_mutex_unlock(&pool->mutex);
        }
        c = atomic_load_explicit(&pool->claim, memory_order_acquire);
    }
}

static void *worker_main(void *arg)
{
    worker_start start = *(worker_start *)arg;
    free(arg);
    dt_pool *pool = start.pool;
    unsigned seen = 0;
    for (;;) {
        unsigned generation;
        int spins = 0;
        while ((generation = atomic_load_explicit(&pool->generation, memory_order_acquire)) == seen &&
               spins < pool->spin) {
            cpu_relax();
            spins++;
        }
        if (generation == seen) {
            pthread_mutex_lock(&pool->mutex);
            while ((generation = atomic_load(&pool->generation)) == seen)
                pthread_cond_wait(&pool->wake, &pool->mutex);
            pthread_mutex_unlock(&pool->mutex);
        }
        seen = generation;
        if (atomic_load(&pool->stopping)) return NULL;
        run_parts(pool, true);
    }
}

dt_pool *dt_pool_create(int workers)
{
    if (workers < 1) workers = 1;
    dt_pool *pool = calloc(1, sizeof *pool);
    if (!pool) return NULL;
    pool->workers = workers;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    pool->spin = cores >= workers ? SPIN_ITERATIONS : 0;
    pthread_mutex_init(&pool->mutex, NULL);
    pthread_cond_init(&pool->wake, NULL);
    pthread_cond_init(&pool->done_signal, NULL);
    if (workers == 1) return pool;
    pool->threads = calloc((size_t)workers, sizeof *pool->threads);
    if (!pool->threads) {
        dt_pool_destroy(pool);
        return NULL;
    }
    for (int w = 1; w < workers; w++) {
        worker_start *start = malloc(sizeof *start);
        if (start) *start = (worker_start){pool, w};
        if (!start || pthread_create(&pool->threads[w], NULL, worker_main, start) != 0) {
            /* the system refused a thread: stop the w - 1 that run (no task
            ** was posted, so none reads the count) */
            free(start);
            pool->workers = w;
            dt_pool_destroy(pool);
            return NULL;
        }
    }
    return pool;
}

void dt_pool_destroy(dt_pool *pool)
{
    if (!pool) return;
    if (pool->threads) {
        atomic_store(&pool->stopping, true);
        pthread_mutex_lock(&pool->mutex);
        atomic_fetch_add(&pool->generation, 1);
        pthread_cond_broadcast(&pool->wake);
        pthread_mutex_unlock(&pool->mutex);
        for (int w = 1; w < pool->workers; w++) pthread_join(pool->threads[w], NULL);
        free(pool->threads);
    }
    pthread_mutex_destroy(&pool->mutex);
    pthread_cond_destroy(&pool->wake);
    pthread_cond_destroy(&pool->done_signal);
    free(pool);
}

int dt_pool_size(const dt_pool *pool) { return pool->workers; }

void dt_pool_run(dt_pool *pool, dt_pool_task task, void *context)
{
    if (pool->workers == 1) {
        task(context, 0, 1);
        return;
    }
    pool->task = task;
    pool->context = context;
    atomic_store_explicit(&pool->done, 0, memory_order_relaxed);
    /* the parts open before the generation moves: a worker that sees the
    ** new generation sees them */
    unsigned generation = atomic_load_explicit(&pool->generation, memory_order_relaxed) + 1;
    atomic_store_explicit(&pool->claim, (unsigned long long)generation << 32, memory_order_release);
    pthread_mutex_lock(&pool->mutex);
    atomic_store_explicit(&pool->generation, generation, memory_order_release);
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->mutex);
    run_parts(pool, false);
    /* Spin briefly (a worker is usually about to finish its part), then
    ** sleep until the one that finishes the last signals: a waiter must
    ** never keep the core that a descheduled worker needs, whether there
    ** are more workers than cores or other processes on the machine. */
    for (int spins = 0; spins < pool->spin; spins++) {
        if (atomic_load_explicit(&pool->done, memory_order_acquire) == pool->workers) return;
        cpu_relax();
    }
    pthread_mutex_lock(&pool->mutex);
    while (atomic_load_explicit(&pool->done, memory_order_acquire) < pool->workers)
        pthread_cond_wait(&pool->done_signal, &pool->mutex);
    pthread_mutex_unlock(&pool->mutex);
}
