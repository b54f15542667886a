/*
** The validity checks in the run loop (see validity_run.h).
*/
#include "run/validity_run.h"

#include <stdio.h>
#include <string.h>

static int take_checkpoint(dt_run_validity *rv, const dt_world *world, dt_error *err)
{
    if (!rv->checkpoints) return 0;
    if (dt_snapshot_encode(world, &rv->checkpoint, err)) return -1;
    rv->checkpoint_step = world->step;
    rv->have_checkpoint = true;
    return 0;
}

/* The findings in order: each warning an event; a stop the run's error. */
static int report(dt_run_validity *rv, const dt_world *world, dt_output *out, const dt_validity_finding *found,
                  int count, dt_error *err)
{
    for (int k = 0; k < count; k++) {
        const dt_validity_finding *f = &found[k];
        if (f->stop) {
            dt_validity_event_kind(f, rv->stop_kind, sizeof rv->stop_kind);
            return dt_fail(err, DT_ERR_NUMERIC, "%s", f->message);
        }
        char kind[48];
        dt_validity_event_kind(f, kind, sizeof kind);
        if (out->event && out->event(out->self, world, kind, f->message, err)) return -1;
    }
    return 0;
}

int dt_run_validity_start(dt_run_validity *rv, dt_world *world, uint64_t last_step, dt_output *out,
                          dt_error *err)
{
    memset(rv, 0, sizeof *rv);
    dt_validity_init(&rv->checks, world, last_step);
    rv->checkpoints = out->snapshot != NULL;
    rv->good_step = world->step;
    if (world->step == 0) {
        dt_validity_finding found[DT_CHECK_COUNT];
        int count = dt_validity_check_start(&rv->checks, world, found);
        if (report(rv, world, out, found, count, err)) return -1;
    }
    return take_checkpoint(rv, world, err);
}

bool dt_run_validity_reads(const dt_run_validity *rv, uint64_t step)
{
    return dt_validity_due(&rv->checks, step);
}

int dt_run_validity_after_step(dt_run_validity *rv, dt_world *world, dt_output *out, dt_error *err)
{
    if (!dt_run_validity_reads(rv, world->step)) return 0;
    if (dt_world_require_state(world, "the validity checks", err)) return -1;
    dt_validity_finding found[DT_CHECK_COUNT];
    int count = dt_validity_check(&rv->checks, world, found);
    if (report(rv, world, out, found, count, err)) return -1;
    rv->good_step = world->step;
    if (world->step - rv->checkpoint_step >= DT_VALIDITY_CHECKPOINT_EVERY)
        return take_checkpoint(rv, world, err);
    return 0;
}

/* Back to the checkpoint, forward to the last good step, snapshot, and on
** to `failed`, so that the world ends where the run stopped. */
static int record_last_good(dt_run_validity *rv, dt_world *world, dt_output *out, uint64_t failed,
                            dt_error *err)
{
    if (dt_world_restore_raw_snapshot(world, rv->checkpoint.raw.data, rv->checkpoint.raw.size, err))
        return -1;
    while (world->step < rv->good_step)
        if (dt_world_step(world, err)) return -1;
    if (out->snapshot(out->self, world, err)) return -1;
    dt_error again;  /* the failure itself, which comes back on its step */
    while (world->step < failed && dt_world_step(world, &again) == 0) {}
    if (world->step != failed)
        return dt_fail(err, DT_ERR_INTERNAL, "rebuilding the last good state ended at step %llu, "
                       "not %llu", (unsigned long long)world->step, (unsigned long long)failed);
    return 0;
}

void dt_run_validity_failed(dt_run_validity *rv, dt_world *world, dt_output *out, const dt_error *err)
{
    if (!err || err->code != DT_ERR_NUMERIC) return;
    uint64_t failed = world->step;
    char note[128] = "";
    if (rv->have_checkpoint && failed > rv->good_step) {
        dt_error why = {0};
        if (record_last_good(rv, world, out, failed, &why) == 0)
            snprintf(note, sizeof note, "; last good state: step %llu (snapshot in the trace)",
                     (unsigned long long)rv->good_step);
        else
            fprintf(stderr, "demtrace: the last good state was not recorded: %s\n", why.message);
    }
    if (!out->event) return;
    char message[sizeof err->message + sizeof note];
    snprintf(message, sizeof message, "%s%s", err->message, note);
    dt_error ignored;
    out->event(out->self, world, rv->stop_kind[0] ? rv->stop_kind : "blow_up", message, &ignored);
}

void dt_run_validity_free(dt_run_validity *rv)
{
    dt_snapshot_buffers_free(&rv->checkpoint);
}
