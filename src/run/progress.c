/* Progress line (see progress.h). */
#include "run/progress.h"

#include "common/clock.h"

#include <stdio.h>
#include <unistd.h>

void dt_progress_start(dt_progress *p, uint64_t first_step, uint64_t last_step, double dt, bool quiet)
{
    p->enabled = !quiet && isatty(STDERR_FILENO);
    p->first_step = first_step;
    p->last_step = last_step;
    p->dt = dt;
    p->started = p->last_draw = dt_monotonic_seconds();
}

void dt_progress_update(dt_progress *p, uint64_t step)
{
    if (!p->enabled || (step & 63) != 0) return;
    double now = dt_monotonic_seconds();
    if (now - p->last_draw < 0.5) return;
    p->last_draw = now;
    double rate = (double)(step - p->first_step) / (now - p->started);
    double eta = rate > 0 ? (double)(p->last_step - step) / rate : 0;
    fprintf(stderr, "\r  step %llu/%llu  t = %.4f s  %.0f steps/s  ETA %.0f s   ",
            (unsigned long long)step, (unsigned long long)p->last_step, (double)step * p->dt, rate, eta);
    fflush(stderr);
}

void dt_progress_finish(dt_progress *p)
{
    if (p->enabled) fputs("\r\033[K", stderr);
}
