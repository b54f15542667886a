/*
** Reading a trace: runs, their identity, hashes, snapshots, KPIs and events (the
** reader half of demtrace/trace.h, and the queries the writer, replay and
** resume share through trace_internal.h).
**
** Every reader function takes a checked, read-only trace (dt_trace_open),
** so none of them can change the file.
*/
#include "trace/trace_internal.h"

#include "trace/snapshot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

dt_trace *dt_trace_open(const char *path, dt_error *err)
{
    dt_trace *t = calloc(1, sizeof *t);
    if (!t) {
        dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", path);
        return NULL;
    }
    if (dt_store_open(&t->store, path, false, err)) {
        free(t);
        return NULL;
    }
    return t;
}

void dt_trace_close(dt_trace *trace)
{
    if (!trace) return;
    dt_store_close(&trace->store);
    free(trace);
}

const char *dt_trace_path(const dt_trace *trace) { return trace->store.path; }

const char *dt_hash_group_name(int group)
{
    static const char *const names[DT_HASH_GROUPS] = {
        "positions", "velocities", "rotations", "walls", "contacts"};
    return group >= 0 && group < DT_HASH_GROUPS ? names[group] : "unknown";
}

void dt_hash_group_list(unsigned groups, char *out, size_t size)
{
    out[0] = '\0';
    for (int g = 0; g < DT_HASH_GROUPS; g++) {
        if (!(groups & (1u << g))) continue;
        size_t used = strlen(out);
        snprintf(out + used, size - used, "%s%s", used ? ", " : "", dt_hash_group_name(g));
    }
    if (!out[0]) snprintf(out, size, "only the step header (counts)");
}

int dt_store_resolve_run(dt_store *s, int64_t run, int64_t *out, dt_error *err)
{
    int64_t row[4];  /* count, first and last id, whether `run` exists */
    if (dt_store_row_int64s(s, "SELECT count(*), min(id), max(id), sum(id = ?1) FROM runs", "listing the runs",
                            err, row, 4, "i", run) < 0)
        return -1;
    int64_t count = row[0], first = row[1], last = row[2], exists = row[3];
    if (count == 0) return dt_fail(err, DT_ERR_TRACE, "%s: the trace holds no runs", s->path);
    if (run == 0) {
        *out = last;
        return 0;
    }
    if (!exists)
        return dt_fail(err, DT_ERR_INPUT, "%s: no run %lld; the trace holds %lld run%s (ids %lld to "
                       "%lld)", s->path, (long long)run, (long long)count, count == 1 ? "" : "s",
                       (long long)first, (long long)last);
    *out = run;
    return 0;
}

/* Row decoders for dt_store_collect, one per list the reader returns. */
static int decode_run_id(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    (void)context;
    (void)err;
    *(int64_t *)item = sqlite3_column_int64(st, 0);
    return 0;
}

int dt_trace_list_runs(dt_trace *trace, int64_t **ids, int *count, dt_error *err)
{
    dt_store *s = &trace->store;
    sqlite3_stmt *st;
    *ids = NULL;
    *count = 0;
    if (dt_store_prepare(s, &st, "SELECT id FROM runs ORDER BY id", err)) return -1;
    int row = dt_store_query(s, st, "listing the runs", err, "");
    void *list;
    size_t n;
    if (dt_store_collect(s, st, row, "listing the runs", sizeof(int64_t), decode_run_id, NULL, NULL, &list, &n,
                         err))
        return -1;
    *ids = list;
    *count = (int)n;
    return 0;
}

int dt_trace_find_run_by_command(dt_trace *trace, const char *command_line, int64_t *run, dt_error *err)
{
    return dt_store_row_int64s(&trace->store, "SELECT id FROM runs WHERE command_line = ?1 ORDER BY id DESC LIMIT 1",
                               "finding a run by its command line", err, run, 1, "t", command_line);
}

static void copy_name(char *out, const char *in)
{
    snprintf(out, DT_NAME_MAX, "%s", in);
}

int dt_store_read_run(dt_store *s, int64_t run, dt_trace_run_info *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    if (dt_store_resolve_run(s, run, &run, err)) return -1;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st,
            "SELECT scene_name, case_name, scene_source, scene_text, seed, integrator, convention,"
            " threads, mode, time_step, duration, particle_count, wall_count, hash_stride,"
            " snapshot_every, build_version, build_compiler, build_type, build_flags, cpu_model,"
            " command_line, started_utc, ended_utc, status, resumed,"
            " (SELECT count(*) FROM steps WHERE run = ?1),"
            " (SELECT max(step) FROM steps WHERE run = ?1),"
            " (SELECT count(*) FROM snapshots WHERE run = ?1),"
            " (SELECT max(step) FROM snapshots WHERE run = ?1),"
            " coalesce((SELECT value FROM stats WHERE run = ?1 AND name = 'wall_milliseconds'), -1)"
            " FROM runs WHERE id = ?1", err))
        return -1;
    int row = dt_store_query(s, st, "reading the run's identity", err, "i", run);
    if (row > 0) {
        out->id = run;
        copy_name(out->scene_name, dt_store_text(st, 0));
        copy_name(out->case_name, dt_store_text(st, 1));
        out->scene_source = dt_store_strdup(st, 2);
        out->scene_text = dt_store_strdup(st, 3);
        out->seed = dt_store_u64(sqlite3_column_int64(st, 4));
        int integrator = dt_integrator_from_name(dt_store_text(st, 5));
        int convention = dt_convention_from_name(dt_store_text(st, 6));
        out->options.threads = sqlite3_column_int(st, 7);
        out->options.nondeterministic = strcmp(dt_store_text(st, 8), "nondet") == 0;
        out->time_step = sqlite3_column_double(st, 9);
        out->duration = sqlite3_column_double(st, 10);
        out->particle_count = sqlite3_column_int(st, 11);
        out->wall_count = sqlite3_column_int(st, 12);
        out->hash_stride = (uint32_t)sqlite3_column_int64(st, 13);
        out->snapshot_every = dt_store_u64(sqlite3_column_int64(st, 14));
        char **texts[] = {&out->build_version, &out->build_compiler, &out->build_type,
                          &out->build_flags, &out->cpu_model, &out->command_line,
                          &out->started_utc, &out->ended_utc, &out->status};
        for (int k = 0; k < 9; k++) *texts[k] = dt_store_strdup(st, 15 + k);
        out->resumed = sqlite3_column_int(st, 24);
        out->hash_rows = sqlite3_column_int64(st, 25);
        out->last_hash_step = dt_store_u64(sqlite3_column_int64(st, 26));
        out->snapshot_rows = sqlite3_column_int64(st, 27);
        out->last_snapshot_step = dt_store_u64(sqlite3_column_int64(st, 28));
        out->wall_milliseconds = sqlite3_column_int64(st, 29);
        if (integrator < 0 || convention < 0)
            row = dt_fail(err, DT_ERR_TRACE, "%s: run %lld: unknown integrator \"%s\" or convention "
                          "\"%s\"", s->path, (long long)run, dt_store_text(st, 5), dt_store_text(st, 6));
        out->integrator = (dt_integrator_kind)integrator;
        out->convention = (dt_convention)convention;
    }
    sqlite3_finalize(st);
    /* resolve_run counted the run, yet no row has its id: a damaged table
    ** (a runs.id that is not the rowid, so NULL) */
    if (row == 0)
        dt_fail(err, DT_ERR_TRACE, "%s: run %lld: no row of table runs has this id; the trace is damaged",
                s->path, (long long)run);
    if (row <= 0) {
        dt_trace_run_info_free(out);
        return -1;
    }
    return 0;
}

int dt_trace_run_info_read(dt_trace *trace, int64_t run, dt_trace_run_info *out, dt_error *err)
{
    return dt_store_read_run(&trace->store, run, out, err);
}

uint64_t dt_trace_run_last_step(const dt_trace_run_info *info)
{
    uint64_t last = info->hash_rows ? info->last_hash_step : 0;
    if (info->snapshot_rows && info->last_snapshot_step > last) last = info->last_snapshot_step;
    return last;
}

void dt_trace_run_info_free(dt_trace_run_info *info)
{
    char *texts[] = {info->scene_source, info->scene_text, info->build_version,
                     info->build_compiler, info->build_type, info->build_flags, info->cpu_model,
                     info->command_line, info->started_utc, info->ended_utc, info->status};
    for (size_t k = 0; k < sizeof texts / sizeof texts[0]; k++) free(texts[k]);
    memset(info, 0, sizeof *info);
}

static int decode_step_hash(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    (void)context;
    (void)err;
    dt_step_hash *h = item;
    h->step = dt_store_u64(sqlite3_column_int64(st, 0));
    h->time = sqlite3_column_double(st, 1);
    h->state = dt_store_u64(sqlite3_column_int64(st, 2));
    for (int g = 0; g < DT_HASH_GROUPS; g++) h->group[g] = dt_store_u64(sqlite3_column_int64(st, 3 + g));
    return 0;
}

const dt_step_hash *dt_step_hash_find(const dt_step_hash *rows, size_t count, uint64_t step)
{
    size_t lo = 0, hi = count;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (rows[mid].step < step) lo = mid + 1;
        else hi = mid;
    }
    return lo < count && rows[lo].step == step ? &rows[lo] : NULL;
}

int dt_trace_read_hashes(dt_trace *trace, int64_t run, uint64_t first, uint64_t last,
                         dt_step_hash **out, size_t *count, dt_error *err)
{
    dt_store *s = &trace->store;
    *out = NULL;
    *count = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT step, time, state_hash, positions_hash, velocities_hash,"
                         " rotations_hash, walls_hash, contacts_hash FROM steps"
                         " WHERE run = ?1 AND step BETWEEN ?2 AND ?3 ORDER BY step", err))
        return -1;
    const char *doing = "reading the step hashes";
    /* Steps are below 2^63 in any run, so their signed order is theirs. */
    if (last > (uint64_t)INT64_MAX) last = (uint64_t)INT64_MAX;
    int row = dt_store_query(s, st, doing, err, "iuu", run, first, last);
    void *list;
    if (dt_store_collect(s, st, row, doing, sizeof(dt_step_hash), decode_step_hash, NULL, NULL, &list, count,
                         err))
        return -1;
    *out = list;
    return 0;
}

int dt_store_find_snapshot(dt_store *s, int64_t run, uint64_t step, uint64_t *found, dt_error *err)
{
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT max(step) FROM snapshots WHERE run = ?1 AND step <= ?2",
                         err))
        return -1;
    if (step > (uint64_t)INT64_MAX) step = (uint64_t)INT64_MAX;
    int row = dt_store_query(s, st, "looking for a snapshot", err, "iu", run, step);
    int result = row < 0 ? -1 : 0;
    if (row > 0 && sqlite3_column_type(st, 0) != SQLITE_NULL) {
        *found = dt_store_u64(sqlite3_column_int64(st, 0));
        result = 1;
    }
    sqlite3_finalize(st);
    return result;
}

int dt_trace_find_snapshot(dt_trace *trace, int64_t run, uint64_t step, uint64_t *found,
                           dt_error *err)
{
    return dt_store_find_snapshot(&trace->store, run, step, found, err);
}

int dt_store_read_snapshot(dt_store *s, int64_t run, uint64_t step, void **blob, size_t *size,
                           uint64_t *raw_size, dt_error *err)
{
    *blob = NULL;
    *size = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT data, raw_size FROM snapshots WHERE run = ?1 AND step = ?2",
                         err))
        return -1;
    int row = dt_store_query(s, st, "reading a snapshot", err, "iu", run, step);
    if (row > 0) {
        size_t n = (size_t)sqlite3_column_bytes(st, 0);
        const void *data = sqlite3_column_blob(st, 0);
        *blob = malloc(n ? n : 1);
        if (!*blob) row = dt_fail(err, DT_ERR_INTERNAL, "out of memory for a snapshot of %zu bytes", n);
        else if (n) memcpy(*blob, data, n);
        *size = n;
        if (raw_size) *raw_size = dt_store_u64(sqlite3_column_int64(st, 1));
    } else if (row == 0) {
        row = dt_fail(err, DT_ERR_TRACE, "%s: run %lld has no snapshot at step %llu", s->path,
                      (long long)run, (unsigned long long)step);
    }
    sqlite3_finalize(st);
    return row < 0 ? -1 : 0;
}

int dt_trace_read_snapshot(dt_trace *trace, int64_t run, uint64_t step, void **blob,
                           size_t *size, uint64_t *raw_size, dt_error *err)
{
    return dt_store_read_snapshot(&trace->store, run, step, blob, size, raw_size, err);
}

int dt_store_restore(dt_store *s, int64_t run, uint64_t step, dt_world *world, dt_error *err)
{
    void *blob;
    size_t size;
    if (dt_store_read_snapshot(s, run, step, &blob, &size, NULL, err)) return -1;
    int rc = dt_world_restore_snapshot(world, blob, size, err);
    free(blob);
    if (rc) dt_error_prefix(err, "%s: run %lld, snapshot at step %llu: ", s->path, (long long)run,
                            (unsigned long long)step);
    return rc;
}

int dt_trace_restore(dt_trace *trace, int64_t run, uint64_t step, dt_world *world, dt_error *err)
{
    return dt_store_restore(&trace->store, run, step, world, err);
}

static int decode_name(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    (void)context;
    char *name = dt_store_strdup(st, 0);
    if (!name) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    *(char **)item = name;
    return 0;
}

static void free_name(void *item) { free(*(char **)item); }

int dt_trace_kpi_names(dt_trace *trace, int64_t run, char ***names, int *count, dt_error *err)
{
    dt_store *s = &trace->store;
    *names = NULL;
    *count = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT DISTINCT name FROM kpi_series WHERE run = ?1 ORDER BY name",
                         err))
        return -1;
    const char *doing = "listing the KPI series";
    int row = dt_store_query(s, st, doing, err, "i", run);
    void *list;
    size_t n;
    if (dt_store_collect(s, st, row, doing, sizeof(char *), decode_name, NULL, free_name, &list, &n, err))
        return -1;
    *names = list;
    *count = (int)n;
    return 0;
}

void dt_trace_free_names(char **names, int count)
{
    for (int k = 0; k < count; k++) free(names[k]);
    free(names);
}

/* NULL (how SQLite stores a NaN) reads back as NaN. */
static double column_value(sqlite3_stmt *st, int column)
{
    return sqlite3_column_type(st, column) == SQLITE_NULL ? NAN : sqlite3_column_double(st, column);
}

static int decode_kpi_sample(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    (void)context;
    (void)err;
    *(dt_kpi_sample *)item = (dt_kpi_sample){dt_store_u64(sqlite3_column_int64(st, 0)),
                                             sqlite3_column_double(st, 1), column_value(st, 2)};
    return 0;
}

int dt_trace_read_kpi_series(dt_trace *trace, int64_t run, const char *name,
                             dt_kpi_sample **out, size_t *count, dt_error *err)
{
    dt_store *s = &trace->store;
    *out = NULL;
    *count = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT step, time, value FROM kpi_series"
                         " WHERE run = ?1 AND name = ?2 ORDER BY step", err))
        return -1;
    const char *doing = "reading a KPI series";
    int row = dt_store_query(s, st, doing, err, "it", run, name);
    void *list;
    if (dt_store_collect(s, st, row, doing, sizeof(dt_kpi_sample), decode_kpi_sample, NULL, NULL, &list, count,
                         err))
        return -1;
    *out = list;
    return 0;
}

int dt_trace_read_kpi_final(dt_trace *trace, int64_t run, const char *name, double *value,
                            char **details, dt_error *err)
{
    dt_store *s = &trace->store;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT value, details FROM kpi_final WHERE run = ?1 AND name = ?2",
                         err))
        return -1;
    int row = dt_store_query(s, st, "reading a final KPI", err, "it", run, name);
    if (row > 0) {
        *value = column_value(st, 0);
        if (details) *details = dt_store_strdup(st, 1);
    }
    sqlite3_finalize(st);
    return row;
}

int dt_trace_read_event(dt_trace *trace, int64_t run, const char *kind, char **message, dt_error *err)
{
    dt_store *s = &trace->store;
    sqlite3_stmt *st;
    *message = NULL;
    if (dt_store_prepare(s, &st, "SELECT message FROM events WHERE run = ?1 AND kind = ?2 ORDER BY id LIMIT 1",
                         err))
        return -1;
    int row = dt_store_query(s, st, "reading an event", err, "it", run, kind);
    if (row > 0 && !(*message = strdup(dt_store_text(st, 0)))) row = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    sqlite3_finalize(st);
    return row;
}

int dt_trace_read_ranks(dt_trace *trace, int64_t run, int *ranks, dt_error *err)
{
    char *message;
    int found = dt_trace_read_event(trace, run, "parallel", &message, err);
    if (found > 0) found = sscanf(message, "%d MPI ranks", ranks) == 1 && *ranks > 0;
    free(message);
    return found;
}

int dt_store_load_scene(dt_store *s, const dt_trace_run_info *info, dt_scene *scene, dt_error *err)
{
    if (!info->scene_text)
        return dt_fail(err, DT_ERR_TRACE, "%s: run %lld: the scene was built in code and its text "
                       "is not recorded; expected a run of a scene file", s->path,
                       (long long)info->id);
    /* Named as the scene file it came from, so that relative file names in
    ** it (a positions file) resolve as they did. */
    const char *name = info->scene_source && info->scene_source[0] ? info->scene_source : s->path;
    if (dt_scene_load_text(info->scene_text, name, NULL, 0, NULL, scene, err))
        return dt_error_prefix(err, "%s: run %lld: the recorded scene: ", s->path, (long long)info->id);
    if (scene->particle_count != info->particle_count) {
        int loaded = scene->particle_count;
        dt_scene_free(scene);
        return dt_fail(err, DT_ERR_TRACE, "%s: run %lld: the recorded scene now has %d particles, the "
                       "run had %d (has a positions file it reads changed?)", s->path,
                       (long long)info->id, loaded, info->particle_count);
    }
    return 0;
}

int dt_trace_load_scene(dt_trace *trace, const dt_trace_run_info *info, dt_scene *scene,
                        dt_error *err)
{
    return dt_store_load_scene(&trace->store, info, scene, err);
}
