/*
** Resume (docs/trace-schema.md, "Resume"): a killed run's world rebuilt
** from its last snapshot (trace/replay.c's dt_rebuild), checked against
** the hash recorded at that step, and handed to the run loop with the
** trace reopened for appending. It lives with the run loop because it is
** one: the trace below it only stores and rebuilds.
*/
#include "demtrace/run.h"

#include "engine/world_impl.h"
#include "trace/canonical.h"
#include "trace/lock.h"
#include "trace/trace_internal.h"

#include <stdlib.h>
#include <string.h>

typedef dt_rebuilt rebuilt;

/* The rebuilt state must be the run's own at its step: a snapshot copied
** from another run, or a scene edited since, would otherwise be continued
** and recorded as this run. Checked against the recorded hash of the step
** (none is recorded at a step off the hash stride; then nothing can be
** said before stepping, which is replay's job). */
static int check_rebuilt(dt_trace *trace, const rebuilt *r, dt_error *err)
{
    dt_step_hash *recorded;
    size_t count;
    if (dt_trace_read_hashes(trace, r->info.id, r->snapshot_step, r->snapshot_step, &recorded, &count, err))
        return -1;
    int rc = 0;
    dt_state_hash h;
    dt_world_keep_contact_records(r->world, r->info.hash_stride);
    if (count == 1 && dt_state_hash_compute(r->world, &h))
        rc = dt_fail(err, DT_ERR_INTERNAL, "resume: out of memory");
    else if (count == 1 && h.state != recorded[0].state)
        rc = dt_fail(err, DT_ERR_TRACE, "%s: run %lld: the state %s at step %llu hashes to %016llx, "
                     "the trace recorded %016llx at that step: the snapshot or the scene is not this "
                     "run's (a snapshot from another run, or the scene text edited); refusing to resume",
                     trace->store.path, (long long)r->info.id,
                     r->snapshot_step == 0 ? "built from the scene" : "restored from the snapshot",
                     (unsigned long long)r->snapshot_step, (unsigned long long)h.state,
                     (unsigned long long)recorded[0].state);
    free(recorded);
    return rc;
}

int dt_run_resume(const char *path, int64_t run, const dt_resume_options *o,
                    uint64_t *resumed_from, dt_error *err)
{
    dt_resume_options defaults = {0};
    if (!o) o = &defaults;
    /* before reading: what is resumed must not change until it is written */
    dt_writer_lock lock;
    if (dt_writer_lock_take(&lock, path, err)) return -1;
    dt_trace *trace = dt_trace_open(path, err);
    if (!trace) {
        dt_writer_lock_release(&lock);
        return -1;
    }
    rebuilt r = {0};
    dt_trace_run_info info;
    int rc = dt_store_check_hash_version(&trace->store, err);
    if (rc == 0) rc = dt_store_read_run(&trace->store, run, &info, err);
    if (rc == 0) {
        if (strcmp(info.status, "completed") == 0)
            rc = dt_fail(err, DT_ERR_INPUT, "%s: run %lld is completed (last step %llu); nothing to "
                         "resume", path, (long long)info.id, (unsigned long long)info.last_hash_step);
        run = info.id;
        dt_trace_run_info_free(&info);
    }
    if (rc == 0) rc = dt_rebuild(&trace->store, run, UINT64_MAX, o->scene, 0, true, &r, err);
    if (rc == 0) rc = check_rebuilt(trace, &r, err);
    /* The reader goes before the writer opens the file. */
    dt_trace_close(trace);
    dt_trace_output *writer = NULL;
    const char *remeasured[DT_RUN_FINAL_STAGES];
    int remeasured_count = rc == 0 ? dt_run_final_kpis_ahead(r.world, remeasured) : 0;
    if (rc == 0 && !(writer = dt_trace_output_reopen(path, &lock, run, r.snapshot_step, remeasured,
                                                     remeasured_count, err)))
        rc = -1;
    dt_writer_lock_release(&lock);  /* when no writer took it over */
    if (rc == 0) {
        if (resumed_from) *resumed_from = r.snapshot_step;
        dt_output out = dt_trace_output_make(writer);
        dt_run_identity id = {.scene = r.world->scene, .options = r.info.options,
                              .command_line = r.info.command_line};
        dt_run_control control = {.stop_after_step = o->stop_after_step, .quiet = o->quiet,
                                   .step = o->step, .step_context = o->step_context};
        rc = dt_run_world(r.world, &id, &out, &control, err);
    }
    dt_trace_output_close(writer);
    dt_rebuilt_free(&r);
    return rc;
}
