/*
** Shared by the trace's reader, writer, replay and resume (internal): the
** queries they all need, over an open dt_store.
*/
#ifndef DT_TRACE_INTERNAL_H
#define DT_TRACE_INTERNAL_H

#include "demtrace/trace.h"
#include "trace/lock.h"
#include "trace/canonical.h"
#include "trace/store.h"

struct dt_trace {
    dt_store store;
};

/* run 0 -> the trace's last run; otherwise the run must exist. */
int dt_store_resolve_run(dt_store *s, int64_t run, int64_t *out, dt_error *err);
int dt_store_read_run(dt_store *s, int64_t run, dt_trace_run_info *out, dt_error *err);
int dt_store_find_snapshot(dt_store *s, int64_t run, uint64_t step, uint64_t *found,
                           dt_error *err);
int dt_store_read_snapshot(dt_store *s, int64_t run, uint64_t step, void **blob, size_t *size,
                           uint64_t *raw_size, dt_error *err);
int dt_store_load_scene(dt_store *s, const dt_trace_run_info *info, dt_scene *scene,
                        dt_error *err);
/* Restore `world` to the run's snapshot at `step`; messages name the file,
** run and step. */
int dt_store_restore(dt_store *s, int64_t run, uint64_t step, dt_world *world, dt_error *err);

/* The world of a recorded run at its snapshot at or before `step`. */
typedef struct dt_rebuilt {
    dt_trace_run_info info;
    dt_scene scene;          /* loaded here unless the caller gave one */
    bool own_scene;
    dt_world *world;
    uint64_t snapshot_step;
} dt_rebuilt;

/* The scene (given, or from the run's text), the world with the recorded
** options (threads > 0 overrides the thread count), the snapshot restored.
** With fresh_at_zero a snapshot at step 0 is not restored: the world as
** created is step 0 exactly, contact force slots included (a restored world
** has them zero until its next force evaluation, and the run loop samples
** KPIs at step 0). On failure r still needs dt_rebuilt_free. */
int dt_rebuild(dt_store *s, int64_t run, uint64_t step, const dt_scene *scene, int threads,
               bool fresh_at_zero, dt_rebuilt *r, dt_error *err);
void dt_rebuilt_free(dt_rebuilt *r);

/* How the hash of a state compares with the row recorded for its step:
** `what` is empty when they agree, else "differs from the recorded hash"
** (detail: "velocities, contacts differ") or a sentence saying the row
** disagrees with itself (*damaged): a step hash that is not the hash of its
** own group hashes, or a group hash that its step hash contradicts.
** Returns the groups that differ (bit g: group g). */
unsigned dt_describe_hash_row(const dt_state_hash *state, const dt_step_hash *row, bool *damaged,
                              char *what, size_t what_size, char *detail, size_t detail_size);

/* Open the trace at `path` to continue run `run` from its snapshot at
** `snapshot_step`: rows after that step are deleted (and step 0's events
** when resuming from step 0, whose callbacks the run loop repeats), so are
** the statistics and the final KPIs named "<kpi>.<when>" for each `when`
** in `remeasured` (dt_run_final_kpis_ahead: those the run loop measures
** again); the run's status goes back to "running", and the writer's
** options are the run's recorded ones. begin() is then a no-op. The writer
** takes over `lock`, the trace's lock the caller took before reading what
** it resumes (released with the writer, or here on failure). */
dt_trace_output *dt_trace_output_reopen(const char *path, dt_writer_lock *lock, int64_t run,
                                        uint64_t snapshot_step, const char *const *remeasured,
                                        int remeasured_count, dt_error *err);

#endif
