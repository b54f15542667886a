/*
** Kill tests: a child writes a trace through the run loop and is killed
** with SIGKILL at pseudo-random moments (one before it can have written a
** snapshot). Each time the trace must open and pass its integrity check;
** when it holds a snapshot, resuming it must end with every hash of the
** uninterrupted run. A draw-down is also killed at chosen steps, right
** after the trace has seen the step and before the step's KPIs: resumed,
** it must end with every KPI row of the uninterrupted run.
*/
#include "test_trace_util.h"

#include "common/clock.h"

#include <signal.h>
#include <sqlite3.h>
#include <stdbool.h>
#include <sys/wait.h>
#include <time.h>

#define BED_STEPS 4000

static void bed_scene(dt_scene *bed)
{
    falling_bed(bed, 300, DT_MODEL_EEPA, true, 33);
    bed->duration = BED_STEPS * bed->time_step;
}

static dt_trace_options kill_options(void)
{
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    o.commit_every = 37;  /* transactions end between snapshots, too */
    return o;
}

static void sleep_ms(double ms)
{
    struct timespec t = {(time_t)(ms / 1000), (long)(fmod(ms, 1000.0) * 1e6)};
    nanosleep(&t, NULL);
}

/* Start the run in a child, kill it after `ms` milliseconds; true when it
** was killed (not finished first). */
static int run_and_kill(const char *path, double ms)
{
    pid_t pid = fork();
    if (pid == 0) {
        dt_scene bed;
        bed_scene(&bed);
        dt_trace_options o = kill_options();
        dt_error err;
        _exit(record(path, &bed, &o, 0, &err) == 0 ? 0 : 1);
    }
    sleep_ms(ms);
    kill(pid, SIGKILL);
    int status;
    waitpid(pid, &status, 0);
    return WIFSIGNALED(status);
}

static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static void killed_runs_resume_to_the_same_hashes(void)
{
    dt_scene bed;
    bed_scene(&bed);
    char whole[1024], path[1024];
    tmp_path(whole, sizeof whole, "whole.db");
    dt_trace_options o = kill_options();
    dt_error err;
    double started = dt_monotonic_seconds();
    CHECK(record(whole, &bed, &o, 0, &err) == 0);
    double run_ms = 1e3 * (dt_monotonic_seconds() - started);
    dt_test_report("uninterrupted: %d steps in %.0f ms, trace %ld bytes", BED_STEPS, run_ms,
                   file_size(whole));
    dt_trace *t = dt_trace_open(whole, &err);
    dt_step_hash *reference;
    size_t n_reference;
    CHECK(dt_trace_read_hashes(t, 1, 0, UINT64_MAX, &reference, &n_reference, &err) == 0);
    dt_trace_close(t);
    CHECK(n_reference == BED_STEPS + 1);

    uint64_t rng = 20240611;
    int resumed = 0, without_snapshot = 0;
    /* Five kills at least; more (up to 16) until two landed after a snapshot
    ** and before the end: on a loaded machine the child's pace differs from
    ** the uninterrupted run's, and a kill can land before the first snapshot
    ** or after the last step. */
    for (int attempt = 0; attempt < 16 && (attempt < 5 || resumed < 2); attempt++) {
        /* the first moment is before the child can have written anything
        ** much; the others anywhere in the run */
        double ms = attempt == 0 ? 1.0 : run_ms * (0.05 + 0.65 * (double)(next_random(&rng) >> 11) * 0x1.0p-53);
        tmp_path(path, sizeof path, "killed.db");
        if (!run_and_kill(path, ms)) {
            dt_test_report("attempt %d: the run finished before the kill at %.0f ms", attempt, ms);
            continue;
        }
        if (access(path, F_OK) != 0) {
            dt_test_report("attempt %d: killed at %.1f ms before the trace existed", attempt, ms);
            without_snapshot++;
            continue;
        }
        t = dt_trace_open(path, &err);
        CHECK_MSG(t, "attempt %d (killed at %.1f ms): %s", attempt, ms, err.message);
        dt_trace_run_info info;
        int runs = 0;
        int64_t *ids;
        CHECK(dt_trace_list_runs(t, &ids, &runs, &err) == 0);
        free(ids);
        uint64_t hashes = 0, snapshots = 0;
        bool finished = false;
        if (runs == 1) {
            CHECK(dt_trace_run_info_read(t, 1, &info, &err) == 0);
            finished = strcmp(info.status, "completed") == 0;
            CHECK_MSG(finished || strcmp(info.status, "running") == 0, "status %s", info.status);
            hashes = (uint64_t)info.hash_rows;
            snapshots = (uint64_t)info.snapshot_rows;
            dt_trace_run_info_free(&info);
        }
        dt_trace_close(t);
        if (finished) {
            dt_test_report("attempt %d: the run had completed when killed at %.0f ms", attempt, ms);
            continue;
        }
        if (snapshots == 0) {
            uint64_t from;
            CHECK(dt_run_resume(path, 0, NULL, &from, &err) < 0);
            dt_test_report("attempt %d: killed at %.1f ms with %d runs and no snapshot: %s",
                           attempt, ms, runs, err.message);
            without_snapshot++;
            continue;
        }
        dt_resume_options ro = {.scene = &bed, .quiet = true};
        uint64_t from;
        CHECK_MSG(dt_run_resume(path, 0, &ro, &from, &err) == 0, "%s", err.message);
        t = dt_trace_open(path, &err);
        CHECK(t);
        dt_step_hash *got;
        size_t n;
        CHECK(dt_trace_read_hashes(t, 1, 0, UINT64_MAX, &got, &n, &err) == 0);
        CHECK(dt_trace_run_info_read(t, 1, &info, &err) == 0);
        CHECK_STR(info.status, "completed");
        dt_trace_run_info_free(&info);
        dt_trace_close(t);
        CHECK(n == n_reference);
        for (size_t k = 0; k < n; k++)
            CHECK_MSG(got[k].step == reference[k].step && got[k].state == reference[k].state,
                      "attempt %d: step %zu differs after resuming from %llu", attempt, k,
                      (unsigned long long)from);
        free(got);
        dt_test_report("attempt %d: killed at %.1f ms (%llu hashes, %llu snapshots committed); "
                       "resumed from step %llu, all %zu hashes equal", attempt, ms,
                       (unsigned long long)hashes, (unsigned long long)snapshots,
                       (unsigned long long)from, n);
        resumed++;
    }
    CHECK(resumed >= 2);
    free(reference);
    dt_scene_free(&bed);
}

/* A 60-pellet draw-down of 300 steps, settled (the before_opening KPIs) at
** step 150, KPIs sampled every 10 steps. */
static void small_drawdown(dt_scene *scene)
{
    char path[1024];
    const char *source = getenv("DEMTRACE_SOURCE");
    snprintf(path, sizeof path, "%s/scenes/D-drawdown-reduced.json", source ? source : ".");
    const dt_override set[] = {{"particles.generate.count", "60", NULL}, {"duration", "0.006", NULL},
                               {"drawdown.t_open", "0.003", NULL}, {"output.kpi_every", "10", NULL}};
    dt_error err;
    dt_scene_init(scene);
    CHECK_MSG(dt_scene_load(path, set, 4, NULL, scene, &err) == 0, "%s", err.message);
}

typedef struct killer {
    uint64_t step;
} killer;

/* After the trace output in the fan: the trace has seen the step, the run
** loop has not yet sampled its KPIs. */
static int kill_at(void *self, const dt_world *world, dt_error *err)
{
    (void)err;
    if (world->step == ((killer *)self)->step) kill(getpid(), SIGKILL);
    return 0;
}

static bool record_and_kill_at(const char *path, const dt_scene *scene, const dt_trace_options *o,
                               uint64_t step)
{
    pid_t pid = fork();
    if (pid == 0) {
        dt_error err;
        dt_trace_output *t = dt_trace_output_open(path, o, true, &err);
        if (!t) _exit(1);
        killer k = {step};
        dt_output trace_out = dt_trace_output_make(t), kill_out = {.self = &k, .step = kill_at};
        dt_output_fan fan = {.outputs = {&trace_out, &kill_out}, .count = 2};
        dt_output out = dt_output_fan_make(&fan);
        _exit(run_into(scene, NULL, &out, 0, &err) == 0 ? 0 : 1);
    }
    int status;
    waitpid(pid, &status, 0);
    return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

/* One number from `sql` over trace `a` with trace `b` attached as "b"; -1
** (the reason printed) when SQLite fails. */
static long count_of(const char *a, const char *b, const char *sql)
{
    sqlite3 *db;
    sqlite3_stmt *st = NULL;
    char attach[1200];
    snprintf(attach, sizeof attach, "ATTACH DATABASE '%s' AS b", b);
    long n = -1;
    if (sqlite3_open_v2(a, &db, SQLITE_OPEN_READONLY, NULL) == SQLITE_OK &&
        sqlite3_exec(db, attach, NULL, NULL, NULL) == SQLITE_OK &&
        sqlite3_prepare_v2(db, sql, -1, &st, NULL) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
        n = (long)sqlite3_column_int64(st, 0);
    else
        printf("  %s: %s\n", sql, sqlite3_errmsg(db));
    sqlite3_finalize(st);
    sqlite3_close(db);
    return n;
}

/* Rows of `table` (its `columns`) in one trace and not in the other, both
** ways. */
static long rows_differing(const char *a, const char *b, const char *table, const char *columns)
{
    char sql[2048];
    snprintf(sql, sizeof sql,
             "SELECT (SELECT count(*) FROM (SELECT %s FROM main.%s EXCEPT SELECT %s FROM b.%s))"
             " + (SELECT count(*) FROM (SELECT %s FROM b.%s EXCEPT SELECT %s FROM main.%s))",
             columns, table, columns, table, columns, table, columns, table);
    return count_of(a, b, sql);
}

static long wall_milliseconds(const char *path)
{
    return count_of(path, path, "SELECT coalesce((SELECT value FROM stats WHERE name = "
                                "'wall_milliseconds'), -1)");
}

/* Each kill's trace must also keep the run's wall time: every commit
** carries it (stats.wall_milliseconds), so a killed run keeps what it cost
** up to its last commit, and its resumption adds its own time to it. The
** killed trace is given an hour more before the resumption, as if its
** first process had run that long: a resumption that started from 0, or
** counted itself twice, misses the window. The last kill's trace loses
** its wall time instead, as a run an older build began has none: its
** resumption must not record its own share as if it were the whole. */
static void killed_drawdowns_resume_to_the_same_kpis(void)
{
    dt_scene scene;
    small_drawdown(&scene);
    char whole[1024], path[1024];
    tmp_path(whole, sizeof whole, "drawdown-whole.db");
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 50;
    dt_error err;
    double started = dt_monotonic_seconds();
    CHECK_MSG(record(whole, &scene, &o, 0, &err) == 0, "%s", err.message);
    double whole_ms = 1e3 * (dt_monotonic_seconds() - started);
    long recorded = wall_milliseconds(whole);
    CHECK_MSG(recorded >= 0 && recorded <= whole_ms + 1, "uninterrupted: %ld ms recorded in %.0f ms",
              recorded, whole_ms);
    CHECK(count_of(whole, whole, "SELECT count(*) FROM kpi_final WHERE name LIKE '%.before_opening'") == 4);
    /* 100: a snapshot and a KPI sample; 150: the same, and the settled
    ** step of the before_opening KPIs; 151: once the snapshot at 150 is
    ** durable (resumed from the settled step itself, which the run loop
    ** does not measure again); 230: after them, between snapshots, and
    ** again as an older build's trace */
    const uint64_t kill_steps[] = {100, 150, 151, 230, 230};
    for (int k = 0; k < 5; k++) {
        bool older_build = k == 4;
        tmp_path(path, sizeof path, "drawdown-killed.db");
        CHECK(record_and_kill_at(path, &scene, &o, kill_steps[k]));
        long killed = wall_milliseconds(path);
        CHECK_MSG(killed >= 0, "killed at step %llu: no wall time recorded", (unsigned long long)kill_steps[k]);
        sqlite3 *db;
        CHECK(sqlite3_open(path, &db) == SQLITE_OK);
        CHECK(sqlite3_exec(db, older_build ? "DELETE FROM stats WHERE name = 'wall_milliseconds'"
                                           : "UPDATE stats SET value = value + 3600000 WHERE name = "
                                             "'wall_milliseconds'",
                           NULL, NULL, NULL) == SQLITE_OK);
        sqlite3_close(db);
        uint64_t from;
        dt_resume_options ro = {.quiet = true};
        started = dt_monotonic_seconds();
        CHECK_MSG(dt_run_resume(path, 0, &ro, &from, &err) == 0, "%s", err.message);
        double resume_ms = 1e3 * (dt_monotonic_seconds() - started);
        long total = wall_milliseconds(path) - 3600000;
        if (older_build)
            CHECK_MSG(wall_milliseconds(path) == -1, "a run begun without a wall time recorded %ld ms",
                      wall_milliseconds(path));
        else
            CHECK_MSG(total >= killed && total <= killed + resume_ms + 1,
                      "killed at step %llu with %ld ms (+1 h), resumed in %.0f ms: %ld ms (+1 h) recorded",
                      (unsigned long long)kill_steps[k], killed, resume_ms, total);
        CHECK_MSG(rows_differing(whole, path, "kpi_series", "run, step, time, name, value") == 0,
                  "killed at step %llu, resumed from %llu: the KPI series differ",
                  (unsigned long long)kill_steps[k], (unsigned long long)from);
        CHECK_MSG(rows_differing(whole, path, "kpi_final", "run, name, value, details") == 0,
                  "killed at step %llu, resumed from %llu: the final KPIs differ",
                  (unsigned long long)kill_steps[k], (unsigned long long)from);
        CHECK(rows_differing(whole, path, "steps", "run, step, state_hash") == 0);
        long series = count_of(path, path, "SELECT count(*) FROM kpi_series");
        long finals = count_of(path, path, "SELECT count(*) FROM kpi_final");
        long hashes = count_of(path, path, "SELECT count(*) FROM steps");
        CHECK(series == 3 * 31 && finals == 5 && hashes == 301);
        if (older_build)
            dt_test_report("killed at step %llu without a wall time (an older build's trace), resumed from "
                           "step %llu: %ld KPI samples, %ld final KPIs, %ld hashes; no wall time recorded",
                           (unsigned long long)kill_steps[k], (unsigned long long)from, series, finals, hashes);
        else
            dt_test_report("killed at step %llu, resumed from the snapshot at step %llu: %ld KPI samples, "
                           "%ld final KPIs and %ld hashes as uninterrupted; wall time %ld ms killed + %ld "
                           "resumed", (unsigned long long)kill_steps[k], (unsigned long long)from, series,
                           finals, hashes, killed, total - killed);
    }
    dt_scene_free(&scene);
}

DT_TESTS(DT_TEST(killed_runs_resume_to_the_same_hashes), DT_TEST(killed_drawdowns_resume_to_the_same_kpis))
