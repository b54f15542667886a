/*
** Fork-join worker pool (see pool.h).
**
** Workers sleep on a condition variable between tasks, but spin briefly
** first: a DEM step runs a few short parallel phases, and waking a sleeping
** thread costs more than a whole phase on a small bed. The generation
** counter tells a worker that a new task was posted. With more workers than
** cores nobody spins: a spinning thread would hold the core that the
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
    pthread_cond_t done;      /* the last helper finished */
    dt_pool_task task;
    void *context;
    atomic_uint generation;   /* incremented for each posted task */
    atomic_int remaining;     /* helper workers still running the task */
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
        pool->task(pool->context, start.index, pool->workers);
        if (atomic_fetch_sub_explicit(&pool->remaining, 1, memory_order_acq_rel) == 1) {
            /* the caller may be asleep on `done`; signalling under the
            ** mutex cannot be lost between its check and its wait */
            pthread_mutex_lock(&pool->mutex);
            pthread_cond_signal(&pool->done);
            pthread_mutex_unlock(&pool->mutex);
        }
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
    pthread_cond_init(&pool->done, NULL);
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
    pthread_cond_destroy(&pool->done);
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
    atomic_store_explicit(&pool->remaining, pool->workers - 1, memory_order_relaxed);
    pthread_mutex_lock(&pool->mutex);
    atomic_fetch_add_explicit(&pool->generation, 1, memory_order_release);
    pthread_cond_broadcast(&pool->wake);
    pthread_mutex_unlock(&pool->mutex);
    task(context, 0, pool->workers);
    /* Spin briefly (the others are usually about to finish), then sleep
    ** until the last helper signals: a waiter must never keep the core that
    ** a descheduled worker needs, whether there are more workers than cores
    ** or other processes on the machine. */
    for (int spins = 0; spins < pool->spin; spins++) {
        if (atomic_load_explicit(&pool->remaining, memory_order_acquire) == 0) return;
        cpu_relax();
    }
    pthread_mutex_lock(&pool->mutex);
    while (atomic_load_explicit(&pool->remaining, memory_order_acquire) > 0)
        pthread_cond_wait(&pool->done, &pool->mutex);
    pthread_mutex_unlock(&pool->mutex);
}
