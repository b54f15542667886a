/*
** A recorded run made executable again (internal to src/compare): its
** identity, its scene (the recorded canonical text, or one the caller
** passes for a scene built in code), a world with the recorded options, the
** perturbations the run recorded, and a cursor that goes to any step by
** restoring the snapshot at or before it and stepping forward.
**
** bisect and diff re-execute runs only through this, so the rule "a
** perturbation recorded at step S is applied when the re-execution steps
** into S, never after restoring the snapshot at S (which already holds
** it)" lives in one place.
*/
#ifndef DT_COMPARE_RERUN_H
#define DT_COMPARE_RERUN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/perturb.h"
#include "demtrace/trace.h"
#include "trace/canonical.h"

typedef struct dt_rerun {
    dt_trace *trace;             /* borrowed */
    dt_trace_run_info info;
    dt_scene scene;              /* loaded here unless the caller gave one */
    bool own_scene;
    const dt_scene *use;         /* the scene the world runs */
    dt_world *world;             /* NULL until the first seek */
    dt_perturbation *perturb;
    size_t perturb_count;
    uint64_t restored_from;      /* the snapshot the last seek restored */
} dt_rerun;

/* Read run `run` (0: the trace's last) and its scene; no world yet. On
** failure r still needs dt_rerun_close. */
int dt_rerun_open(dt_rerun *r, dt_trace *trace, int64_t run, const dt_scene *scene, dt_error *err);
void dt_rerun_close(dt_rerun *r);

/* The world at exactly `step`: stepped forward from where it is when that
** is on the way, else from the snapshot at or before `step`. */
int dt_rerun_seek(dt_rerun *r, uint64_t step, dt_error *err);
/* One step forward (with the perturbation of the new step, if any). */
int dt_rerun_step(dt_rerun *r, dt_error *err);
int dt_rerun_hash(dt_rerun *r, dt_state_hash *out, dt_error *err);

/* The last step the run recorded anything for (hash or snapshot). */
uint64_t dt_rerun_last_step(const dt_rerun *r);

/* The last step <= `step` at which both runs have a snapshot: 1 found, 0 none,
** -1 error. */
int dt_rerun_common_snapshot(dt_rerun *a, dt_rerun *b, uint64_t step, uint64_t *found,
                             dt_error *err);
/* The first step >= `step` at which both runs have a snapshot: 1, 0 or -1. */
int dt_rerun_next_common_snapshot(dt_rerun *a, dt_rerun *b, uint64_t step, uint64_t *found,
                                  dt_error *err);
/* Every snapshot step of the run, increasing (malloc'd). */
int dt_rerun_snapshot_steps(dt_rerun *r, uint64_t **steps, size_t *count, dt_error *err);
/* Restore the snapshot at exactly `step` (the recorded bits, no stepping). */
int dt_rerun_restore_at(dt_rerun *r, uint64_t step, dt_error *err);

#endif
