/*
** Replay (docs/trace-schema.md, "Replay"), and the rebuilding of a
** recorded run's world that replay and resume (run/resume.c) share: the
** scene from its recorded canonical text (or one the caller passes, for
** scenes built in code), the recorded thread count and mode, then a
** snapshot restored. Replay then steps and compares every recorded hash,
** stopping at the first that differs.
*/
#include "trace/trace_internal.h"

#include "common/clock.h"
#include "engine/world_impl.h"
#include "trace/canonical.h"
#include "trace/identity.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef dt_rebuilt rebuilt;

void dt_rebuilt_free(dt_rebuilt *r)
{
    dt_world_destroy(r->world);
    if (r->own_scene) dt_scene_free(&r->scene);
    dt_trace_run_info_free(&r->info);
    memset(r, 0, sizeof *r);
}

int dt_rebuild(dt_store *s, int64_t run, uint64_t step, const dt_scene *scene, int threads,
               bool fresh_at_zero, dt_rebuilt *r, dt_error *err)
{
    memset(r, 0, sizeof *r);
    if (dt_store_read_run(s, run, &r->info, err)) return -1;
    const dt_scene *use = scene;
    if (!use) {
        if (dt_store_load_scene(s, &r->info, &r->scene, err)) return -1;
        r->own_scene = true;
        use = &r->scene;
    } else if (use->particle_count != r->info.particle_count) {
        return dt_fail(err, DT_ERR_INPUT, "%s: run %lld had %d particles, the scene given has %d",
                       s->path, (long long)r->info.id, r->info.particle_count, use->particle_count);
    }
    dt_run_options options = r->info.options;
    if (threads > 0) options.threads = threads;
    r->world = dt_world_create(use, &options, err);
    if (!r->world) return dt_error_prefix(err, "%s: run %lld: ", s->path, (long long)r->info.id);
    int found = dt_store_find_snapshot(s, r->info.id, step, &r->snapshot_step, err);
    if (found < 0) return -1;
    if (found == 0)
        return dt_fail(err, DT_ERR_TRACE, "%s: run %lld has no snapshot at or before step %llu",
                       s->path, (long long)r->info.id, (unsigned long long)step);
    if (fresh_at_zero && r->snapshot_step == 0) return 0;
    return dt_store_restore(s, r->info.id, r->snapshot_step, r->world, err);
}

/* The step hash covers the counts and the five group hashes, and the
** groups cover every count its header holds (particles, walls, live
** contacts): groups that all agree beside a step hash that does not are not
** the state's doing, and neither is a group that differs under an agreeing
** step hash. Either way the row disagrees with itself. */
unsigned dt_describe_hash_row(const dt_state_hash *state, const dt_step_hash *row, bool *damaged,
                              char *what, size_t what_size, char *detail, size_t detail_size)
{
    unsigned groups = 0;
    for (int g = 0; g < DT_HASH_GROUPS; g++)
        if (state->group[g] != row->group[g]) groups |= 1u << g;
    char names[128];
    dt_hash_group_list(groups, names, sizeof names);
    bool several = (groups & (groups - 1)) != 0;
    *damaged = (state->state != row->state) != (groups != 0);
    what[0] = detail[0] = '\0';
    if (state->state != row->state && groups) {
        snprintf(what, what_size, "differs from the recorded hash");
        snprintf(detail, detail_size, "%s differ", names);
    } else if (state->state != row->state) {
        snprintf(what, what_size, "disagrees with the record, whose step hash disagrees with its own "
                 "group hashes (they all agree with the state): the record is damaged");
    } else if (groups) {
        snprintf(what, what_size, "disagrees with the record, whose %s hash%s disagree%s with the "
                 "state (its step hash agrees): the record is damaged", names, several ? "es" : "",
                 several ? "" : "s");
    }
    return groups;
}

static int mismatch(const char *path, const rebuilt *r, const dt_replay_report *out, const char *what,
                    const char *detail, dt_error *err)
{
    /* a damaged record is the record's fault, whoever replays it */
    const char *why = out->record_damaged ? ""
        : r->info.options.nondeterministic
        ? "; the run was non-deterministic, so its hashes are not expected to repeat"
        : (!dt_bits_promised(out->build_differences) ? "; the trace was written by another build" : "");
    return dt_fail(err, DT_ERR_MISMATCH, "%s: run %lld: step %llu %s (%s%sreplayed from the snapshot "
                   "at step %llu)%s", path, (long long)r->info.id,
                   (unsigned long long)out->mismatch_step, what, detail, detail[0] ? "; " : "",
                   (unsigned long long)r->snapshot_step, why);
}

/* Compare the state at its step with the recorded row; fills the report. */
static int compare_row(const char *path, const rebuilt *r, const dt_state_hash *h,
                       const dt_step_hash *row, dt_replay_report *out, dt_error *err)
{
    char what[256], detail[128];
    bool damaged;
    unsigned groups = dt_describe_hash_row(h, row, &damaged, what, sizeof what, detail, sizeof detail);
    if (!what[0]) return 0;
    out->mismatch = true;
    out->record_damaged = damaged;
    out->mismatch_step = h->step;
    out->expected = row->state;
    out->actual = h->state;
    out->groups_differ = groups;
    return mismatch(path, r, out, what, detail, err);
}

int dt_trace_replay_ex(const char *path, int64_t run, const dt_replay_options *o,
                       dt_replay_report *out, dt_error *err)
{
    dt_replay_options defaults = {0};
    if (!o) o = &defaults;
    dt_replay_report scratch_report;
    if (!out) out = &scratch_report;
    memset(out, 0, sizeof *out);
    double started = dt_monotonic_seconds();
    dt_trace *trace = dt_trace_open(path, err);
    if (!trace) return -1;
    rebuilt r;
    dt_step_hash *hashes = NULL;
    size_t count = 0;
    memset(&r, 0, sizeof r);
    int rc = dt_store_check_hash_version(&trace->store, err);
    if (rc == 0) rc = dt_rebuild(&trace->store, run, o->from_step, o->scene, o->threads, false, &r, err);
    if (rc == 0) {
        out->run = r.info.id;
        out->snapshot_step = r.snapshot_step;
        out->build_differences = dt_build_differences_from_this(&r.info);
        uint64_t to = o->to_step ? o->to_step : r.info.last_hash_step;
        if (r.info.hash_rows == 0)
            rc = dt_fail(err, DT_ERR_TRACE, "%s: run %lld recorded no hashes; nothing to verify",
                         path, (long long)r.info.id);
        else
            rc = dt_trace_read_hashes(trace, r.info.id, r.snapshot_step, to, &hashes, &count, err);
    }
    uint64_t last = count ? hashes[count - 1].step : r.snapshot_step;
    uint32_t stride = r.info.hash_stride;
    if (rc == 0) dt_world_keep_contact_records(r.world, stride);
    for (size_t k = 0; rc == 0 && k < count;) {
        dt_world *w = r.world;
        if (w->step == hashes[k].step) {
            dt_state_hash h;
            if (dt_state_hash_compute(w, &h)) {
                rc = dt_fail(err, DT_ERR_INTERNAL, "replay: out of memory");
                break;
            }
            out->hashes_checked++;
            if ((rc = compare_row(path, &r, &h, &hashes[k], out, err))) break;
            k++;
        } else if (stride && w->step % stride == 0) {
            /* the writer records every stride-th step: a row missing here
            ** leaves the step unverified, which replay must not pass over */
            out->mismatch = out->missing_row = out->record_damaged = true;
            out->mismatch_step = w->step;
            char what[128];
            snprintf(what, sizeof what, "has no recorded hash, though the run recorded one every %u "
                     "step%s: a gap in the record", stride, stride == 1 ? "" : "s");
            rc = mismatch(path, &r, out, what, "", err);
            break;
        }
        if (w->step >= last) break;
        if (dt_world_step(w, err)) {
            dt_error_prefix(err, "%s: run %lld: replay: ", path, (long long)r.info.id);
            rc = -1;
        }
    }
    if (r.world) out->last_step = r.world->step;
    out->seconds = dt_monotonic_seconds() - started;
    free(hashes);
    dt_rebuilt_free(&r);
    dt_trace_close(trace);
    return rc;
}

/* The world at `step` (see trace.h); contacts: the last step taken with
** them kept, from the state before it (step 0: the initial evaluation's). */
static dt_world *world_at(dt_trace *trace, int64_t run, uint64_t step, const dt_scene *scene, dt_scene *loaded,
                          dt_contact_forces *contacts, dt_error *err)
{
    dt_rebuilt r;
    dt_scene_init(loaded);
    uint64_t before = contacts && step > 0 ? step - 1 : step;
    if (dt_rebuild(&trace->store, run, before, scene, 0, false, &r, err)) {
        dt_rebuilt_free(&r);
        return NULL;
    }
    uint64_t last = dt_trace_run_last_step(&r.info);
    if (step > last) {
        dt_fail(err, DT_ERR_INPUT, "%s: run %lld: step %llu is after the last recorded step %llu; expected a step "
                "from 0 to %llu", trace->store.path, (long long)r.info.id, (unsigned long long)step,
                (unsigned long long)last, (unsigned long long)last);
        dt_rebuilt_free(&r);
        return NULL;
    }
    int rc = 0;
    while (rc == 0 && r.world->step < before) rc = dt_world_step(r.world, err);
    if (rc == 0 && contacts)
        rc = step > 0 ? dt_world_step_with_contacts(r.world, contacts, err)
                      : dt_world_initial_contacts(r.world, contacts, err);
    if (rc) {
        dt_error_prefix(err, "%s: run %lld: ", trace->store.path, (long long)r.info.id);
        dt_rebuilt_free(&r);
        return NULL;
    }
    dt_world *world = r.world;
    r.world = NULL;
    if (r.own_scene) {
        /* the scene moves to the caller; its arrays stay where they are, so
        ** only the world's pointer to the struct itself must follow */
        *loaded = r.scene;
        world->scene = loaded;
        r.own_scene = false;
    }
    dt_rebuilt_free(&r);
    return world;
}

dt_world *dt_trace_world_at(dt_trace *trace, int64_t run, uint64_t step, const dt_scene *scene,
                            dt_scene *loaded, dt_error *err)
{
    return world_at(trace, run, step, scene, loaded, NULL, err);
}

dt_world *dt_trace_world_with_contacts(dt_trace *trace, int64_t run, uint64_t step, const dt_scene *scene,
                                       dt_scene *loaded, dt_contact_forces *contacts, dt_error *err)
{
    return world_at(trace, run, step, scene, loaded, contacts, err);
}

int dt_trace_replay(const char *path, int64_t run, uint64_t from_step, dt_replay_report *out,
                    dt_error *err)
{
    dt_replay_options o = {.from_step = from_step};
    return dt_trace_replay_ex(path, run, &o, out, err);
}
