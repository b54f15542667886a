/*
** The dt_output that writes a trace (writer half of demtrace/trace.h).
**
** Transactions: rows accumulate in one open transaction, committed every
** commit_every steps or commit_seconds of wall time, and when the step after
** a snapshot begins. A snapshot's step has more rows than its hash and
** snapshot: the run loop samples its KPIs, and may measure final KPIs,
** after the step callback. Committing only once the next step arrives puts
** them in the snapshot's transaction, so that a durable snapshot has every
** row of its step and of the steps before it (a killed run resumes from
** there and never records its snapshot's step again). Steps, snapshots and
** KPI samples are keyed by (run, step) and written with INSERT OR REPLACE,
** so a resumed run that records its restored step again writes the same
** row.
**
** A writer holds the trace's lock (trace/lock.h) from before it opens the
** file until after it has closed it, so a second writer is refused before
** it can change anything.
**
** After the first SQLite failure the writer stops writing (the error is
** returned to the run loop, which ends the run); the transaction in flight is
** rolled back, so the file keeps its last committed state.
*/
#include "trace/trace_internal.h"

#include "common/clock.h"
#include "engine/world_impl.h"
#include "integrators/integrator.h"
#include "trace/canonical.h"
#include "trace/identity.h"
#include "trace/lock.h"
#include "trace/snapshot.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

enum statement {
    ST_STEP, ST_SNAPSHOT, ST_KPI, ST_EVENT, ST_STAT, ST_COUNT
};

static const char *const statement_sql[ST_COUNT] = {
    [ST_STEP] = "INSERT OR REPLACE INTO steps VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
    [ST_SNAPSHOT] = "INSERT OR REPLACE INTO snapshots VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
    [ST_KPI] = "INSERT OR REPLACE INTO kpi_series VALUES (?1, ?2, ?3, ?4, ?5)",
    [ST_EVENT] = "INSERT INTO events (run, step, time, kind, message) VALUES (?1, ?2, ?3, ?4, ?5)",
    [ST_STAT] = "INSERT OR REPLACE INTO stats VALUES (?1, ?2, ?3)",
};

struct dt_trace_output {
    dt_writer_lock lock;
    dt_store store;
    dt_trace_options options;
    sqlite3_stmt *st[ST_COUNT];
    int64_t run;                 /* 0 until begin, or the run being resumed */
    uint64_t snapshot_every;     /* steps, from the options at begin */
    uint64_t last_hash, last_snapshot;
    bool have_hash, have_snapshot;
    bool snapshot_uncommitted;   /* the last snapshot's transaction is open */
    bool failed;                 /* an SQLite write failed: stop writing */
    uint32_t steps_in_transaction;
    double transaction_started;  /* monotonic seconds */
    dt_snapshot_buffers snapshot;
    uint64_t snapshot_bytes;     /* compressed bytes written by this process */
    /* the run's wall time: what the processes before this one recorded,
    ** and when this one began writing it (monotonic seconds); not
    ** recorded for a run an older build began, whose earlier cost is
    ** unknown (a partial sum would pass for the whole) */
    bool records_wall;
    uint64_t earlier_wall_ms;
    double writing_since;
};

dt_trace_options dt_default_trace_options(void)
{
    return (dt_trace_options){
        .hashes = true, .hash_stride = 1, .snapshots = true, .snapshot_every = 1000,
        .snapshot_every_time = 0.0, .zstd_level = DT_SNAPSHOT_DEFAULT_LEVEL,
        .commit_every = 1000, .commit_seconds = 0.5,
    };
}

static dt_trace_output *prepared(dt_trace_output *t, dt_error *err)
{
    for (int k = 0; k < ST_COUNT; k++)
        if (dt_store_prepare(&t->store, &t->st[k], statement_sql[k], err)) {
            dt_trace_output_close(t);
            return NULL;
        }
    return t;
}

static dt_trace_output *new_output(const dt_trace_options *options, dt_error *err)
{
    dt_trace_output *t = calloc(1, sizeof *t);
    if (!t) {
        dt_fail(err, DT_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    t->options = options ? *options : dt_default_trace_options();
    if (t->options.hash_stride < 1) t->options.hash_stride = 1;
    if (t->options.snapshot_every < 1) t->options.snapshot_every = 1;
    if (t->options.commit_every < 1) t->options.commit_every = 1;
    t->snapshot_every = t->options.snapshot_every;  /* begin may refine it */
    t->lock.fd = -1;
    return t;
}

/* A writer of the trace at `path` holding its lock. */
static dt_trace_output *locked_output(const char *path, const dt_trace_options *options, dt_error *err)
{
    dt_trace_output *t = new_output(options, err);
    if (t && dt_writer_lock_take(&t->lock, path, err)) {
        free(t);
        return NULL;
    }
    return t;
}

dt_trace_output *dt_trace_output_open(const char *path, const dt_trace_options *options,
                                      bool overwrite, dt_error *err)
{
    dt_trace_output *t = locked_output(path, options, err);
    if (!t) return NULL;
    if (dt_store_create(&t->store, path, overwrite, err)) {
        dt_trace_output_close(t);
        return NULL;
    }
    return prepared(t, err);
}

dt_trace_output *dt_trace_output_open_study(const char *path, const dt_trace_options *options,
                                            dt_error *err)
{
    dt_trace_output *t = locked_output(path, options, err);
    if (!t) return NULL;
    /* a run added to a trace of another hash version would make the trace
    ** claim one version for hashes of two */
    if (dt_store_open(&t->store, path, true, err) || dt_store_check_hash_version(&t->store, err)) {
        dt_trace_output_close(t);
        return NULL;
    }
    return prepared(t, err);
}

int64_t dt_trace_output_run(const dt_trace_output *trace) { return trace->run; }

/* Every write failure passes here: the transaction in flight is dropped
** and the writer stops, so the file keeps what was last committed. */
static int stop_writing(dt_trace_output *t)
{
    t->failed = true;
    dt_store_rollback(&t->store);
    return -1;
}

static int ensure_transaction(dt_trace_output *t, dt_error *err)
{
    if (t->store.in_transaction) return 0;
    if (dt_store_begin(&t->store, err)) return -1;
    t->steps_in_transaction = 0;
    t->transaction_started = dt_monotonic_seconds();
    return 0;
}

/* Run one of the writer's statements inside the open transaction (the one
** place the writer binds and steps; types as dt_store_query). */
static int write_row(dt_trace_output *t, enum statement which, const char *doing, dt_error *err,
                     const char *types, ...)
{
    if (t->failed)
        return dt_fail(err, DT_ERR_IO, "%s: the trace stopped after a write error", t->store.path);
    if (ensure_transaction(t, err)) return stop_writing(t);
    va_list ap;
    va_start(ap, types);
    int row = dt_store_vquery(&t->store, t->st[which], doing, err, types, ap);
    va_end(ap);
    sqlite3_reset(t->st[which]);
    return row < 0 ? stop_writing(t) : 0;
}

/* Every commit carries the run's wall time so far, so that a run killed
** (by a session's end, an OOM killer) keeps what it cost up to its last
** durable step, and a resumed run's time is the sum of its processes'. */
static int commit(dt_trace_output *t, dt_error *err)
{
    if (t->run && t->records_wall) {
        uint64_t ms = t->earlier_wall_ms +
                      (uint64_t)llround(1e3 * (dt_monotonic_seconds() - t->writing_since));
        if (write_row(t, ST_STAT, "recording the run's wall time", err, "itu", t->run,
                      "wall_milliseconds", ms))
            return -1;
    }
    if (dt_store_commit(&t->store, err)) return stop_writing(t);
    return 0;
}

static const char *mode_name(const dt_run_options *o) { return o->nondeterministic ? "nondet" : "det"; }

static int begin(void *self, const dt_run_identity *id, const dt_world *world, dt_error *err)
{
    dt_trace_output *t = self;
    if (t->run) return 0;  /* resuming: the run's row exists */
    t->records_wall = true;
    t->writing_since = dt_monotonic_seconds();
    const dt_scene *scene = id->scene;
    dt_build_identity b;
    dt_build_identity_get(&b);
    char started[32];
    dt_utc_now(started, sizeof started);
    t->snapshot_every = t->options.snapshot_every;
    if (t->options.snapshot_every_time > 0) {
        double steps = round(t->options.snapshot_every_time / world->dt);
        t->snapshot_every = steps >= 1 ? (uint64_t)steps : 1;
    }
    if (ensure_transaction(t, err)) return stop_writing(t);
    sqlite3_stmt *st;
    if (dt_store_prepare(&t->store, &st,
            "INSERT INTO runs (scene_name, case_name, scene_source, scene_text, seed, integrator,"
            " convention, threads, mode, time_step, duration, particle_count, wall_count,"
            " hash_stride, snapshot_every, build_version, build_compiler, build_type, build_flags,"
            " cpu_model, command_line, started_utc, status) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7,"
            " ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, 'running')",
            err))
        return stop_writing(t);
    int rc = dt_store_query(&t->store, st, "recording the run", err, "ttttuttitddiiiuttttttt",
                            scene->name, scene->case_name, scene->source_path,
                            scene->canonical_text, scene->seed,
                            dt_integrator_name(scene->integrator),
                            dt_convention_name(scene->convention), (int64_t)world->options.threads,
                            mode_name(&world->options), scene->time_step, scene->duration,
                            (int64_t)world->particles.count, (int64_t)world->wall_count,
                            (int64_t)(t->options.hashes ? t->options.hash_stride : 0),
                            (uint64_t)(t->options.snapshots ? t->snapshot_every : 0), b.version,
                            b.compiler, b.build_type, b.flags, b.cpu_model,
                            id->command_line ? id->command_line : "", started);
    sqlite3_finalize(st);
    if (rc < 0) return stop_writing(t);
    t->run = sqlite3_last_insert_rowid(t->store.db);
    return 0;
}

static int write_hash(dt_trace_output *t, const dt_world *world, dt_error *err)
{
    dt_state_hash h;
    if (dt_state_hash_of_step(world, &h, err)) return -1;
    int rc = write_row(t, ST_STEP, "recording a step hash", err, "iuduuuuuu", t->run, h.step,
                       dt_world_time(world), h.state, h.group[0], h.group[1], h.group[2],
                       h.group[3], h.group[4]);
    if (rc) return -1;
    t->last_hash = world->step;
    t->have_hash = true;
    return 0;
}

static int write_snapshot(dt_trace_output *t, const dt_world *world, dt_error *err)
{
    if (dt_snapshot_take(world, t->options.zstd_level, &t->snapshot, err)) return -1;
    int rc = write_row(t, ST_SNAPSHOT, "recording a snapshot", err, "iudiib", t->run, world->step,
                       dt_world_time(world), (int64_t)DT_SNAPSHOT_VERSION,
                       (int64_t)t->snapshot.raw.size, (const void *)t->snapshot.packed.data,
                       t->snapshot.packed.size);
    if (rc) return -1;
    t->last_snapshot = world->step;
    t->have_snapshot = true;
    t->snapshot_bytes += t->snapshot.packed.size;
    return 0;
}

static int step(void *self, const dt_world *world, dt_error *err)
{
    dt_trace_output *t = self;
    if (t->failed) return dt_fail(err, DT_ERR_IO, "%s: the trace stopped after a write error",
                                  t->store.path);
    if (t->snapshot_uncommitted) {
        if (commit(t, err)) return -1;
        t->snapshot_uncommitted = false;
    }
    uint64_t n = world->step;
    if (t->options.hashes && n % t->options.hash_stride == 0 && write_hash(t, world, err)) return -1;
    if (t->options.snapshots && n % t->snapshot_every == 0) {
        if (write_snapshot(t, world, err)) return -1;
        t->snapshot_uncommitted = true;
        return 0;
    }
    if (++t->steps_in_transaction >= t->options.commit_every ||
        dt_monotonic_seconds() - t->transaction_started >= t->options.commit_seconds)
        return commit(t, err);
    return 0;
}

/* The step callback reads the state beyond its hash only for a snapshot. */
static bool reads_state(void *self, uint64_t step)
{
    const dt_trace_output *t = self;
    return t->options.snapshots && step % t->snapshot_every == 0;
}

static int kpi(void *self, const dt_world *world, const char *const *names, const double *values,
               int count, dt_error *err)
{
    dt_trace_output *t = self;
    /* a NaN is bound as SQL NULL (SQLite's rule), read back as NaN */
    for (int k = 0; k < count; k++)
        if (write_row(t, ST_KPI, "recording a KPI sample", err, "iudtd", t->run, world->step,
                      dt_world_time(world), names[k], values[k]))
            return -1;
    return 0;
}

static int event(void *self, const dt_world *world, const char *kind, const char *message,
                 dt_error *err)
{
    dt_trace_output *t = self;
    return write_row(t, ST_EVENT, "recording an event", err, "iudtt", t->run, world->step,
                     dt_world_time(world), kind, message);
}

static int end(void *self, const dt_world *world, const char *status, dt_error *err)
{
    dt_trace_output *t = self;
    if (t->failed) return dt_fail(err, DT_ERR_IO, "%s: the trace stopped after a write error",
                                  t->store.path);
    bool failed_run = strncmp(status, "failed", 6) == 0;
    /* The final state is always recorded; a failed run's final state is not
    ** worth resuming from, so it gets no snapshot. A failed MPI run may
    ** have stopped after a step whose state stayed on its ranks (and the
    ** ranks are now part-way through the next): its last hash is the last
    ** recorded. */
    if (t->options.hashes && (!t->have_hash || t->last_hash != world->step) &&
        (!failed_run || dt_state_hash_available(world)) && write_hash(t, world, err))
        return -1;
    if (t->options.snapshots && !failed_run &&
        (!t->have_snapshot || t->last_snapshot != world->step) && write_snapshot(t, world, err))
        return -1;
    const char *names[] = {"neighbour_builds", "normal_clamps", "coulomb_slides", "last_step",
                           "snapshot_bytes_written"};
    const uint64_t values[] = {world->stats.neighbour_builds, world->stats.normal_clamps,
                               world->stats.coulomb_slides, world->step, t->snapshot_bytes};
    for (int k = 0; k < 5; k++)
        if (write_row(t, ST_STAT, "recording the run's statistics", err, "itu", t->run, names[k],
                      values[k]))
            return -1;
    char ended[32];
    dt_utc_now(ended, sizeof ended);
    if (ensure_transaction(t, err) ||
        dt_store_run(&t->store, "UPDATE runs SET status = ?1, ended_utc = ?2 WHERE id = ?3",
                     "recording the run's end", err, "tti", status, ended, t->run))
        return stop_writing(t);
    return commit(t, err);
}

int dt_trace_output_kpi_final(dt_trace_output *t, const char *name, double value,
                              const char *details, dt_error *err)
{
    if (t->failed)
        return dt_fail(err, DT_ERR_IO, "%s: the trace stopped after a write error", t->store.path);
    if (!t->run)
        return dt_fail(err, DT_ERR_INTERNAL, "%s: a final KPI before the run began", t->store.path);
    if (ensure_transaction(t, err) ||
        dt_store_run(&t->store, "INSERT OR REPLACE INTO kpi_final VALUES (?1, ?2, ?3, ?4)",
                     "recording a final KPI", err, "itdt", t->run, name, value, details))
        return stop_writing(t);
    return 0;
}

dt_trace_output *dt_trace_output_reopen(const char *path, dt_writer_lock *lock, int64_t run,
                                        uint64_t snapshot_step, const char *const *remeasured,
                                        int remeasured_count, dt_error *err)
{
    dt_trace_output *t = new_output(NULL, err);
    if (!t) {
        dt_writer_lock_release(lock);
        return NULL;
    }
    t->lock = *lock;
    lock->fd = -1;
    if (dt_store_open(&t->store, path, true, err)) {
        dt_trace_output_close(t);
        return NULL;
    }
    dt_trace_run_info info;
    if (dt_store_read_run(&t->store, run, &info, err)) {
        dt_trace_output_close(t);
        return NULL;
    }
    t->run = info.id;
    t->options.hashes = info.hash_stride > 0;
    t->options.hash_stride = info.hash_stride > 0 ? info.hash_stride : 1;
    t->options.snapshots = info.snapshot_every > 0;
    t->snapshot_every = info.snapshot_every > 0 ? info.snapshot_every : 1;
    t->have_snapshot = true;
    t->last_snapshot = snapshot_step;
    /* the wall time of the processes before this one, which the stats'
    ** truncation below deletes with the counters; -1 for a run an older
    ** build began */
    t->records_wall = info.wall_milliseconds >= 0;
    t->earlier_wall_ms = t->records_wall ? (uint64_t)info.wall_milliseconds : 0;
    t->writing_since = dt_monotonic_seconds();
    dt_trace_run_info_free(&info);
    if (!prepared(t, err)) return NULL;
    static const struct { const char *sql, *types; } truncate[] = {
        {"DELETE FROM steps WHERE run = ?1 AND step > ?2", "iu"},
        {"DELETE FROM snapshots WHERE run = ?1 AND step > ?2", "iu"},
        {"DELETE FROM kpi_series WHERE run = ?1 AND step > ?2", "iu"},
        {"DELETE FROM events WHERE run = ?1 AND (step > ?2 OR ?2 = 0)", "iu"},
        {"DELETE FROM stats WHERE run = ?1", "i"},
        {"UPDATE runs SET status = 'running', ended_utc = NULL, resumed = resumed + 1 WHERE id = ?1", "i"},
    };
    const char *doing = "truncating the run after its last snapshot";
    int rc = ensure_transaction(t, err);
    for (size_t k = 0; rc == 0 && k < sizeof truncate / sizeof truncate[0]; k++)
        rc = dt_store_run(&t->store, truncate[k].sql, doing, err, truncate[k].types, t->run,
                          snapshot_step);
    /* kpi_final has no step: the names tell which the run loop measures
    ** again ("<kpi>.<when>") */
    for (int k = 0; rc == 0 && k < remeasured_count; k++)
        rc = dt_store_run(&t->store, "DELETE FROM kpi_final WHERE run = ?1 AND "
                          "substr(name, -length(?2) - 1) = '.' || ?2", doing, err, "it", t->run,
                          remeasured[k]);
    if (rc == 0) rc = commit(t, err);
    if (rc) {
        stop_writing(t);
        dt_trace_output_close(t);
        return NULL;
    }
    return t;
}

static int final_kpi(void *self, const dt_world *world, const char *name, double value, const char *details,
                     dt_error *err)
{
    (void)world;
    return dt_trace_output_kpi_final(self, name, value, details, err);
}

/* Out of schedule (the last good state before a validity stop). */
static int snapshot(void *self, const dt_world *world, dt_error *err)
{
    dt_trace_output *t = self;
    if (t->failed) return dt_fail(err, DT_ERR_IO, "%s: the trace stopped after a write error",
                                  t->store.path);
    if (t->have_snapshot && t->last_snapshot == world->step) return 0;
    /* a stopped run's last good state, whose step's rows were written long
    ** ago: durable at once */
    if (write_snapshot(t, world, err)) return -1;
    return commit(t, err);
}

dt_output dt_trace_output_make(dt_trace_output *trace)
{
    uint64_t stride = trace->options.hashes ? trace->options.hash_stride : 0;
    return (dt_output){.self = trace, .hash_stride = stride, .begin = begin, .step = step,
                       .reads_state = reads_state, .kpi = kpi, .final_kpi = final_kpi,
                       .event = event, .end = end,
                       .snapshot = trace->options.snapshots ? snapshot : NULL};
}

void dt_trace_output_close(dt_trace_output *t)
{
    if (!t) return;
    if (!t->failed && t->store.db) dt_store_commit(&t->store, NULL);
    for (int k = 0; k < ST_COUNT; k++) sqlite3_finalize(t->st[k]);
    /* Back to a rollback journal once the writer is done: a WAL database
    ** cannot be opened where its -shm file cannot be created (read-only
    ** media, golden traces in a read-only checkout), a DELETE-mode one can.
    ** If another connection holds the file the mode stays WAL, which is
    ** still a valid trace. */
    if (t->store.db && !t->failed)
        sqlite3_exec(t->store.db, "PRAGMA journal_mode=DELETE", NULL, NULL, NULL);
    dt_store_close(&t->store);
    dt_writer_lock_release(&t->lock);
    dt_snapshot_buffers_free(&t->snapshot);
    free(t);
}
