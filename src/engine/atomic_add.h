/* Lock-free addition to a double, for the non-deterministic mode only: the
** order in which threads land their additions is the schedule's, which is
** the point of that mode. */
#ifndef DT_ENGINE_ATOMIC_ADD_H
#define DT_ENGINE_ATOMIC_ADD_H

static inline void dt_atomic_add(double *target, double value)
{
    double old, sum;
    __atomic_load(target, &old, __ATOMIC_RELAXED);
    do {
        sum = old + value;
    } while (!__atomic_compare_exchange(target, &old, &sum, 1, __ATOMIC_RELAXED,
                                        __ATOMIC_RELAXED));
}

#endif
