/*
** The trace store: a run written through the run loop reads back exactly
** (identity, every hash, snapshots that restore, KPI series, final KPIs,
** statistics); strides and time-based snapshot intervals; several runs in
** one study; and every way of refusing a file: missing, not SQLite, not a
** trace, another schema version, corrupt, truncated, already existing,
** a file-size limit, a full disk and a read-only file system, each with its
** exact message and (where a file existed) the file unchanged. The run's
** other file, the CSV, fails the same way: named as given, no temporary
** left.
*/
#include "test_trace_util.h"
#include "trace/snapshot.h"
#include "trace/store.h"

#include <dirent.h>
#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "trace/identity.h"

static void writes_a_run_and_reads_it_back(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "run.db");
    dt_scene scene;
    scene_b(&scene, DT_INTEGRATOR_VELOCITY_VERLET);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    dt_error err = {0};
    dt_trace_output *t = dt_trace_output_open(path, &o, false, &err);
    CHECK_MSG(t, "%s", err.message);
    dt_output out = dt_trace_output_make(t);
    CHECK_MSG(run_into(&scene, NULL, &out, 650, &err) == 0, "%s", err.message);
    CHECK(dt_trace_output_kpi_final(t, "contact.duration", 0.0123, "{\"unit\": \"s\"}", &err) == 0);
    CHECK(dt_trace_output_run(t) == 1);
    dt_trace_output_close(t);

    dt_state_hash *expected = calloc(651, sizeof *expected);
    CHECK(plain_hashes(&scene, 650, expected) == 0);

    dt_trace *trace = dt_trace_open(path, &err);
    CHECK_MSG(trace, "%s", err.message);
    int64_t *ids;
    int count;
    CHECK(dt_trace_list_runs(trace, &ids, &count, &err) == 0 && count == 1 && ids[0] == 1);
    free(ids);
    dt_trace_run_info info;
    CHECK_MSG(dt_trace_run_info_read(trace, 0, &info, &err) == 0, "%s", err.message);
    CHECK_STR(info.scene_name, "collision");
    CHECK_STR(info.status, "completed");
    dt_build_identity build;
    dt_build_identity_get(&build);
    CHECK_STR(info.build_version, build.version);
    CHECK_STR(info.build_flags, build.flags);
    CHECK_STR(info.cpu_model, build.cpu_model);
    CHECK_STR(info.command_line, "test");
    CHECK(info.scene_text == NULL);  /* built in code */
    CHECK(info.integrator == DT_INTEGRATOR_VELOCITY_VERLET && info.convention == DT_CONVENTION_EDEM);
    CHECK(info.options.threads == 1 && !info.options.nondeterministic);
    CHECK(info.time_step == 5e-5 && info.particle_count == 2 && info.wall_count == 0);
    CHECK(info.hash_stride == 1 && info.snapshot_every == 100);
    /* 0, 100, ..., 600 and the final step 650 */
    CHECK(info.hash_rows == 651 && info.last_hash_step == 650);
    CHECK(info.snapshot_rows == 8 && info.last_snapshot_step == 650);
    CHECK(info.ended_utc != NULL && strlen(info.started_utc) == 20);
    dt_trace_run_info_free(&info);

    dt_step_hash *hashes;
    size_t n;
    CHECK(dt_trace_read_hashes(trace, 1, 0, UINT64_MAX, &hashes, &n, &err) == 0 && n == 651);
    for (size_t k = 0; k < n; k++) {
        CHECK(hashes[k].step == k && hashes[k].state == expected[k].state);
        CHECK(hashes[k].time == (double)k * 5e-5);
        for (int g = 0; g < DT_HASH_GROUPS; g++) CHECK(hashes[k].group[g] == expected[k].group[g]);
    }
    int above_2_63 = 0;
    for (size_t k = 0; k < n; k++) above_2_63 += hashes[k].state >> 63 != 0;
    CHECK(above_2_63 > 0);  /* the signed reinterpretation was exercised */
    free(hashes);
    CHECK(dt_trace_read_hashes(trace, 1, 240, 260, &hashes, &n, &err) == 0 && n == 21);
    CHECK(hashes[0].step == 240);
    free(hashes);

    uint64_t found;
    CHECK(dt_trace_find_snapshot(trace, 1, 250, &found, &err) == 1 && found == 200);
    CHECK(dt_trace_find_snapshot(trace, 1, 10000, &found, &err) == 1 && found == 650);
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(dt_trace_restore(trace, 1, 200, w, &err) == 0, "%s", err.message);
    dt_state_hash h;
    dt_state_hash_compute(w, &h);
    CHECK(h.state == expected[200].state);
    dt_world_destroy(w);
    void *blob;
    size_t size;
    uint64_t raw;
    CHECK(dt_trace_read_snapshot(trace, 1, 300, &blob, &size, &raw, &err) == 0);
    dt_test_report("scene B snapshot at step 300: %zu bytes compressed, %llu raw", size,
                   (unsigned long long)raw);
    free(blob);
    CHECK(dt_trace_read_snapshot(trace, 1, 301, &blob, &size, &raw, &err) < 0);
    char message[1200];
    snprintf(message, sizeof message, "%s: run 1 has no snapshot at step 301", path);
    CHECK_STR(err.message, message);

    char **names;
    CHECK(dt_trace_kpi_names(trace, 1, &names, &count, &err) == 0 && count == 2);
    CHECK_STR(names[0], "contact.overlap_ratio");
    dt_kpi_sample *samples;
    CHECK(dt_trace_read_kpi_series(trace, 1, names[1], &samples, &n, &err) == 0);
    CHECK(n == 66 && samples[65].step == 650);
    double peak = 0;
    for (size_t k = 0; k < n; k++) peak = fabs(samples[k].value) > peak ? fabs(samples[k].value) : peak;
    CHECK(peak > 0);
    free(samples);
    dt_trace_free_names(names, count);
    double value;
    char *details;
    CHECK(dt_trace_read_kpi_final(trace, 1, "contact.duration", &value, &details, &err) == 1);
    CHECK(value == 0.0123);
    CHECK_STR(details, "{\"unit\": \"s\"}");
    free(details);
    CHECK(dt_trace_read_kpi_final(trace, 1, "nothing", &value, NULL, &err) == 0);
    CHECK(dt_trace_run_info_read(trace, 5, &info, &err) < 0);
    snprintf(message, sizeof message, "%s: no run 5; the trace holds 1 run (ids 1 to 1)", path);
    CHECK_STR(err.message, message);
    dt_trace_close(trace);
    dt_test_report("trace of 650 steps, 8 snapshots: %ld bytes", file_size(path));
    free(expected);
    dt_scene_free(&scene);
}

static void strides_and_time_intervals(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "stride.db");
    dt_scene scene;
    scene_b(&scene, DT_INTEGRATOR_SYMPLECTIC_EULER);
    dt_trace_options o = dt_default_trace_options();
    o.hash_stride = 7;
    o.snapshot_every_time = 0.0123;  /* 246 steps */
    dt_error err;
    CHECK_MSG(record(path, &scene, &o, 500, &err) == 0, "%s", err.message);
    dt_trace *trace = dt_trace_open(path, &err);
    CHECK(trace);
    dt_trace_run_info info;
    CHECK(dt_trace_run_info_read(trace, 1, &info, &err) == 0);
    CHECK(info.hash_stride == 7 && info.snapshot_every == 246);
    CHECK(info.hash_rows == 500 / 7 + 1 + 1 && info.last_hash_step == 500);
    CHECK(info.snapshot_rows == 4);  /* 0, 246, 492, 500 */
    dt_trace_run_info_free(&info);
    dt_step_hash *hashes;
    size_t n;
    CHECK(dt_trace_read_hashes(trace, 1, 0, 20, &hashes, &n, &err) == 0 && n == 3);
    CHECK(hashes[1].step == 7 && hashes[2].step == 14);
    free(hashes);
    dt_trace_close(trace);

    /* hashes and snapshots off: the run is still recorded */
    o.hashes = false;
    o.snapshots = false;
    CHECK(record(path, &scene, &o, 50, &err) == 0);
    trace = dt_trace_open(path, &err);
    CHECK(dt_trace_run_info_read(trace, 1, &info, &err) == 0);
    CHECK(info.hash_rows == 0 && info.snapshot_rows == 0 && info.snapshot_every == 0);
    CHECK(info.hash_stride == 0);
    dt_trace_run_info_free(&info);
    dt_trace_close(trace);
    dt_scene_free(&scene);
}

static void a_study_holds_several_runs(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "study.db");
    dt_scene scene;
    dt_error err;
    dt_trace_options o = dt_default_trace_options();
    for (int i = 0; i < DT_INTEGRATOR_COUNT; i++) {
        scene_b(&scene, (dt_integrator_kind)i);
        dt_trace_output *t = i == 0 ? dt_trace_output_open(path, &o, false, &err)
                                    : dt_trace_output_open_study(path, &o, &err);
        CHECK_MSG(t, "%s", err.message);
        dt_output out = dt_trace_output_make(t);
        CHECK(run_into(&scene, NULL, &out, 100, &err) == 0);
        CHECK(dt_trace_output_run(t) == i + 1);
        dt_trace_output_close(t);
        dt_scene_free(&scene);
    }
    dt_trace *trace = dt_trace_open(path, &err);
    int64_t *ids;
    int count;
    CHECK(dt_trace_list_runs(trace, &ids, &count, &err) == 0 && count == 3 && ids[2] == 3);
    free(ids);
    /* a study finds its runs by their command line: the last one so named */
    int64_t found = -1;
    CHECK(dt_trace_find_run_by_command(trace, "test", &found, &err) == 1 && found == 3);
    CHECK(dt_trace_find_run_by_command(trace, "tes", &found, &err) == 0 && found == 0);
    dt_trace_run_info info;
    CHECK(dt_trace_run_info_read(trace, 0, &info, &err) == 0 && info.id == 3);
    CHECK(info.integrator == DT_INTEGRATOR_VELOCITY_VERLET && info.hash_rows == 101);
    dt_trace_run_info_free(&info);
    dt_trace_close(trace);
}

/* ---- refusals ----------------------------------------------------------- */

/* A small finished trace at `path` (for the tests that spoil it). */
static int small_trace(const char *path, int steps)
{
    dt_scene scene;
    scene_b(&scene, DT_INTEGRATOR_VELOCITY_VERLET);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 50;
    dt_error err;
    int rc = record(path, &scene, &o, (uint64_t)steps, &err);
    if (rc) printf("  %s\n", err.message);
    dt_scene_free(&scene);
    return rc;
}

/* dt_trace_open(path) must fail with `expected` (%s: the path) and leave
** the file's bytes as they were. */
static int refuses(const char *path, const char *expected_format, dt_error_code code)
{
    long before_size, after_size;
    uint64_t before = file_digest(path, &before_size);
    dt_error err = {0};
    dt_trace *trace = dt_trace_open(path, &err);
    uint64_t after = file_digest(path, &after_size);
    char expected[1200];
    snprintf(expected, sizeof expected, expected_format, path);
    if (trace) { printf("  opened, expected \"%s\"\n", expected); dt_trace_close(trace); return -1; }
    if (strcmp(err.message, expected) != 0) {
        printf("  got      \"%s\"\n  expected \"%s\"\n", err.message, expected);
        return -1;
    }
    if (err.code != code) { printf("  code %d, expected %d\n", err.code, code); return -1; }
    if (before != after || before_size != after_size) { printf("  the file changed\n"); return -1; }
    return 0;
}

static void write_bytes(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (f) { fputs(text, f); fclose(f); }
}

static void exec_sql(const char *path, const char *sql)
{
    sqlite3 *db;
    sqlite3_open(path, &db);
    sqlite3_exec(db, sql, NULL, NULL, NULL);
    sqlite3_close(db);
}

static void refuses_what_is_not_a_trace(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "missing.db");
    CHECK(refuses(path, "%s: cannot open the trace: No such file or directory", DT_ERR_IO) == 0);
    tmp_path(path, sizeof path, "scene.json");
    write_bytes(path, "{\"name\": \"not a database\", \"padding\": \"................................"
                      "..............................................................\"}\n");
    CHECK(refuses(path, "%s: opening the trace: file is not a database", DT_ERR_TRACE) == 0);
    tmp_path(path, sizeof path, "other.db");
    exec_sql(path, "CREATE TABLE t (x); INSERT INTO t VALUES (1);");
    CHECK(refuses(path, "%s: not a demtrace trace (an SQLite database without a schema version); "
                        "expected a trace written by demtrace 0.1", DT_ERR_TRACE) == 0);
    tmp_path(path, sizeof path, "future.db");
    CHECK(small_trace(path, 60) == 0);
    exec_sql(path, "PRAGMA user_version = 7; UPDATE meta SET value = '7' WHERE key = 'schema_version';");
    CHECK(refuses(path, "%s: schema version 7, this demtrace reads version 1; expected a trace "
                        "written by demtrace 0.1", DT_ERR_TRACE) == 0);
    dt_error err;
    CHECK(dt_trace_output_open_study(path, NULL, &err) == NULL);
    tmp_path(path, sizeof path, "meta.db");
    CHECK(small_trace(path, 60) == 0);
    exec_sql(path, "UPDATE meta SET value = '2' WHERE key = 'schema_version';");
    CHECK(refuses(path, "%s: the schema version in meta (2) disagrees with PRAGMA user_version (1); "
                        "the trace is damaged", DT_ERR_TRACE) == 0);
}

/* Overwrite `length` bytes at `offset` with a pattern. */
static void spoil(const char *path, long offset, long length)
{
    FILE *f = fopen(path, "r+b");
    if (!f) return;
    fseek(f, offset, SEEK_SET);
    for (long k = 0; k < length; k++) fputc(0xA5 ^ (int)(k & 0x3f), f);
    fclose(f);
}

static void refuses_corrupt_and_truncated_traces(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "corrupt.db");
    CHECK(small_trace(path, 400) == 0);
    long size = file_size(path);
    dt_test_report("trace of 400 steps: %ld bytes (%ld pages of 4096)", size, size / 4096);
    /* a whole page in the middle: b-tree pages and overflow chains are what
    ** quick_check verifies; bytes inside a blob are the snapshot's checksum's */
    long page = size / 4096 / 2;  /* 0-based; SQLite counts pages from 1 */
    spoil(path, page * 4096, 4096);
    char expected[1200];
    snprintf(expected, sizeof expected, "%%s: checking the trace's integrity: Page %ld: "
             "btreeInitPage() returns error code 11", page + 1);
    CHECK(refuses(path, expected, DT_ERR_TRACE) == 0);

    tmp_path(path, sizeof path, "truncated.db");
    CHECK(small_trace(path, 400) == 0);
    CHECK(truncate(path, size / 2) == 0);
    CHECK(refuses(path, "%s: opening the trace: database disk image is malformed", DT_ERR_TRACE) == 0);
}

static void refuses_to_overwrite_without_force(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "exists.db");
    CHECK(small_trace(path, 60) == 0);
    long size;
    uint64_t before = file_digest(path, &size);
    dt_error err;
    CHECK(dt_trace_output_open(path, NULL, false, &err) == NULL);
    char expected[1200];
    snprintf(expected, sizeof expected, "%s: already exists; refusing to overwrite it without --force",
             path);
    CHECK_STR(err.message, expected);
    CHECK(file_digest(path, &size) == before);
    dt_trace_output *t = dt_trace_output_open(path, NULL, true, &err);
    CHECK(t);
    dt_trace_output_close(t);
    dt_trace *trace = dt_trace_open(path, &err);
    int64_t *ids;
    int count;
    CHECK(dt_trace_list_runs(trace, &ids, &count, &err) == 0 && count == 0);
    free(ids);
    dt_trace_close(trace);
}

/* ---- a trace or CSV that cannot be written where the user asked ------- */

/* Does `dir` hold a file whose name starts with `prefix`? */
static bool holds_file_starting(const char *dir, const char *prefix)
{
    DIR *d = opendir(dir);
    if (!d) return false;
    bool found = false;
    for (struct dirent *e; (e = readdir(d));)
        found |= strncmp(e->d_name, prefix, strlen(prefix)) == 0;
    closedir(d);
    return found;
}

static void a_missing_folder_is_named_as_given(void)
{
    char dir[1024], path[1200], expected[2600];
    snprintf(dir, sizeof dir, "%s/no-such-folder", tmp_dir());
    snprintf(path, sizeof path, "%s/a.db", dir);
    dt_error err;
    CHECK(dt_trace_output_open(path, NULL, true, &err) == NULL);
    snprintf(expected, sizeof expected, "%s: cannot write the trace: the folder %s does not exist", path, dir);
    CHECK_STR(err.message, expected);
    CHECK(err.code == DT_ERR_IO);
    /* a file where a folder should be */
    snprintf(dir, sizeof dir, "%s/plain-file", tmp_dir());
    FILE *f = fopen(dir, "w");
    CHECK(f && fclose(f) == 0);
    snprintf(path, sizeof path, "%s/a.db", dir);
    CHECK(dt_trace_output_open(path, NULL, true, &err) == NULL);
    snprintf(expected, sizeof expected, "%s: cannot write the trace: %s is not a folder", path, dir);
    CHECK_STR(err.message, expected);
    snprintf(path, sizeof path, "%s/a.csv", dir);
    CHECK(dt_csv_output_open(path, &err) == NULL);
    snprintf(expected, sizeof expected, "%s: cannot write the CSV: %s is not a folder", path, dir);
    CHECK_STR(err.message, expected);
}

/* The CSV is renamed into place after the whole run; when that fails (here
** a folder took its name meanwhile) the error names the CSV and its
** temporary is gone. */
static void a_csv_that_cannot_be_moved_into_place_leaves_nothing(void)
{
    char path[1024], expected[1200];
    snprintf(path, sizeof path, "%s/late.csv", tmp_dir());
    dt_error err;
    dt_csv_output *csv = dt_csv_output_open(path, &err);
    CHECK_MSG(csv, "%s", err.message);
    dt_output out = dt_csv_output_make(csv);
    CHECK(mkdir(path, 0755) == 0);
    int rc = out.end(out.self, NULL, "completed", &err);
    dt_csv_output_close(csv);
    rmdir(path);
    CHECK(rc < 0);
    snprintf(expected, sizeof expected, "%s: cannot write the CSV: it is a folder", path);
    CHECK_STR(err.message, expected);
    CHECK(!holds_file_starting(tmp_dir(), "late.csv."));
}

/* ---- write failures, in a child process --------------------------------- */

typedef int (*child_work)(const char *path, dt_error *err);

/* Run `work` in a child (after `setup` there) and bring back its message. */
static int in_child(const char *path, int (*setup)(const char *path), child_work work,
                    char *message, size_t size)
{
    int fds[2];
    if (pipe(fds)) return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        dt_error err = {0};
        int rc = setup ? setup(path) : 0;
        if (rc) snprintf(err.message, sizeof err.message, "setup failed: %s", strerror(errno));
        else rc = work(path, &err);
        if (write(fds[1], err.message, strlen(err.message))) {}
        _exit(rc == 0 ? 0 : (rc == -2 ? 3 : 1));
    }
    close(fds[1]);
    ssize_t n = read(fds[0], message, size - 1);
    message[n > 0 ? n : 0] = '\0';
    close(fds[0]);
    int status;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

static long fsize_limit;

static int limit_file_size(const char *path)
{
    (void)path;
    signal(SIGXFSZ, SIG_IGN);  /* write() then fails with EFBIG instead of killing */
    struct rlimit r = {(rlim_t)fsize_limit, (rlim_t)fsize_limit};
    return setrlimit(RLIMIT_FSIZE, &r);
}

/* A 300-particle bed appended to the study at `path`: its snapshots need
** far more room than the limit leaves. */
static int append_bed(const char *path, dt_error *err)
{
    dt_scene bed;
    falling_bed(&bed, 300, DT_MODEL_HERTZ_MINDLIN, false, 5);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 10;
    dt_trace_output *t = dt_trace_output_open_study(path, &o, err);
    if (!t) return -1;
    dt_output out = dt_trace_output_make(t);
    int rc = run_into(&bed, NULL, &out, 400, err);
    dt_trace_output_close(t);
    dt_scene_free(&bed);
    return rc;
}

static int create_fresh(const char *path, dt_error *err)
{
    dt_trace_output *t = dt_trace_output_open(path, NULL, true, err);
    if (!t) return -1;
    dt_trace_output_close(t);
    return 0;
}

/* The first run's hashes, to show they survive a failed second run. */
static int first_run_hashes(const char *path, dt_step_hash **hashes, size_t *n)
{
    dt_error err;
    dt_trace *t = dt_trace_open(path, &err);
    if (!t) { printf("  %s\n", err.message); return -1; }
    int rc = dt_trace_read_hashes(t, 1, 0, UINT64_MAX, hashes, n, &err);
    dt_trace_close(t);
    return rc;
}

static int same_hashes(const dt_step_hash *a, size_t na, const dt_step_hash *b, size_t nb)
{
    if (na != nb) return 0;
    for (size_t k = 0; k < na; k++)
        if (a[k].step != b[k].step || a[k].state != b[k].state) return 0;
    return 1;
}

static void file_size_limit_fails_cleanly(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "limited.db");
    CHECK(small_trace(path, 200) == 0);
    dt_step_hash *before, *after;
    size_t nb, na;
    CHECK(first_run_hashes(path, &before, &nb) == 0);
    fsize_limit = file_size(path) + 64 * 1024;
    char message[1100];
    int status = in_child(path, limit_file_size, append_bed, message, sizeof message);
    dt_test_report("file-size limit %ld bytes: %s", fsize_limit, message);
    CHECK(status == 1);
    char expected[1200];
    /* the snapshot rows reach the file at the commit after each snapshot */
    snprintf(expected, sizeof expected, "%s: committing: disk I/O error", path);
    CHECK_STR(message, expected);
    /* the trace is intact, its first run as it was */
    CHECK(first_run_hashes(path, &after, &na) == 0);
    CHECK(same_hashes(before, nb, after, na));
    free(after);

    /* creating a trace under a limit too small for its schema */
    tmp_path(path, sizeof path, "tiny.db");
    fsize_limit = 2048;
    status = in_child(path, limit_file_size, create_fresh, message, sizeof message);
    dt_test_report("file-size limit %ld bytes, new trace: %s", fsize_limit, message);
    CHECK(status == 1);
    snprintf(expected, sizeof expected, "%s: committing: disk I/O error", path);
    CHECK_STR(message, expected);
    CHECK(access(path, F_OK) != 0);  /* no half-created trace left behind */
    free(before);
}

/* A private mount namespace with a small tmpfs on the test folder's
** "mnt" (unmounted with the child); -1 where mounting is not allowed. */
static char mount_dir[1024];
static int mount_small_tmpfs(const char *path)
{
    (void)path;
    if (unshare(CLONE_NEWNS)) return -1;
    if (mount("none", "/", NULL, MS_REC | MS_PRIVATE, NULL)) return -1;
    return mount("demtrace-test", mount_dir, "tmpfs", 0, "size=256k");
}

static int mount_readonly_tmpfs(const char *path)
{
    if (mount_small_tmpfs(path)) return -1;
    /* a finished trace in it, then the file system read-only */
    if (small_trace(path, 60)) return -1;
    return mount(NULL, mount_dir, NULL, MS_REMOUNT | MS_RDONLY, NULL);
}

static int read_then_write(const char *path, dt_error *err)
{
    dt_trace *t = dt_trace_open(path, err);
    if (!t) return -1;
    dt_step_hash *hashes;
    size_t n;
    int rc = dt_trace_read_hashes(t, 1, 0, UINT64_MAX, &hashes, &n, err);
    dt_trace_close(t);
    if (rc || n != 61) return -1;
    free(hashes);
    return append_bed(path, err) == 0 ? 0 : -2;
}

static int create_and_fill(const char *path, dt_error *err)
{
    if (small_trace(path, 60)) return dt_fail(err, DT_ERR_IO, "the first run did not fit");
    return append_bed(path, err);
}

static void full_disk_and_read_only_file_system(void)
{
    snprintf(mount_dir, sizeof mount_dir, "%s/mnt", tmp_dir());
    mkdir(mount_dir, 0755);
    char path[1200];
    snprintf(path, sizeof path, "%s/trace.db", mount_dir);
    char message[1100];
    int status = in_child(path, mount_small_tmpfs, create_and_fill, message, sizeof message);
    if (strncmp(message, "setup failed", 12) == 0) {
        /* No mount namespace here: show the read-only path with a
        ** read-only connection instead, which is what SQLite reports for a
        ** file it may not write. */
        dt_test_report("cannot mount a tmpfs (%s); using SQLITE_OPEN_READONLY instead", message);
        tmp_path(path, sizeof path, "readonly.db");
        CHECK(small_trace(path, 60) == 0);
        dt_store s;
        dt_error err;
        CHECK(dt_store_open(&s, path, false, &err) == 0);
        CHECK(dt_store_exec(&s, "DELETE FROM steps", "deleting", &err) < 0);
        char expected[1300];
        snprintf(expected, sizeof expected, "%s: deleting: attempt to write a readonly database", path);
        CHECK_STR(err.message, expected);
        CHECK(err.code == DT_ERR_IO);
        dt_store_close(&s);
        return;
    }
    /* a study on a 256 KiB tmpfs: a small first run, then a bed that does not fit */
    dt_test_report("full 256 KiB tmpfs: %s", message);
    CHECK(status == 1);
    char expected[2600];
    snprintf(expected, sizeof expected, "%s: committing: database or disk is full", path);
    CHECK_STR(message, expected);

    status = in_child(path, mount_readonly_tmpfs, read_then_write, message, sizeof message);
    dt_test_report("read-only tmpfs: %s", message);
    CHECK_MSG(status == 3, "status %d: %s", status, message);  /* read fine, refused to write */
    /* refused at the writer's lock, before SQLite is asked to write */
    snprintf(expected, sizeof expected, "%s: cannot write the trace: the folder %s is on a read-only file "
             "system", path, mount_dir);
    CHECK_STR(message, expected);
}

DT_TESTS(DT_TEST(writes_a_run_and_reads_it_back), DT_TEST(strides_and_time_intervals),
         DT_TEST(a_study_holds_several_runs), DT_TEST(refuses_what_is_not_a_trace),
         DT_TEST(refuses_corrupt_and_truncated_traces), DT_TEST(refuses_to_overwrite_without_force),
         DT_TEST(file_size_limit_fails_cleanly), DT_TEST(full_disk_and_read_only_file_system),
         DT_TEST(a_missing_folder_is_named_as_given),
         DT_TEST(a_csv_that_cannot_be_moved_into_place_leaves_nothing))
