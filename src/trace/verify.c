/*
** Verify (demtrace verify; API: trace.h, "verify"; what each check means:
** docs/trace-schema.md, "Verify").
**
** A trace is trusted only as far as it has been checked, and each check
** here asks the record a question its writer answers by construction:
** SQLite's full integrity check for the file; for each run, the column
** types and values of its runs row, a steps row at every hash_stride-th
** step from 0 to the last step (and the last step) and none off that
** stride, a snapshot at every snapshot_every-th step (and the final one of
** a run that ended), each restored by the snapshot module's own restore,
** with every check a restore makes, and hashed against its step's row;
** with --replay, each snapshot interval re-executed by replay.
**
** The checks of a run stop at its first finding, so a verdict names one
** thing, the first in the order above. The connection is read-only and no
** check writes: a verified or failed file is left as it was.
*/
#include "trace/trace_internal.h"

#include "engine/world_impl.h"
#include "trace/snapshot.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NOT_FOUND UINT64_MAX

/* The run's verdict "FAIL: ..."; returns 1, a check's "found something". */
static int fail(dt_verify_run *v, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(dt_verify_run *v, const char *fmt, ...)
{
    v->outcome = DT_VERIFY_FAIL;
    int used = snprintf(v->verdict, sizeof v->verdict, "FAIL: ");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->verdict + used, sizeof v->verdict - (size_t)used, fmt, ap);
    va_end(ap);
    return 1;
}

/* A message of the trace's reader or replay without its "FILE: run N: ",
** which the verdict line already says. */
static const char *run_message(const char *message, const char *path, int64_t run)
{
    char prefix[1200];
    snprintf(prefix, sizeof prefix, "%s: run %" PRId64 ": ", path, run);
    size_t n = strlen(prefix);
    return strncmp(message, prefix, n) == 0 ? message + n : message;
}

/* ---- the runs row ----------------------------------------------------- */

typedef struct column_type {
    const char *name;
    const char *type;          /* SQLite's typeof() */
    bool nullable;
} column_type;

static const column_type run_columns[] = {
    {"scene_name", "text", false}, {"case_name", "text", false}, {"scene_source", "text", false},
    {"scene_text", "text", true}, {"seed", "integer", false}, {"integrator", "text", false},
    {"convention", "text", false}, {"threads", "integer", false}, {"mode", "text", false},
    {"time_step", "real", false}, {"duration", "real", false}, {"particle_count", "integer", false},
    {"wall_count", "integer", false}, {"hash_stride", "integer", false},
    {"snapshot_every", "integer", false}, {"build_version", "text", false},
    {"build_compiler", "text", false}, {"build_type", "text", false}, {"build_flags", "text", false},
    {"cpu_model", "text", false}, {"command_line", "text", false}, {"started_utc", "text", false},
    {"ended_utc", "text", true}, {"status", "text", false}, {"resumed", "integer", false},
};

/* A table of a run's rows, its columns and the column that names a row
** in a message: "id" (the runs row itself), "step" or "name". */
typedef struct table_types {
    const char *table, *key;
    const column_type *columns;
    int count;
} table_types;

/* Every column of the run's rows of a table of its type: SQLite stores what
** it is given whatever a column's declared type, and the reader would take
** a text hash for 0. */
static int check_types(dt_store *s, const table_types *t, int64_t run, dt_verify_run *v, dt_error *err)
{
    bool runs = strcmp(t->key, "id") == 0;
    char sql[2048];
    int used = snprintf(sql, sizeof sql, "SELECT %s", t->key);
    for (int c = 0; c < t->count; c++)
        used += snprintf(sql + used, sizeof sql - (size_t)used, ", typeof(%s)", t->columns[c].name);
    snprintf(sql + used, sizeof sql - (size_t)used, " FROM %s WHERE %s = ?1 ORDER BY 1", t->table,
             runs ? "id" : "run");
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, sql, err)) return -1;
    const char *doing = "checking the column types";
    int found = 0;
    int row = dt_store_query(s, st, doing, err, "i", run);
    for (; row > 0 && !found; row = dt_store_next(s, st, doing, err)) {
        for (int c = 0; c < t->count && !found; c++) {
            const column_type *column = &t->columns[c];
            const char *type = dt_store_text(st, 1 + c);
            if (strcmp(type, column->type) == 0 || (column->nullable && strcmp(type, "null") == 0))
                continue;
            char which[160] = "";
            if (strcmp(t->key, "step") == 0) snprintf(which, sizeof which, " at step %s", dt_store_text(st, 0));
            else if (!runs) snprintf(which, sizeof which, " %.120s", dt_store_text(st, 0));
            found = fail(v, "%s row%s: %s is %s, expected %s%s", t->table, which, column->name, type,
                         strcmp(column->type, "integer") == 0 ? "an " : "", column->type);
        }
    }
    sqlite3_finalize(st);
    return row < 0 ? -1 : found;
}

/* Values the writer can never have written. */
static int check_run_values(dt_store *s, const dt_trace_run_info *i, dt_verify_run *v, dt_error *err)
{
    int64_t row[4];  /* hash_stride, snapshot_every, threads, resumed */
    if (dt_store_row_int64s(s, "SELECT hash_stride, snapshot_every, threads, resumed FROM runs WHERE id = ?1",
                            "reading the run's row", err, row, 4, "i", i->id) < 0)
        return -1;
    int64_t stride = row[0], every = row[1], threads = row[2], resumed = row[3];
    if (threads < 1) return fail(v, "runs row: threads is %" PRId64 ", expected at least 1", threads);
    if (!(i->time_step > 0) || !isfinite(i->time_step))
        return fail(v, "runs row: time_step is %.17g, expected a positive number of seconds", i->time_step);
    if (!(i->duration >= 0) || !isfinite(i->duration))
        return fail(v, "runs row: duration is %.17g, expected a number of seconds >= 0", i->duration);
    if (i->particle_count < 1 || i->wall_count < 0)
        return fail(v, "runs row: %d particles and %d walls, expected at least 1 particle",
                    i->particle_count, i->wall_count);
    if (stride < 0 || stride > UINT32_MAX || every < 0 || resumed < 0)
        return fail(v, "runs row: hash_stride %" PRId64 ", snapshot_every %" PRId64 ", resumed %" PRId64
                    ", expected counts >= 0", stride, every, resumed);
    bool running = strcmp(i->status, "running") == 0;
    if (!running && strcmp(i->status, "completed") != 0 && strcmp(i->status, "interrupted") != 0 &&
        strncmp(i->status, "failed: ", 8) != 0)
        return fail(v, "runs row: status \"%s\", expected running, completed, interrupted or "
                    "\"failed: ...\"", i->status);
    if (running != (i->ended_utc == NULL))
        return fail(v, "runs row: status %s %s an end time", running ? "running" : i->status,
                    running ? "with" : "without");
    return 0;
}

/* The run's last step: the one its end recorded (stats.last_step), or for
** a run that never ended (killed) the last it recorded anything for. */
static int last_step(dt_store *s, const dt_trace_run_info *i, uint64_t *last, bool *ended,
                     dt_verify_run *v, dt_error *err)
{
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT typeof(value), value FROM stats WHERE run = ?1 AND "
                         "name = 'last_step'", err))
        return -1;
    int row = dt_store_query(s, st, "reading the run's last step", err, "i", i->id);
    bool integer = row > 0 && strcmp(dt_store_text(st, 0), "integer") == 0;
    int64_t value = row > 0 ? sqlite3_column_int64(st, 1) : 0;
    sqlite3_finalize(st);
    if (row < 0) return -1;
    *ended = row > 0;
    if (row > 0 && (!integer || value < 0))
        return fail(v, "stats row last_step is not a step number");
    if (row > 0) {
        *last = (uint64_t)value;
        return 0;
    }
    if (strcmp(i->status, "running") != 0)
        return fail(v, "the run ended (status %s) but its stats have no last_step", i->status);
    *last = i->hash_rows ? i->last_hash_step : 0;
    if (i->snapshot_rows && i->last_snapshot_step > *last) *last = i->last_snapshot_step;
    return 0;
}

/* ---- which steps have rows -------------------------------------------- */

/* The first step a run must have a row for and has not: every `every`-th
** from 0 to `last`, then `last` itself when `final`. `steps` increase. */
static uint64_t first_missing(const uint64_t *steps, size_t count, uint64_t every, uint64_t last,
                              bool final)
{
    size_t k = 0;
    for (uint64_t want = 0; want <= last; want += every) {
        while (k < count && steps[k] < want) k++;
        if (k == count || steps[k] != want) return want;
        if (last - want < every) break;  /* the next would pass last (or wrap) */
    }
    if (final && (count == 0 || steps[count - 1] != last)) return last;
    return NOT_FOUND;
}

/* A steps row against the run: not after its last step, on the hash
** stride (or the last step), time = step x time_step. */
static int check_step_row(const dt_step_hash *row, uint32_t stride, uint64_t last, double time_step,
                          dt_verify_run *v)
{
    if (row->step > last)
        return fail(v, "steps row at step %" PRIu64 " is after the run's last step %" PRIu64, row->step,
                    last);
    if (row->step != last && row->step % stride != 0)
        return fail(v, "steps row at step %" PRIu64 " is off the hash stride (every %u steps)", row->step,
                    stride);
    if (row->time != (double)row->step * time_step)
        return fail(v, "steps row at step %" PRIu64 ": time %.17g s, expected step x time_step = %.17g s",
                    row->step, row->time, (double)row->step * time_step);
    return 0;
}

static const column_type step_columns[] = {
    {"step", "integer", false}, {"time", "real", false}, {"state_hash", "integer", false}, {"positions_hash", "integer", false},
    {"velocities_hash", "integer", false}, {"rotations_hash", "integer", false},
    {"walls_hash", "integer", false}, {"contacts_hash", "integer", false},
};

static const column_type snapshot_columns[] = {
    {"step", "integer", false}, {"time", "real", false}, {"format", "integer", false}, {"raw_size", "integer", false},
    {"data", "blob", false},
};
static const column_type kpi_series_columns[] = {
    {"step", "integer", false}, {"time", "real", false}, {"name", "text", false}, {"value", "real", true},
};
static const column_type kpi_final_columns[] = {
    {"name", "text", false}, {"value", "real", true}, {"details", "text", true},
};
static const column_type event_columns[] = {
    {"step", "integer", false}, {"time", "real", false}, {"kind", "text", false}, {"message", "text", false},
};
static const column_type stat_columns[] = {{"name", "text", false}, {"value", "integer", false}};

#define TABLE(name, key, columns) {name, key, columns, (int)(sizeof columns / sizeof columns[0])}
static const table_types runs_table = TABLE("runs", "id", run_columns);
static const table_types steps_table = TABLE("steps", "step", step_columns);
static const table_types snapshots_table = TABLE("snapshots", "step", snapshot_columns);
/* the rows the checks below read no further */
static const table_types other_tables[] = {
    TABLE("kpi_series", "step", kpi_series_columns), TABLE("kpi_final", "name", kpi_final_columns),
    TABLE("events", "step", event_columns), TABLE("stats", "name", stat_columns),
};

/* ---- a run ------------------------------------------------------------ */

typedef struct run_check {
    dt_trace *trace;
    const dt_verify_options *o;
    dt_trace_run_info info;
    dt_scene scene;
    bool own_scene;
    const dt_scene *use;
    uint64_t last;
    bool ended;
    dt_step_hash *hashes;
    size_t hash_count;
    uint64_t *snapshots;
    size_t snapshot_count;
    size_t snapshots_hashed;   /* restored at a step with a row, and hashed */
    uint64_t replayed_hashes;
} run_check;

static int check_steps(run_check *c, dt_verify_run *v, dt_error *err)
{
    dt_store *s = &c->trace->store;
    int found = check_types(s, &steps_table, c->info.id, v, err);
    if (found) return found;
    if (dt_trace_read_hashes(c->trace, c->info.id, 0, UINT64_MAX, &c->hashes, &c->hash_count, err))
        return -1;
    uint32_t stride = c->info.hash_stride;
    if (stride == 0 && c->hash_count)
        return fail(v, "steps row at step %" PRIu64 ", but the run recorded no hashes (hash_stride 0)",
                    c->hashes[0].step);
    if (stride == 0) return 0;
    uint64_t *steps = malloc((c->hash_count ? c->hash_count : 1) * sizeof *steps);
    if (!steps) return dt_fail(err, DT_ERR_INTERNAL, "verify: out of memory");
    for (size_t k = 0; k < c->hash_count && !found; k++) {
        steps[k] = c->hashes[k].step;
        found = check_step_row(&c->hashes[k], stride, c->last, c->info.time_step, v);
    }
    uint64_t missing = found ? NOT_FOUND : first_missing(steps, c->hash_count, stride, c->last, c->ended);
    free(steps);
    if (missing != NOT_FOUND)
        found = fail(v, "no steps row at step %" PRIu64 ": a gap in the record (a hash every %u step%s "
                     "from 0 to %" PRIu64 ")", missing, stride, stride == 1 ? "" : "s", c->last);
    return found;
}

/* Restore the snapshot at `step` into a fresh world, as replay and resume
** do, so that a restore's every check runs; then its step and hash. */
static int check_snapshot(run_check *c, uint64_t step, dt_verify_run *v, dt_error *err)
{
    dt_store *s = &c->trace->store;
    void *blob;
    size_t size;
    if (dt_store_read_snapshot(s, c->info.id, step, &blob, &size, NULL, err)) return -1;
    dt_run_options options = c->info.options;
    if (c->o->threads > 0) options.threads = c->o->threads;
    dt_world *w = dt_world_create(c->use, &options, err);
    int found = w ? 0 : -1;
    dt_error refusal;
    if (w && dt_world_restore_snapshot(w, blob, size, &refusal)) {
        const char *what = refusal.message;
        if (strncmp(what, "snapshot: ", 10) == 0) what += 10;
        found = refusal.code == DT_ERR_INTERNAL ? dt_fail(err, refusal.code, "%s", refusal.message)
                                                : fail(v, "snapshot at step %" PRIu64 ": %s", step, what);
    }
    free(blob);
    if (found == 0 && w->step != step)
        found = fail(v, "snapshot at step %" PRIu64 " holds the state of step %" PRIu64, step, w->step);
    const dt_step_hash *row = found == 0 ? dt_step_hash_find(c->hashes, c->hash_count, step) : NULL;
    dt_state_hash h;
    if (row && dt_state_hash_compute(w, &h)) found = dt_fail(err, DT_ERR_INTERNAL, "verify: out of memory");
    else if (row) {
        char what[256], detail[128];
        bool damaged;
        dt_describe_hash_row(&h, row, &damaged, what, sizeof what, detail, sizeof detail);
        if (what[0])
            found = fail(v, "snapshot at step %" PRIu64 ": the restored state %s%s%s%s", step, what,
                         detail[0] ? " (" : "", detail, detail[0] ? ")" : "");
        c->snapshots_hashed++;
    }
    dt_world_destroy(w);
    return found;
}

static int check_snapshots(run_check *c, dt_verify_run *v, dt_error *err)
{
    dt_store *s = &c->trace->store;
    int found = check_types(s, &snapshots_table, c->info.id, v, err);
    if (found) return found;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT step, time, format FROM snapshots WHERE run = ?1 ORDER BY step",
                         err))
        return -1;
    const char *doing = "listing the snapshots";
    size_t capacity = 0;
    uint64_t every = c->info.snapshot_every;
    int row = dt_store_query(s, st, doing, err, "i", c->info.id);
    for (; row > 0 && !found; row = dt_store_next(s, st, doing, err)) {
        if (c->snapshot_count == capacity) {
            capacity = capacity ? 2 * capacity : 16;
            uint64_t *grown = realloc(c->snapshots, capacity * sizeof *grown);
            if (!grown) { row = dt_fail(err, DT_ERR_INTERNAL, "verify: out of memory"); break; }
            c->snapshots = grown;
        }
        uint64_t step = dt_store_u64(sqlite3_column_int64(st, 0));
        c->snapshots[c->snapshot_count++] = step;
        int64_t format = sqlite3_column_int64(st, 2);
        /* snapshots off the interval are a stopped run's last good state */
        if (step > c->last)
            found = fail(v, "snapshot at step %" PRIu64 " is after the run's last step %" PRIu64, step, c->last);
        else if (sqlite3_column_double(st, 1) != (double)step * c->info.time_step)
            found = fail(v, "snapshot at step %" PRIu64 ": time %.17g s, expected step x time_step = %.17g s",
                         step, sqlite3_column_double(st, 1), (double)step * c->info.time_step);
        else if (format != DT_SNAPSHOT_VERSION)
            found = fail(v, "snapshot at step %" PRIu64 ": format %" PRId64 ", this demtrace reads %u", step,
                         format, DT_SNAPSHOT_VERSION);
    }
    sqlite3_finalize(st);
    if (row < 0) return -1;
    if (found) return found;
    /* A failed run's final state is not snapshotted (nothing to resume). */
    bool final = c->ended && strncmp(c->info.status, "failed", 6) != 0;
    uint64_t missing = every ? first_missing(c->snapshots, c->snapshot_count, every, c->last, final)
                             : NOT_FOUND;
    if (missing != NOT_FOUND)
        return fail(v, "no snapshot at step %" PRIu64 ": a gap in the record (a snapshot every %" PRIu64
                    " steps from 0 to %" PRIu64 "%s)", missing, every, c->last,
                    final ? " and at the last step" : "");
    for (size_t k = 0; k < c->snapshot_count && !found; k++) found = check_snapshot(c, c->snapshots[k], v, err);
    return found;
}

/* Each snapshot interval re-executed against the recorded hashes, one
** after the other (each replay opens the trace itself). */
static int replay_intervals(run_check *c, const char *path, dt_verify_run *v, dt_error *err)
{
    for (size_t k = 0; k < c->snapshot_count; k++) {
        dt_replay_options ro = {.from_step = c->snapshots[k],
                                .to_step = k + 1 < c->snapshot_count ? c->snapshots[k + 1] : 0,
                                .threads = c->o->threads, .scene = c->o->scene};
        dt_replay_report report;
        dt_error e;
        if (dt_trace_replay_ex(path, c->info.id, &ro, &report, &e)) {
            if (e.code == DT_ERR_INTERNAL) return dt_fail(err, e.code, "%s", e.message);
            return fail(v, "replay: %s", run_message(e.message, path, c->info.id));
        }
        c->replayed_hashes += report.hashes_checked;
    }
    return 0;
}

static void verified(const run_check *c, dt_verify_run *v)
{
    const dt_trace_run_info *i = &c->info;
    char hashes[160], snapshots[200], replay[200];
    if (i->hash_stride)
        snprintf(hashes, sizeof hashes, "%zu steps rows (every %u step%s, 0 to %" PRIu64 ", no gap)",
                 c->hash_count, i->hash_stride, i->hash_stride == 1 ? "" : "s", c->last);
    else
        snprintf(hashes, sizeof hashes, "no steps rows (hashes were off)");
    snprintf(snapshots, sizeof snapshots, "%zu snapshot%s (every %" PRIu64 " steps) restored, %zu hashing "
             "to their step's recorded hash", c->snapshot_count, c->snapshot_count == 1 ? "" : "s",
             i->snapshot_every, c->snapshots_hashed);
    if (!c->o->replay)
        snprintf(replay, sizeof replay, "not replayed");
    else if (i->options.nondeterministic)
        snprintf(replay, sizeof replay, "not replayed: a non-deterministic run does not repeat its bits");
    else if (!c->hash_count)
        snprintf(replay, sizeof replay, "not replayed: no hashes to compare");
    else
        snprintf(replay, sizeof replay, "replayed from each of its snapshots: %" PRIu64 " hash checks agree",
                 c->replayed_hashes);
    v->outcome = DT_VERIFY_OK;
    snprintf(v->verdict, sizeof v->verdict, "verified: every row well-formed; %s; %s; %s", hashes, snapshots,
             replay);
}

static int verify_run(dt_trace *trace, const char *path, int64_t id, const dt_verify_options *o,
                      dt_verify_run *v, dt_error *err)
{
    dt_store *s = &trace->store;
    run_check c = {.trace = trace, .o = o};
    dt_scene_init(&c.scene);
    v->id = id;
    int found = check_types(s, &runs_table, id, v, err);
    if (found == 0 && dt_store_check_hash_version(s, err))
        found = err->code == DT_ERR_INTERNAL ? -1 : fail(v, "%s", err->message);
    if (found == 0 && dt_store_read_run(s, id, &c.info, err)) {
        /* what the reader refuses in a row whose types are right */
        found = err->code == DT_ERR_INTERNAL ? -1 : fail(v, "%s", run_message(err->message, path, id));
    }
    if (found == 0) found = check_run_values(s, &c.info, v, err);
    if (found == 0) found = last_step(s, &c.info, &c.last, &c.ended, v, err);
    if (found == 0) found = check_steps(&c, v, err);
    for (size_t k = 0; found == 0 && k < sizeof other_tables / sizeof other_tables[0]; k++)
        found = check_types(s, &other_tables[k], id, v, err);
    if (found == 0 && o->scene) {
        c.use = o->scene;
    } else if (found == 0 && !c.info.scene_text) {
        v->outcome = DT_VERIFY_UNCHECKED;
        snprintf(v->verdict, sizeof v->verdict, "NOT VERIFIED: the scene was built in code and its text "
                 "is not recorded; the snapshots cannot be checked without it");
        found = 1;
    } else if (found == 0) {
        if (dt_store_load_scene(s, &c.info, &c.scene, err) == 0) {
            c.own_scene = true;
            c.use = &c.scene;
        } else {
            found = fail(v, "%s", run_message(err->message, path, id));
        }
    }
    if (found == 0) found = check_snapshots(&c, v, err);
    if (found == 0 && o->replay && !c.info.options.nondeterministic && c.hash_count)
        found = replay_intervals(&c, path, v, err);
    if (found == 0) verified(&c, v);
    if (c.own_scene) dt_scene_free(&c.scene);
    dt_trace_run_info_free(&c.info);
    free(c.hashes);
    free(c.snapshots);
    return found < 0 ? -1 : 0;
}

int dt_trace_verify(const char *path, const dt_verify_options *o, dt_verify_report *out, dt_error *err)
{
    dt_verify_options defaults = {0};
    if (!o) o = &defaults;
    memset(out, 0, sizeof *out);
    dt_trace *trace = calloc(1, sizeof *trace);
    if (!trace) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", path);
    if (dt_store_open_unchecked(&trace->store, path, err)) {
        free(trace);
        return -1;
    }
    dt_error finding;
    int rc = 0;
    if (dt_store_check_integrity(&trace->store, true, &finding)) {
        if (finding.code != DT_ERR_TRACE) {
            *err = finding;
            rc = -1;
        }
        /* "FILE: checking the trace's integrity: Page 12: ..." */
        const char *what = strstr(finding.message, ": checking the trace's integrity: ");
        snprintf(out->integrity, sizeof out->integrity, "FAIL: SQLite's integrity check: %.500s",
                 what ? what + strlen(": checking the trace's integrity: ") : finding.message);
    } else {
        out->integrity_ok = true;
        snprintf(out->integrity, sizeof out->integrity, "SQLite's integrity check: ok");
    }
    int64_t *ids = NULL;
    int count = 0;
    if (rc == 0 && out->integrity_ok) {
        int64_t one;
        if (o->run) {
            rc = dt_store_resolve_run(&trace->store, o->run, &one, err);
            ids = &one;
            count = 1;
        } else {
            rc = dt_trace_list_runs(trace, &ids, &count, err);
            if (rc == 0 && count == 0) rc = dt_store_resolve_run(&trace->store, 0, &one, err);
        }
        if (rc == 0 && count && !(out->runs = calloc((size_t)count, sizeof *out->runs)))
            rc = dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", path);
        for (int k = 0; rc == 0 && k < count; k++) {
            rc = verify_run(trace, path, ids[k], o, &out->runs[k], err);
            out->run_count = k + 1;
        }
        if (!o->run) free(ids);
    }
    dt_trace_close(trace);
    if (rc) dt_verify_report_free(out);
    return rc;
}

void dt_verify_report_free(dt_verify_report *report)
{
    free(report->runs);
    report->runs = NULL;
    report->run_count = 0;
}
