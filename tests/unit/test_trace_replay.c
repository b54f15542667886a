/*
** Replay and resume: replaying a trace from every one of its snapshots
** reproduces every recorded hash (scenes A, B, C and a 300-particle bed with
** EEPA and rolling, built in code; a JSON scene replayed from its recorded
** canonical text alone); a perturbed hash row is reported at exactly its
** step and group, and a damaged record (a step hash that disagrees with
** its own groups, a group hash alone, a missing row) as damage; a run stopped part-way and resumed gives the hashes and
** KPIs of the uninterrupted run.
*/
#include "test_trace_util.h"

#include <sqlite3.h>

/* Record `scene`, then replay from each snapshot; every replay must check
** every hash from its snapshot to the end. */
static int replay_everywhere(const char *name, const dt_scene *scene, uint64_t steps,
                             uint64_t snapshot_every)
{
    char path[1024];
    tmp_path(path, sizeof path, name);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = snapshot_every;
    dt_error err;
    if (record(path, scene, &o, steps, &err)) { printf("  %s\n", err.message); return -1; }
    int replays = 0;
    double seconds = 0;
    for (uint64_t s = 0; s <= steps; s += snapshot_every) {
        dt_replay_options ro = {.from_step = s, .scene = scene};
        dt_replay_report report;
        if (dt_trace_replay_ex(path, 0, &ro, &report, &err)) {
            printf("  %s: from %llu: %s\n", name, (unsigned long long)s, err.message);
            return -1;
        }
        if (report.snapshot_step != s || report.hashes_checked != steps - s + 1 ||
            report.last_step != steps || report.mismatch || report.build_differences != 0) {
            printf("  %s: from %llu: checked %llu hashes to %llu\n", name, (unsigned long long)s,
                   (unsigned long long)report.hashes_checked, (unsigned long long)report.last_step);
            return -1;
        }
        replays++;
        seconds += report.seconds;
    }
    dt_test_report("%s: %d replays from every snapshot verified every hash to step %llu "
                   "(%.2f s in all; trace %ld bytes)", name, replays, (unsigned long long)steps,
                   seconds, file_size(path));
    return 0;
}

static void replays_scenes_a_b_c_from_every_snapshot(void)
{
    dt_scene scene;
    collision_setup a = collision_defaults();
    a.restitution = 0.1;
    a.integrator = DT_INTEGRATOR_VELOCITY_VERLET;
    collision_scene(&scene, &a);
    CHECK(replay_everywhere("A.db", &scene, 1300, 250) == 0);
    dt_scene_free(&scene);

    scene_b(&scene, DT_INTEGRATOR_SYMPLECTIC_EULER);
    CHECK(replay_everywhere("B.db", &scene, 1000, 200) == 0);
    dt_scene_free(&scene);

    rolling_scene(&scene, 0.1, 10.0, 0.06, DT_INTEGRATOR_EXPLICIT_EULER);
    CHECK(replay_everywhere("C.db", &scene, 9000, 1000) == 0);
    dt_scene_free(&scene);
}

static void replays_a_bed_from_every_snapshot(void)
{
    dt_scene bed;
    falling_bed(&bed, 300, DT_MODEL_EEPA, true, 21);
    CHECK(replay_everywhere("bed.db", &bed, 900, 150) == 0);
    dt_scene_free(&bed);
}

/* A JSON scene: a generated packing dropped onto a floor. */
static const char bed_json[] =
    "{\"name\": \"json-bed\", \"time_step\": 5e-6, \"duration\": 0.003, \"seed\": 9,"
    " \"integrator\": \"symplectic_euler\", \"gravity\": [0, 0, -9.81],"
    " \"materials\": {\"grain\": {\"shear_modulus\": 1e7, \"poisson\": 0.25, \"density\": 2500}},"
    " \"interactions\": [{\"materials\": [\"grain\", \"grain\"], \"model\": \"hertz_mindlin\","
    "   \"restitution\": 0.3, \"friction\": 0.4, \"rolling_friction\": 0.1}],"
    " \"particles\": {\"generate\": {\"count\": 150, \"material\": \"grain\", \"radius\": 0.001,"
    "   \"region\": {\"min\": [0, 0, 0], \"max\": [0.02, 0.02, 0.012]}}},"
    " \"walls\": [{\"name\": \"floor\", \"type\": \"plane\", \"point\": [0, 0, 0], \"normal\": [0, 0, 1]}],"
    " \"output\": {\"kpi_every\": 20, \"kpis\": [\"contact_count\"]}}";

static void replays_from_the_recorded_scene_text(void)
{
    dt_scene scene;
    dt_error err;
    CHECK_MSG(dt_scene_load_text(bed_json, "json-bed.json", NULL, 0, NULL, &scene, &err) == 0, "%s",
              err.message);
    char path[1024];
    tmp_path(path, sizeof path, "json.db");
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 200;
    CHECK_MSG(record(path, &scene, &o, 0, &err) == 0, "%s", err.message);
    dt_scene_free(&scene);  /* from here on only the trace knows the scene */
    dt_replay_report report;
    CHECK_MSG(dt_trace_replay(path, 0, 450, &report, &err) == 0, "%s", err.message);
    CHECK(report.snapshot_step == 400 && report.last_step == 600 && report.hashes_checked == 201);
    dt_test_report("JSON scene (150 generated particles) replayed from its canonical text: "
                   "%llu hashes from step %llu", (unsigned long long)report.hashes_checked,
                   (unsigned long long)report.snapshot_step);
    /* a run of a scene built in code cannot be replayed without its scene */
    tmp_path(path, sizeof path, "code.db");
    scene_b(&scene, DT_INTEGRATOR_VELOCITY_VERLET);
    CHECK(record(path, &scene, &o, 100, &err) == 0);
    dt_scene_free(&scene);
    CHECK(dt_trace_replay(path, 1, 0, &report, &err) < 0);
    char expected[1200];
    snprintf(expected, sizeof expected, "%s: run 1: the scene was built in code and its text is "
             "not recorded; expected a run of a scene file", path);
    CHECK_STR(err.message, expected);
}

static void reports_the_first_perturbed_step(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "perturbed.db");
    dt_scene bed;
    falling_bed(&bed, 300, DT_MODEL_HERTZ_MINDLIN, true, 8);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    dt_error err;
    CHECK(record(path, &bed, &o, 400, &err) == 0);
    sqlite3 *db;
    CHECK(sqlite3_open(path, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "UPDATE steps SET state_hash = (state_hash | 1) - (state_hash & 1), "
                           "velocities_hash = (velocities_hash | 1) - (velocities_hash & 1) WHERE step IN (237, 301)",
                       NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    dt_replay_options ro = {.from_step = 150, .scene = &bed};
    dt_replay_report report;
    CHECK(dt_trace_replay_ex(path, 1, &ro, &report, &err) < 0);
    CHECK(err.code == DT_ERR_MISMATCH);
    CHECK(report.mismatch && report.mismatch_step == 237 && report.snapshot_step == 100);
    CHECK(report.groups_differ == 1u << 1 && report.expected == (report.actual ^ 1));
    CHECK(report.hashes_checked == 138 && report.last_step == 237);
    char expected[1200];
    snprintf(expected, sizeof expected, "%s: run 1: step 237 differs from the recorded hash "
             "(velocities differ; replayed from the snapshot at step 100)", path);
    CHECK_STR(err.message, expected);
    /* from the snapshot after it, the next one; up to just before it, none */
    ro.from_step = 300;
    CHECK(dt_trace_replay_ex(path, 1, &ro, &report, &err) < 0 && report.mismatch_step == 301);
    ro.from_step = 150;
    ro.to_step = 236;
    CHECK(dt_trace_replay_ex(path, 1, &ro, &report, &err) == 0 && report.hashes_checked == 137);
    dt_scene_free(&bed);
}

/* Replay `path` (run 1 of `scene`) from step 150 after `sql` damaged its
** record; the message must be `expected` (after "PATH: run 1: "). */
static int replay_damaged(const char *path, const dt_scene *scene, const char *sql,
                          const char *expected, dt_replay_report *report)
{
    sqlite3 *db;
    if (sqlite3_open(path, &db) != SQLITE_OK || sqlite3_exec(db, sql, NULL, NULL, NULL) != SQLITE_OK) {
        printf("  %s: %s\n", sql, sqlite3_errmsg(db));
        sqlite3_close(db);
        return -1;
    }
    sqlite3_close(db);
    dt_replay_options ro = {.from_step = 150, .scene = scene};
    dt_error err;
    if (dt_trace_replay_ex(path, 1, &ro, report, &err) == 0 || err.code != DT_ERR_MISMATCH) {
        printf("  after \"%s\": replay passed or failed otherwise\n", sql);
        return -1;
    }
    char full[1400];
    snprintf(full, sizeof full, "%s: run 1: %s", path, expected);
    if (strcmp(err.message, full) != 0) {
        printf("  got      %s\n  expected %s\n", err.message, full);
        return -1;
    }
    dt_test_report("%s", expected);
    return 0;
}

/* Each group hash is compared, a missing row is a gap, and a step hash
** whose groups all agree is the record's damage, not the counts'. */
static void reports_a_damaged_record_as_such(void)
{
    char path[1024];
    tmp_path(path, sizeof path, "damaged.db");
    dt_scene bed;
    falling_bed(&bed, 300, DT_MODEL_HERTZ_MINDLIN, true, 8);
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    dt_error err;
    CHECK(record(path, &bed, &o, 400, &err) == 0);
    dt_replay_report report;
    CHECK(replay_damaged(path, &bed, "UPDATE steps SET state_hash = (state_hash | 1) - (state_hash & 1) "
                         "WHERE step = 250",
                         "step 250 disagrees with the record, whose step hash disagrees with its own group "
                         "hashes (they all agree with the state): the record is damaged (replayed from the "
                         "snapshot at step 100)", &report) == 0);
    CHECK(report.mismatch && report.record_damaged && !report.missing_row && report.mismatch_step == 250 &&
          report.groups_differ == 0);
    CHECK(record(path, &bed, &o, 400, &err) == 0);
    CHECK(replay_damaged(path, &bed, "UPDATE steps SET contacts_hash = (contacts_hash | 1) - (contacts_hash & 1), "
                         "rotations_hash = (rotations_hash | 1) - (rotations_hash & 1) WHERE step = 231",
                         "step 231 disagrees with the record, whose rotations, contacts hashes disagree with "
                         "the state (its step hash agrees): the record is damaged (replayed from the snapshot "
                         "at step 100)", &report) == 0);
    CHECK(report.record_damaged && report.groups_differ == ((1u << 2) | (1u << 4)));
    CHECK(record(path, &bed, &o, 400, &err) == 0);
    CHECK(replay_damaged(path, &bed, "DELETE FROM steps WHERE step = 277",
                         "step 277 has no recorded hash, though the run recorded one every 1 step: a gap in "
                         "the record (replayed from the snapshot at step 100)", &report) == 0);
    CHECK(report.missing_row && report.record_damaged && report.hashes_checked == 177);
    dt_scene_free(&bed);
}

/* Every hash and KPI sample of run `a` in trace `pa` equals run `b`'s in `pb`. */
static int same_run(const char *pa, const char *pb, size_t *hashes, size_t *samples)
{
    dt_error err;
    dt_trace *ta = dt_trace_open(pa, &err), *tb = dt_trace_open(pb, &err);
    if (!ta || !tb) { printf("  %s\n", err.message); return -1; }
    dt_step_hash *ha, *hb;
    size_t na, nb;
    int rc = dt_trace_read_hashes(ta, 1, 0, UINT64_MAX, &ha, &na, &err) ||
             dt_trace_read_hashes(tb, 1, 0, UINT64_MAX, &hb, &nb, &err);
    if (rc == 0 && na != nb) rc = -1;
    for (size_t k = 0; rc == 0 && k < na; k++)
        if (ha[k].step != hb[k].step || ha[k].state != hb[k].state) {
            printf("  step %llu differs\n", (unsigned long long)ha[k].step);
            rc = -1;
        }
    *hashes = na;
    *samples = 0;
    char **names;
    int count = 0;
    if (rc == 0) rc = dt_trace_kpi_names(ta, 1, &names, &count, &err);
    for (int n = 0; rc == 0 && n < count; n++) {
        dt_kpi_sample *sa, *sb;
        size_t ka, kb;
        rc = dt_trace_read_kpi_series(ta, 1, names[n], &sa, &ka, &err) ||
             dt_trace_read_kpi_series(tb, 1, names[n], &sb, &kb, &err);
        if (rc == 0 && (ka != kb || memcmp(sa, sb, ka * sizeof *sa) != 0)) {
            printf("  KPI %s differs\n", names[n]);
            rc = -1;
        }
        *samples += ka;
        if (rc == 0) { free(sa); free(sb); }
    }
    if (count) dt_trace_free_names(names, count);
    free(ha);
    free(hb);
    dt_trace_close(ta);
    dt_trace_close(tb);
    return rc;
}

/* Pretend the run was killed: status back to running. */
static void mark_running(const char *path)
{
    sqlite3 *db;
    sqlite3_open(path, &db);
    sqlite3_exec(db, "UPDATE runs SET status = 'running', ended_utc = NULL", NULL, NULL, NULL);
    sqlite3_close(db);
}

static void resumes_a_stopped_run(void)
{
    dt_scene scene;
    scene_b(&scene, DT_INTEGRATOR_VELOCITY_VERLET);
    scene.duration = 800 * scene.time_step;
    char whole[1024], part[1024];
    tmp_path(whole, sizeof whole, "whole.db");
    tmp_path(part, sizeof part, "part.db");
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    dt_error err;
    CHECK(record(whole, &scene, &o, 0, &err) == 0);
    CHECK(record(part, &scene, &o, 333, &err) == 0);
    uint64_t from;
    CHECK(dt_run_resume(part, 0, NULL, &from, &err) < 0);
    char expected[1200];
    snprintf(expected, sizeof expected, "%s: run 1 is completed (last step 333); nothing to resume", part);
    CHECK_STR(err.message, expected);
    mark_running(part);
    dt_resume_options ro = {.scene = &scene, .quiet = true};
    CHECK_MSG(dt_run_resume(part, 0, &ro, &from, &err) == 0, "%s", err.message);
    CHECK(from == 333);  /* the final step of the stopped run had its snapshot */
    size_t hashes, samples;
    CHECK(same_run(whole, part, &hashes, &samples) == 0);
    CHECK(hashes == 801 && samples == 2 * 81);
    dt_trace *t = dt_trace_open(part, &err);
    dt_trace_run_info info;
    CHECK(dt_trace_run_info_read(t, 1, &info, &err) == 0);
    CHECK_STR(info.status, "completed");
    CHECK(info.resumed == 1 && info.last_hash_step == 800);
    dt_trace_run_info_free(&info);
    dt_trace_close(t);

    /* rows after the last snapshot are dropped and recomputed: stop at 333
    ** again, but keep only the snapshots up to 300 */
    CHECK(record(part, &scene, &o, 333, &err) == 0);
    sqlite3 *db;
    sqlite3_open(part, &db);
    sqlite3_exec(db, "DELETE FROM snapshots WHERE step > 300", NULL, NULL, NULL);
    sqlite3_close(db);
    mark_running(part);
    CHECK(dt_run_resume(part, 0, &ro, &from, &err) == 0 && from == 300);
    CHECK(same_run(whole, part, &hashes, &samples) == 0);
    dt_test_report("resumed from steps 333 and 300: %zu hashes and %zu KPI samples equal to the "
                   "uninterrupted run", hashes, samples);

    /* a resume from step 0 (only the first snapshot) repeats step 0's callbacks */
    CHECK(record(part, &scene, &o, 50, &err) == 0);
    sqlite3_open(part, &db);
    sqlite3_exec(db, "DELETE FROM snapshots WHERE step > 0", NULL, NULL, NULL);
    sqlite3_close(db);
    mark_running(part);
    CHECK(dt_run_resume(part, 0, &ro, &from, &err) == 0 && from == 0);
    CHECK(same_run(whole, part, &hashes, &samples) == 0);
    dt_scene_free(&scene);
}

/* The recorded state hash of `step` of the trace's run 1. */
static uint64_t recorded_hash(const char *path, uint64_t step)
{
    dt_error err;
    dt_trace *t = dt_trace_open(path, &err);
    dt_step_hash *h = NULL;
    size_t n = 0;
    uint64_t state = 0;
    if (t && dt_trace_read_hashes(t, 1, step, step, &h, &n, &err) == 0 && n == 1) state = h[0].state;
    free(h);
    dt_trace_close(t);
    return state;
}

static void refuses_to_resume_a_state_that_is_not_the_runs(void)
{
    dt_scene scene, moved;
    scene_b(&scene, DT_INTEGRATOR_VELOCITY_VERLET);
    scene_b(&moved, DT_INTEGRATOR_VELOCITY_VERLET);
    scene.duration = moved.duration = 800 * scene.time_step;
    moved.particles[1].position[0] += 1e-6;
    char part[1024], other[1024];
    tmp_path(part, sizeof part, "part.db");
    tmp_path(other, sizeof other, "other.db");
    dt_trace_options o = dt_default_trace_options();
    o.snapshot_every = 100;
    dt_error err;
    CHECK(record(part, &scene, &o, 333, &err) == 0);
    CHECK(record(other, &moved, &o, 333, &err) == 0);
    mark_running(part);

    /* the snapshot at step 333 swapped for another run's */
    sqlite3 *db;
    char sql[2400];
    snprintf(sql, sizeof sql, "ATTACH DATABASE '%s' AS o; UPDATE snapshots SET (raw_size, data) = "
             "(SELECT raw_size, data FROM o.snapshots WHERE step = 333) WHERE step = 333", other);
    CHECK(sqlite3_open(part, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, sql, NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    long size_before, size_after;
    uint64_t digest = file_digest(part, &size_before);
    dt_resume_options ro = {.scene = &scene, .quiet = true};
    uint64_t from;
    CHECK(dt_run_resume(part, 0, &ro, &from, &err) < 0 && err.code == DT_ERR_TRACE);
    char expected[1600];
    snprintf(expected, sizeof expected, "%s: run 1: the state restored from the snapshot at step 333 "
             "hashes to %016llx, the trace recorded %016llx at that step: the snapshot or the scene is "
             "not this run's (a snapshot from another run, or the scene text edited); refusing to resume",
             part, (unsigned long long)recorded_hash(other, 333), (unsigned long long)recorded_hash(part, 333));
    CHECK_STR(err.message, expected);
    CHECK(file_digest(part, &size_after) == digest && size_after == size_before);

    /* from step 0, with a scene whose particle has moved since */
    CHECK(record(part, &scene, &o, 50, &err) == 0);
    CHECK(sqlite3_open(part, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "DELETE FROM snapshots WHERE step > 0", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    mark_running(part);
    ro.scene = &moved;
    CHECK(dt_run_resume(part, 0, &ro, &from, &err) < 0);
    dt_state_hash built;
    CHECK(plain_hashes(&moved, 0, &built) == 0);
    snprintf(expected, sizeof expected, "%s: run 1: the state built from the scene at step 0 hashes to "
             "%016llx, the trace recorded %016llx at that step: the snapshot or the scene is not this "
             "run's (a snapshot from another run, or the scene text edited); refusing to resume", part,
             (unsigned long long)built.state, (unsigned long long)recorded_hash(part, 0));
    CHECK_STR(err.message, expected);
    CHECK(built.state != recorded_hash(part, 0));
    dt_test_report("%s", err.message);
    dt_scene_free(&scene);
    dt_scene_free(&moved);
}

DT_TESTS(DT_TEST(replays_scenes_a_b_c_from_every_snapshot), DT_TEST(replays_a_bed_from_every_snapshot),
         DT_TEST(replays_from_the_recorded_scene_text), DT_TEST(reports_the_first_perturbed_step),
         DT_TEST(reports_a_damaged_record_as_such),
         DT_TEST(resumes_a_stopped_run), DT_TEST(refuses_to_resume_a_state_that_is_not_the_runs))
