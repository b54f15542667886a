/* Probes compiled for one world: the scene's "output.kpis" names turned
** into readers, sampled by the run loop (see include/demtrace/probes.h). */
#ifndef DT_RUN_PROBE_SAMPLING_H
#define DT_RUN_PROBE_SAMPLING_H

#include "demtrace/errors.h"
#include "engine/world_impl.h"

typedef struct dt_probe_set {
    int count;
    const char *names[DT_MAX_KPIS];
    int kind[DT_MAX_KPIS];
    int particle[DT_MAX_KPIS];   /* particle probes: which particle */
    int field[DT_MAX_KPIS];      /* particle probes: which array */
    double values[DT_MAX_KPIS];
} dt_probe_set;

/* Compile the scene's KPI names; an unknown name or a particle index out of
** range is an input error naming output.kpis[k]. */
int dt_probe_set_init(dt_probe_set *set, const dt_world *world, dt_error *err);

/* Read every probe of the current state into set->values. */
void dt_probe_set_sample(dt_probe_set *set, const dt_world *world);

#endif
