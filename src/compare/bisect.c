/*
** Bitwise bisect (see include/demtrace/bisect.h): from the recorded hashes
** to the exact first differing step and its field-by-field differences.
**
** The recorded hashes bracket the divergence: the last common recorded
** step that agrees and the first that differs. When they are not adjacent
** steps (strided hashes, or one run records fewer steps), both runs are
** re-executed from their last common snapshot at or before the bracket and
** hashed at every step; the step pinned lies after the bracket's start,
** where the record shows both equal. A re-execution is trusted only where
** it repeats the run's own recorded hashes: a non-deterministic run, or one
** written by another build, need not; then the bracket is reported as it
** is and the fields are compared at the next common snapshot, whose states
** are the recorded bits. Fields that come from such a run's re-execution at
** a step it recorded no hash for are marked unconfirmed.
*/
#include "compare/bisect_internal.h"

#include "compare/state_diff.h"
#include "trace/identity.h"
#include "trace/trace_internal.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

/* ---- describing the runs ------------------------------------------------ */

void dt_run_summary_fill(dt_run_summary *s, const dt_rerun *r)
{
    const dt_trace_run_info *i = &r->info;
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", dt_trace_path(r->trace));
    s->run = i->id;
    snprintf(s->scene, sizeof s->scene, "%s%s%s", i->scene_name, i->case_name[0] ? " / " : "",
             i->case_name);
    snprintf(s->integrator, sizeof s->integrator, "%s", dt_integrator_name(i->integrator));
    dt_scene_text_convention_text(i->scene_text, i->convention, s->convention, sizeof s->convention);
    s->threads = i->options.threads;
    s->nondeterministic = i->options.nondeterministic;
    s->time_step = i->time_step;
    s->particles = i->particle_count;
    s->last_step = dt_rerun_last_step(r);
    s->hash_stride = i->hash_stride;
    s->snapshot_every = i->snapshot_every;
    snprintf(s->build, sizeof s->build, "demtrace %s, %s, %s, flags \"%s\"", i->build_version,
             i->build_compiler, i->build_type, i->build_flags);
    snprintf(s->cpu, sizeof s->cpu, "%s", i->cpu_model);
    snprintf(s->status, sizeof s->status, "%s", i->status);
    s->perturbed = r->perturb_count > 0;
    s->perturbed_step = s->perturbed ? r->perturb[0].step : 0;
}

/* Up to 40 characters of text around `at`, on one line. */
static void excerpt(const char *text, size_t at, char *out, size_t size)
{
    size_t length = strlen(text), from = at > 20 ? at - 20 : 0;
    size_t n = length - from < 40 ? length - from : 40;
    snprintf(out, size, "%s%.*s%s", from ? "..." : "", (int)n, text + from,
             from + n < length ? "..." : "");
    for (char *c = out; *c; c++)
        if (*c == '\n' || *c == '\t' || *c == '\r') *c = ' ';
}

void dt_scene_note(const dt_trace_run_info *a, const dt_trace_run_info *b, char *out, size_t size)
{
    out[0] = '\0';
    if (!a->scene_text || !b->scene_text) {
        if (a->scene_text != b->scene_text || !a->scene_text)
            snprintf(out, size, "not compared (a scene built in code has no recorded text)");
        return;
    }
    size_t at = 0;
    while (a->scene_text[at] && a->scene_text[at] == b->scene_text[at]) at++;
    if (!a->scene_text[at] && !b->scene_text[at]) return;
    char ea[128], eb[128];
    excerpt(a->scene_text, at, ea, sizeof ea);
    excerpt(b->scene_text, at, eb, sizeof eb);
    snprintf(out, size, "differ at character %zu: A %s | B %s", at, ea, eb);
}

/* ---- opening ---------------------------------------------------------------- */

int dt_bisect_open(const char *path_a, const char *path_b, const dt_bisect_options *o,
                   dt_trace **trace_a, dt_trace **trace_b, dt_rerun *a, dt_rerun *b, dt_error *err)
{
    memset(a, 0, sizeof *a);
    memset(b, 0, sizeof *b);
    *trace_b = NULL;
    if (!(*trace_a = dt_trace_open(path_a, err))) return -1;
    if (!(*trace_b = dt_trace_open(path_b, err))) return -1;
    /* another version's hashes would all "differ", and a re-run interval
    ** would be checked against them */
    if (dt_store_check_hash_version(&(*trace_a)->store, err) || dt_store_check_hash_version(&(*trace_b)->store, err))
        return -1;
    if (dt_rerun_open(a, *trace_a, o->run_a, o->scene_a, err)) return -1;
    if (dt_rerun_open(b, *trace_b, o->run_b, o->scene_b, err)) return -1;
    if (a->info.particle_count != b->info.particle_count)
        return dt_fail(err, DT_ERR_INPUT, "%s: run %lld has %d particles and %s: run %lld has %d; "
                       "expected two runs of the same particles", path_a, (long long)a->info.id,
                       a->info.particle_count, path_b, (long long)b->info.id,
                       b->info.particle_count);
    return 0;
}

void dt_bisect_close(dt_trace *trace_a, dt_trace *trace_b, dt_rerun *a, dt_rerun *b)
{
    dt_rerun_close(a);
    dt_rerun_close(b);
    dt_trace_close(trace_a);
    dt_trace_close(trace_b);
}

/* ---- the search ------------------------------------------------------------- */

typedef struct recorded {
    dt_step_hash *hashes;
    size_t count;
} recorded;

static int read_all(dt_rerun *r, recorded *out, dt_error *err)
{
    if (dt_trace_read_hashes(r->trace, r->info.id, 0, UINT64_MAX, &out->hashes, &out->count, err))
        return -1;
    if (out->count == 0)
        return dt_fail(err, DT_ERR_INPUT, "%s: run %lld recorded no state hashes; expected a run "
                       "traced with hashes on", dt_trace_path(r->trace), (long long)r->info.id);
    return 0;
}

/* The recorded hash of `step`, or NULL. */
static const dt_step_hash *find(const recorded *r, uint64_t step)
{
    return dt_step_hash_find(r->hashes, r->count, step);
}

static unsigned groups_differ(const uint64_t *a, const uint64_t *b)
{
    unsigned groups = 0;
    for (int g = 0; g < DT_HASH_GROUPS; g++)
        if (a[g] != b[g]) groups |= 1u << g;
    return groups;
}

/* Merge the two step lists: common steps, and the bracket. */
static void compare_recorded(const recorded *ra, const recorded *rb, dt_bisect_result *out)
{
    size_t ka = 0, kb = 0;
    while (ka < ra->count && kb < rb->count) {
        const dt_step_hash *ha = &ra->hashes[ka], *hb = &rb->hashes[kb];
        if (ha->step < hb->step) { ka++; continue; }
        if (hb->step < ha->step) { kb++; continue; }
        if (out->common_steps++ == 0) out->first_common = ha->step;
        out->last_common = ha->step;
        if (!out->differ && ha->state != hb->state) {
            out->differ = true;
            out->recorded_diff = ha->step;
            out->recorded_groups = groups_differ(ha->group, hb->group);
        } else if (!out->differ) {
            out->has_equal = true;
            out->last_equal = ha->step;
        }
        ka++, kb++;
    }
    out->same_steps = out->common_steps == ra->count && out->common_steps == rb->count;
}

/* Does the re-execution at its current step repeat the run's record? */
static void check_reproduced(const recorded *rec, const dt_state_hash *h, bool *ok, uint64_t *where)
{
    const dt_step_hash *want = find(rec, h->step);
    if (*ok && want && want->state != h->state) {
        *ok = false;
        *where = h->step;
    }
}

/* Step both runs from their common snapshot at or before `before` to
** `to`, the first recorded step that differs, and pin the first step whose
** hashes differ after the last recorded step where both agree: the record
** shows them equal there, so a difference at or before it is the
** re-executions' own (a non-deterministic run need not repeat itself).
** Stepping on to `to` checks the pinned step's re-executions against the
** recorded hashes on both sides of it; a run that does not repeat one
** unpins it. */
static int pin(dt_rerun *a, dt_rerun *b, const recorded *ra, const recorded *rb, uint64_t before,
               uint64_t to, dt_bisect_result *out, dt_error *err)
{
    uint64_t snapshot;
    int found = dt_rerun_common_snapshot(a, b, before, &snapshot, err);
    if (found < 0) return -1;
    if (found == 0) {
        snprintf(out->note, sizeof out->note, "the runs have no common snapshot at or before step %"
                 PRIu64 " to re-execute from", before);
        return 0;
    }
    out->reexecuted = true;
    out->rerun_from = snapshot;
    if (dt_rerun_seek(a, snapshot, err) || dt_rerun_seek(b, snapshot, err)) return -1;
    for (;;) {
        dt_state_hash ha, hb;
        if (dt_rerun_hash(a, &ha, err) || dt_rerun_hash(b, &hb, err)) return -1;
        check_reproduced(ra, &ha, &out->reproduced_a, &out->unreproduced_a);
        check_reproduced(rb, &hb, &out->reproduced_b, &out->unreproduced_b);
        if (!out->reproduced_a || !out->reproduced_b) {
            out->pinned = false;
            out->first_step = out->recorded_diff;
            out->first_groups = out->recorded_groups;
            return 0;
        }
        bool proven_equal = out->has_equal && ha.step <= out->last_equal;
        if (!out->pinned && !proven_equal && ha.state != hb.state) {
            out->pinned = true;
            out->first_step = ha.step;
            out->first_groups = groups_differ(ha.group, hb.group);
        }
        if (ha.step >= to) return 0;
        if (dt_rerun_step(a, err) || dt_rerun_step(b, err)) return -1;
    }
}

/* Both runs at `step`, re-executed; false when either does not repeat its
** recorded hash there. */
static int seek_both(dt_rerun *a, dt_rerun *b, const recorded *ra, const recorded *rb,
                     uint64_t step, dt_bisect_result *out, dt_error *err)
{
    if (dt_rerun_seek(a, step, err) || dt_rerun_seek(b, step, err)) return -1;
    dt_state_hash ha, hb;
    if (dt_rerun_hash(a, &ha, err) || dt_rerun_hash(b, &hb, err)) return -1;
    check_reproduced(ra, &ha, &out->reproduced_a, &out->unreproduced_a);
    check_reproduced(rb, &hb, &out->reproduced_b, &out->unreproduced_b);
    return 0;
}

/* Does a re-execution here give the run's own bits? Not for a
** non-deterministic run, nor one another build wrote. */
static bool repeats_itself(const dt_trace_run_info *i)
{
    return !i->options.nondeterministic && dt_bits_promised(dt_build_differences_from_this(i));
}

static int compare_fields(dt_rerun *a, dt_rerun *b, const recorded *ra, const recorded *rb,
                          dt_bisect_result *out, dt_error *err)
{
    if (out->pinned && seek_both(a, b, ra, rb, out->first_step, out, err)) return -1;
    if (out->pinned && out->reproduced_a && out->reproduced_b) {
        dt_state_diff_compute(a->world, b->world, &out->state);
        out->state_valid = true;
        out->unconfirmed_a = !find(ra, out->first_step) && !repeats_itself(&a->info);
        out->unconfirmed_b = !find(rb, out->first_step) && !repeats_itself(&b->info);
        return 0;
    }
    /* The states at first_step are not both the recorded ones: compare the
    ** recorded bits of the first snapshot both runs have from there on whose
    ** states differ (a difference can die out and come back, as a sphere
    ** settles and then rolls), else of the last one. */
    uint64_t at = out->first_step;
    for (;;) {
        int found = dt_rerun_next_common_snapshot(a, b, at, &at, err);
        if (found <= 0) return found;
        if (dt_rerun_restore_at(a, at, err) || dt_rerun_restore_at(b, at, err)) return -1;
        dt_state_diff_compute(a->world, b->world, &out->state);
        out->state_valid = true;
        out->state_from_snapshots = true;
        if (dt_state_diff_any(&out->state)) return 0;
        at++;
    }
}

int dt_bisect_runs(dt_rerun *a, dt_rerun *b, dt_bisect_result *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    dt_run_summary_fill(&out->a, a);
    dt_run_summary_fill(&out->b, b);
    out->build_differences = dt_build_differences(&a->info, &b->info);
    dt_scene_note(&a->info, &b->info, out->scene_note, sizeof out->scene_note);
    out->reproduced_a = out->reproduced_b = true;
    recorded ra = {0}, rb = {0};
    int rc = read_all(a, &ra, err);
    if (rc == 0) rc = read_all(b, &rb, err);
    if (rc == 0) {
        compare_recorded(&ra, &rb, out);
        if (out->common_steps == 0)
            rc = dt_fail(err, DT_ERR_INPUT, "%s: run %lld and %s: run %lld recorded no step in common "
                         "(hash strides %u and %u)", out->a.path, (long long)out->a.run, out->b.path,
                         (long long)out->b.run, out->a.hash_stride, out->b.hash_stride);
    }
    if (rc == 0 && out->differ) {
        out->first_step = out->recorded_diff;
        out->first_groups = out->recorded_groups;
        /* Exact when nothing can lie between the bracket's ends. */
        bool adjacent = out->has_equal ? out->recorded_diff == out->last_equal + 1
                                       : out->recorded_diff == 0;
        if (adjacent) out->pinned = true;
        else {
            uint64_t before = out->has_equal ? out->last_equal : out->recorded_diff - 1;
            rc = pin(a, b, &ra, &rb, before, out->recorded_diff, out, err);
        }
        if (rc == 0) rc = compare_fields(a, b, &ra, &rb, out, err);
    }
    free(ra.hashes);
    free(rb.hashes);
    return rc;
}

int dt_bisect_bitwise(const char *path_a, const char *path_b, const dt_bisect_options *options,
                      dt_bisect_result *out, dt_error *err)
{
    dt_bisect_options defaults = {0};
    if (!options) options = &defaults;
    dt_trace *ta = NULL, *tb = NULL;
    dt_rerun a, b;
    int rc = dt_bisect_open(path_a, path_b, options, &ta, &tb, &a, &b, err);
    if (rc == 0) rc = dt_bisect_runs(&a, &b, out, err);
    dt_bisect_close(ta, tb, &a, &b);
    return rc;
}

const char *dt_norm_name(dt_norm_kind norm)
{
    return norm == DT_NORM_RMS ? "rms" : "max";
}
