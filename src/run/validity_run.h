/*
** The run loop's side of the validity checks (docs/robustness.md): after
** each step it asks the engine's checks (engine/validity.h, which run every
** validity.every steps and after the run's last step), writes each finding
** as an event, and when the run must stop it records a snapshot of the last
** good state, the last step at which the checks passed, so that `demtrace
** replay`, resume and bisect can start there.
**
** The last good state is rebuilt rather than kept: every CHECKPOINT_EVERY
** steps (at a step the checks passed) the world's state is encoded in
** memory (uncompressed, ~120 bytes a particle plus contacts); on a stop the
** world is restored from it and stepped again to the last good step (the
** engine is deterministic, so these are the same bits the run had),
** snapshotted, and stepped on to the failing step, so that the run ends on
** the state it reports. Only outputs that take snapshots pay for the
** checkpoints.
*/
#ifndef DT_RUN_VALIDITY_RUN_H
#define DT_RUN_VALIDITY_RUN_H

#include "demtrace/run.h"
#include "engine/validity.h"
#include "trace/snapshot.h"

typedef struct dt_run_validity {
    dt_validity checks;
    bool checkpoints;               /* the output takes snapshots */
    dt_snapshot_buffers checkpoint; /* raw: the state at checkpoint_step */
    uint64_t checkpoint_step;
    bool have_checkpoint;
    uint64_t good_step;             /* the last step the checks passed (or the start) */
    char stop_kind[48];             /* the event kind of the stop, "" before one */
} dt_run_validity;

/* Steps between in-memory checkpoints: rebuilding the last good state
** replays at most this many steps, once, when a run fails. */
#define DT_VALIDITY_CHECKPOINT_EVERY 500u

/* The checks of a run that ends after last_step (the checks run there too,
** whatever validity.every says). A run that starts at step 0 has its
** initial overlap checked: a warning is an event; -1 with err
** (DT_ERR_NUMERIC) when the run must stop before its first step, which
** then fails through dt_run_validity_failed like any stop. */
int dt_run_validity_start(dt_run_validity *rv, dt_world *world, uint64_t last_step, dt_output *out,
                          dt_error *err);

/* Whether dt_run_validity_after_step reads the world's state after
** `step`: the checks and checkpoints of a due step. */
bool dt_run_validity_reads(const dt_run_validity *rv, uint64_t step);

/* After a successful dt_world_step: the checks, their events, and a
** checkpoint when one is due. Returns -1 with err (DT_ERR_NUMERIC) when the
** run must stop. */
int dt_run_validity_after_step(dt_run_validity *rv, dt_world *world, dt_output *out,
                               dt_error *err);

/* The run failed with err: when the state stopped meaning anything
** (DT_ERR_NUMERIC), the event of the stop ("blow_up" for non-finite values)
** and the snapshot of the last good state. Errors here are reported on
** stderr only: the run's own error is the one to return. */
void dt_run_validity_failed(dt_run_validity *rv, dt_world *world, dt_output *out,
                            const dt_error *err);

void dt_run_validity_free(dt_run_validity *rv);

#endif
