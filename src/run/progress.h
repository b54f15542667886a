/* The progress line of long runs on stderr (steps/s, simulated time, ETA),
** redrawn at most twice a second and silent when stderr is not a terminal. */
#ifndef DT_RUN_PROGRESS_H
#define DT_RUN_PROGRESS_H

#include <stdbool.h>
#include <stdint.h>

typedef struct dt_progress {
    bool enabled;
    uint64_t first_step, last_step;
    double dt;
    double started, last_draw;  /* monotonic seconds */
} dt_progress;

void dt_progress_start(dt_progress *p, uint64_t first_step, uint64_t last_step, double dt, bool quiet);
void dt_progress_update(dt_progress *p, uint64_t step);
void dt_progress_finish(dt_progress *p);

#endif
