/*
** A fixed pool of worker threads that run one task at a time, then wait at
** a barrier: fork-join over n parts, n the pool's size.
**
** The task gets its part w in [0, n) and n and decides which items it
** owns: dt_pool_range gives a split that is a pure function of (item
** count, n); a task may also split by measured time (the force phase,
** engine/forces.c) where no split can change a bit. Any thread may run any
** part (the threads claim them, so that one kept off its core by another
** process does not hold the rest): a part's buffers must be indexed by w,
** never by the thread. A pool of 1 runs tasks inline with no threads.
*/
#ifndef DT_COMMON_POOL_H
#define DT_COMMON_POOL_H

typedef void (*dt_pool_task)(void *context, int worker, int workers);

typedef struct dt_pool dt_pool;

/* NULL when out of memory or when the system refuses a thread (no thread
** is left running). */
dt_pool *dt_pool_create(int workers);
void dt_pool_destroy(dt_pool *pool);
int dt_pool_size(const dt_pool *pool);

/* Run the task's n parts and return when all have finished. */
void dt_pool_run(dt_pool *pool, dt_pool_task task, void *context);

/* The contiguous share [*begin, *end) of `count` items owned by `worker`. */
static inline void dt_pool_range(int count, int worker, int workers,
                                 int *begin, int *end)
{
    long long c = count;
    *begin = (int)(c * worker / workers);
    *end = (int)(c * (worker + 1) / workers);
}

#endif
