/*
** Bisect end to end, driven from C: runs of scene B (from its JSON file, so
** the trace holds its text) recorded with one bit flipped by the
** perturbation wrapper at step k, particle p, field f; bisect against the
** unperturbed run must name exactly step k, particle p, field f and one
** ULP, for k on a snapshot step, between snapshots, far from any snapshot,
** and with strided hashes (pinned by re-execution, which must repeat the
** recorded flip). Also: the ULP distance, perturbation specs and their
** messages, a perturbed trace's replay, and diff's verdicts.
*/
#include "test_trace_util.h"

#include "demtrace/bisect.h"
#include "demtrace/diff.h"
#include "demtrace/perturb.h"

#include <sqlite3.h>
#include <stdint.h>

#define SNAPSHOT_EVERY 600

static int load_b(dt_scene *scene)
{
    const char *source = getenv("DEMTRACE_SOURCE");
    char path[1024];
    snprintf(path, sizeof path, "%s/scenes/B-shear-collision.json", source ? source : ".");
    dt_override set[] = {{"duration", "0.1", NULL}};
    dt_error err;
    if (dt_scene_load(path, set, 1, "mu0.3-e1", scene, &err)) {
        printf("  %s\n", err.message);
        return -1;
    }
    return 0;
}

/* Record scene B into `name` with hash stride `stride`, perturbed by `spec`
** (NULL: not at all), with `options` (NULL: the defaults). */
static int record_b_with(char *path, size_t size, const char *name, uint32_t stride, const char *spec,
                         const dt_run_options *options)
{
    tmp_path(path, size, name);
    dt_scene scene;
    if (load_b(&scene)) return -1;
    dt_trace_options o = dt_default_trace_options();
    o.hash_stride = stride;
    o.snapshot_every = SNAPSHOT_EVERY;
    dt_error err;
    int rc = -1;
    dt_trace_output *t = dt_trace_output_open(path, &o, true, &err);
    dt_world *w = t ? dt_world_create(&scene, options, &err) : NULL;
    if (w) {
        dt_output out = dt_trace_output_make(t);
        dt_perturb_output perturb;
        dt_perturb_wrap(&perturb, "demtrace run: --perturb", spec, w, &out);
        dt_run_identity id = {.scene = &scene, .options = w->options, .command_line = "test_bisect"};
        dt_run_control control = {.quiet = true};
        rc = dt_run_world(w, &id, &out, &control, &err);
    }
    if (rc) printf("  %s: %s\n", name, err.message);
    dt_world_destroy(w);
    dt_trace_output_close(t);
    dt_scene_free(&scene);
    return rc;
}

static int record_b(char *path, size_t size, const char *name, uint32_t stride, const char *spec)
{
    return record_b_with(path, size, name, stride, spec, NULL);
}

static void ulp_distance(void)
{
    CHECK(dt_ulp_distance(1.0, 1.0) == 0);
    CHECK(dt_ulp_distance(1.0, nextafter(1.0, 2.0)) == 1);
    CHECK(dt_ulp_distance(nextafter(1.0, 0.0), nextafter(1.0, 2.0)) == 2);
    CHECK(dt_ulp_distance(0.0, -0.0) == 0);
    CHECK(dt_ulp_distance(-4.9e-324, 4.9e-324) == 2);
    CHECK(dt_ulp_distance(-1.0, -nextafter(1.0, 2.0)) == 1);
    CHECK(dt_ulp_distance(1.0, NAN) == UINT64_MAX);
    /* 1 and 2 are 2^52 doubles apart */
    CHECK(dt_ulp_distance(1.0, 2.0) == (uint64_t)1 << 52);
}

static void perturbation_specs_and_messages(void)
{
    dt_perturbation p;
    dt_error err;
    CHECK(dt_perturbation_parse("120:3:vx", "--perturb", &p, &err) == 0);
    CHECK(p.step == 120 && p.particle == 3 && p.field == DT_FIELD_VX);
    CHECK(dt_perturbation_parse("0:0:wz", "--perturb", &p, &err) == 0 && p.field == DT_FIELD_WZ);
    const char *bad[] = {"120:3", "120:3:vw", "-1:3:x", "a:3:x", "120:-1:x", "120:3:x:y", ""};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        CHECK_MSG(dt_perturbation_parse(bad[k], "--perturb", &p, &err) < 0, "accepted \"%s\"", bad[k]);
        char expected[256];
        snprintf(expected, sizeof expected, "--perturb: expected STEP:PARTICLE:FIELD with FIELD one of "
                 "x, y, z, vx, vy, vz, wx, wy, wz (e.g. 120:3:vx), got \"%s\"", bad[k]);
        CHECK_STR(err.message, expected);
    }
    /* a particle outside the scene fails the run before its first step */
    char path[1024];
    CHECK(record_b(path, sizeof path, "bad-particle.db", 1, "10:2:x") < 0);
}

static void check_names(const dt_bisect_result *r, uint64_t step, int particle, const char *field,
                        int group, const char *what)
{
    CHECK_MSG(r->differ && r->pinned, "%s: differ %d pinned %d", what, r->differ, r->pinned);
    CHECK_MSG(r->first_step == step, "%s: first differing step %llu, expected %llu", what,
              (unsigned long long)r->first_step, (unsigned long long)step);
    CHECK_MSG(r->first_groups == 1u << group, "%s: groups 0x%x", what, r->first_groups);
    CHECK(r->state_valid && !r->state_from_snapshots);
    const dt_diff_group *g = &r->state.group[group];
    CHECK_MSG(g->values == 1 && g->items == 1, "%s: %ld values differ", what, g->values);
    CHECK(g->first[0].kind == DT_ITEM_PARTICLE && g->first[0].index == particle);
    CHECK_STR(g->first[0].field, field);
    CHECK(g->first[0].ulps == 1);
    char how[64] = "exact from the recorded hashes";
    if (r->reexecuted)
        snprintf(how, sizeof how, "pinned by re-execution from step %llu", (unsigned long long)r->rerun_from);
    dt_test_report("%s: step %llu, particle %d %s, %llu ULP (%s)", what, (unsigned long long)r->first_step,
                   g->first[0].index, g->first[0].field, (unsigned long long)g->first[0].ulps, how);
}

static void names_the_perturbed_step_particle_and_field(void)
{
    char base[1024], strided[1024], path[1024];
    CHECK(record_b(base, sizeof base, "base.db", 1, NULL) == 0);
    CHECK(record_b(strided, sizeof strided, "base-strided.db", 10, NULL) == 0);
    struct { const char *spec; uint64_t step; int particle; const char *field; int group; uint32_t stride; const char *what; } cases[] = {
        {"600:1:vx", 600, 1, "vx", DT_HASH_VELOCITIES, 1, "at a snapshot step"},
        {"617:0:y", 617, 0, "y", DT_HASH_POSITIONS, 1, "between snapshots"},
        {"1199:1:vy", 1199, 1, "vy", DT_HASH_VELOCITIES, 1, "far from snapshots"},
        {"617:0:vx", 617, 0, "vx", DT_HASH_VELOCITIES, 10, "hash stride 10"},
        {"1193:1:wz", 1193, 1, "wz", DT_HASH_ROTATIONS, 10, "hash stride 10, far, rotations"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        CHECK(record_b(path, sizeof path, "perturbed.db", cases[k].stride, cases[k].spec) == 0);
        dt_bisect_result r;
        dt_error err;
        const char *against = cases[k].stride == 1 ? base : strided;
        CHECK_MSG(dt_bisect_bitwise(against, path, NULL, &r, &err) == 0, "%s", err.message);
        check_names(&r, cases[k].step, cases[k].particle, cases[k].field, cases[k].group, cases[k].what);
        if (dt_test_failed_flag) return;
        CHECK(r.reproduced_a && r.reproduced_b);
        CHECK(!r.unconfirmed_a && !r.unconfirmed_b);  /* deterministic: re-execution is the record */
        CHECK(r.reexecuted == (cases[k].stride > 1));
        /* the recorded hashes bracket it: equal before, different from k on */
        CHECK(r.has_equal && r.last_equal < cases[k].step && r.recorded_diff >= cases[k].step);
        /* strided against stride 1: the common steps are every tenth */
        if (cases[k].stride > 1) {
            CHECK(dt_bisect_bitwise(base, path, NULL, &r, &err) == 0);
            check_names(&r, cases[k].step, cases[k].particle, cases[k].field, cases[k].group,
                        "stride 1 against 10");
            if (dt_test_failed_flag) return;
            CHECK(!r.same_steps);
        }
    }
    /* the unperturbed runs are identical, whatever the strides */
    dt_bisect_result r;
    dt_error err;
    CHECK(dt_bisect_bitwise(base, strided, NULL, &r, &err) == 0);
    CHECK(!r.differ && !r.same_steps && r.common_steps == 201);
}

/* The report bisect prints, in a malloc'd string. */
static char *bisect_report(const dt_bisect_result *r)
{
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    dt_bisect_print(f, r);
    fclose(f);
    return text;
}

/* A re-execution that does not repeat its run can differ from the other
** before the record says the runs part; the first differing step must lie
** after the last recorded step where both agree. Here run B's
** re-execution flips a bit at step 1205 that its recording never flipped
** (an event added to its trace, as a non-deterministic run's re-execution
** parts from its record): the record agrees to 1230. */
static void never_names_a_step_the_record_proves_equal(void)
{
    char base[1024], path[1024];
    CHECK(record_b(base, sizeof base, "base-strided.db", 10, NULL) == 0);
    CHECK(record_b(path, sizeof path, "unrepeated.db", 10, "1234:1:vy") == 0);
    sqlite3 *db;
    CHECK(sqlite3_open(path, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "INSERT INTO events (run, step, time, kind, message) VALUES (1, 1205, 0.06025, "
                       "'perturbation', '1205:0:vx: added by test_bisect')", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    dt_bisect_result r;
    dt_error err;
    CHECK_MSG(dt_bisect_bitwise(base, path, NULL, &r, &err) == 0, "%s", err.message);
    CHECK(r.differ && r.has_equal && r.last_equal == 1230 && r.recorded_diff == 1240);
    CHECK_MSG(r.first_step > r.last_equal, "named step %llu, the record agrees to %llu",
              (unsigned long long)r.first_step, (unsigned long long)r.last_equal);
    CHECK(!r.pinned && r.reexecuted && r.rerun_from == 1200);
    CHECK(r.reproduced_a && !r.reproduced_b && r.unreproduced_b == 1210);
    CHECK(r.state_valid && r.state_from_snapshots && r.state.step_a == 1800);
    char *report = bisect_report(&r);
    char expected[1400];
    snprintf(expected, sizeof expected, "\nnote: re-executing %s run 1 does not repeat its recorded hash at "
             "step 1210: the trace does not describe its run (a changed scene file or build?)\n"
             "FIRST DIFFERING STEP: in (1230, 1240] (not pinned further)\n", path);
    CHECK_MSG(strstr(report, expected), "%s", report);
    free(report);
    dt_test_report("re-execution parts at 1205, the record at 1240: bracket (1230, 1240], B unrepeated at 1210");
}

/* Fields from a re-execution of a non-deterministic run at a step it did
** not record are not the record's: bisect says so (docs/bisect.md). */
static void warns_when_fields_are_not_the_record(void)
{
    dt_run_options nondet = {.threads = 1, .nondeterministic = true};
    char base[1024], path[1024];
    CHECK(record_b_with(base, sizeof base, "nondet-base.db", 10, NULL, &nondet) == 0);
    CHECK(record_b_with(path, sizeof path, "nondet-flipped.db", 10, "617:0:vx", &nondet) == 0);
    dt_bisect_result r;
    dt_error err;
    CHECK_MSG(dt_bisect_bitwise(base, path, NULL, &r, &err) == 0, "%s", err.message);
    /* one worker accumulates in one order: the re-executions repeat their records */
    CHECK(r.pinned && r.first_step == 617 && r.reproduced_a && r.reproduced_b);
    CHECK(r.state_valid && !r.state_from_snapshots && r.unconfirmed_a && r.unconfirmed_b);
    char *report = bisect_report(&r);
    const char *paths[2] = {base, path};
    for (int k = 0; k < 2; k++) {
        char expected[1400];
        snprintf(expected, sizeof expected, "\nwarning: the fields of %s run 1 at step 617 come from a fresh "
                 "re-execution, not from its record: a non-deterministic run does not repeat its bits, and it "
                 "recorded no hash at that step to confirm them\n", paths[k]);
        CHECK_MSG(strstr(report, expected), "%s", report);
    }
    free(report);
    dt_test_report("non-deterministic runs, stride 10: step 617 pinned, its fields marked unconfirmed");
}

static void replay_of_a_perturbed_run_reports_its_step(void)
{
    char path[1024];
    CHECK(record_b(path, sizeof path, "replayed.db", 1, "617:0:y") == 0);
    dt_replay_report report;
    dt_error err;
    CHECK(dt_trace_replay(path, 0, 0, &report, &err) < 0);
    CHECK(err.code == DT_ERR_MISMATCH && report.mismatch_step == 617);
    /* from the snapshot after the flip the run replays: the flip is in it */
    CHECK_MSG(dt_trace_replay(path, 0, 1200, &report, &err) == 0, "%s", err.message);
}

static void diff_verdicts(void)
{
    char base[1024], path[1024];
    CHECK(record_b(base, sizeof base, "golden.db", 1, NULL) == 0);
    CHECK(record_b(path, sizeof path, "same.db", 1, NULL) == 0);
    static dt_diff_result r;
    dt_error err;
    CHECK_MSG(dt_diff_run(path, base, NULL, &r, &err) == 0, "%s", err.message);
    CHECK(r.identical && r.build_differences == 0 && r.pass && r.kpis_failed == 0 && r.fields_valid);
    CHECK(strncmp(r.verdict, "PASS: bit-identical", 19) == 0);
    CHECK(record_b(path, sizeof path, "moved.db", 1, "617:0:y") == 0);
    CHECK(dt_diff_run(path, base, NULL, &r, &err) == 0);
    CHECK(!r.identical && r.judged_by_bits && !r.pass && r.bits.first_step == 617);
    CHECK_MSG(strcmp(r.verdict, "FAIL: the run records a perturbation (a bit flipped on purpose after step "
                     "617, event \"perturbation\"), so it is not the golden's physics; the bits differ first "
                     "at step 617") == 0, "%s", r.verdict);
    dt_test_report("one bit at step 617: %s", r.verdict);
}

/* The report diff prints, in a malloc'd string. */
static char *diff_report(const dt_diff_result *r)
{
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    dt_diff_print(f, r);
    fclose(f);
    return text;
}

/* A report with the same bits says IDENTICAL and must not conclude
** otherwise; a KPI a trace lacks is a failure, named as missing. */
static void diff_verdicts_agree_with_the_report(void)
{
    char base[1024], path[1024];
    CHECK(record_b(base, sizeof base, "golden.db", 1, NULL) == 0);
    CHECK(record_b(path, sizeof path, "strided.db", 10, NULL) == 0);
    static dt_diff_result r;
    dt_error err;
    CHECK_MSG(dt_diff_run(path, base, NULL, &r, &err) == 0, "%s", err.message);
    char *report = diff_report(&r);
    CHECK(strstr(report, "\nIDENTICAL: every common recorded step has the same state hash (only the steps "
                         "both recorded were compared)\n"));
    CHECK_STR(r.verdict, "PASS: bit-identical to the golden at the 201 steps both recorded (hash strides "
                         "10 and 1)");
    CHECK(r.pass && r.identical && !r.bits.same_steps);
    free(report);

    /* the same bits, two KPI series and one final KPI fewer */
    CHECK(record_b(path, sizeof path, "fewer.db", 1, NULL) == 0);
    sqlite3 *db;
    CHECK(sqlite3_open(path, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "DELETE FROM kpi_series WHERE name IN ('contact.overlap_ratio', "
                       "'particle[0].vx')", NULL, NULL, NULL) == SQLITE_OK);
    sqlite3_close(db);
    CHECK(sqlite3_open(base, &db) == SQLITE_OK);
    CHECK(sqlite3_exec(db, "INSERT INTO kpi_final VALUES (1, 'contact.duration', 0.5, NULL)", NULL, NULL,
                       NULL) == SQLITE_OK);
    sqlite3_close(db);
    CHECK_MSG(dt_diff_run(path, base, NULL, &r, &err) == 0, "%s", err.message);
    report = diff_report(&r);
    CHECK(r.identical && !r.pass && r.missing_from_run == 3 && r.missing_from_golden == 0);
    CHECK_MSG(strstr(report, "\nKPIs: 4 compared, 0 beyond tolerance, 3 missing from the run\n"), "%s", report);
    CHECK(strstr(report, "\n  contact.overlap_ratio                      series only in the golden  MISSING "
                         "from the run\n"));
    CHECK_STR(r.verdict, "FAIL: the bits are identical at the 2001 steps both recorded, but 3 KPIs missing "
                         "from the run (contact.duration, contact.overlap_ratio, particle[0].vx): a KPI "
                         "that one trace lacks cannot be judged");
    dt_test_report("%s", r.verdict);
    free(report);
}

DT_TESTS(DT_TEST(ulp_distance), DT_TEST(perturbation_specs_and_messages),
         DT_TEST(names_the_perturbed_step_particle_and_field),
         DT_TEST(never_names_a_step_the_record_proves_equal), DT_TEST(warns_when_fields_are_not_the_record),
         DT_TEST(replay_of_a_perturbed_run_reports_its_step), DT_TEST(diff_verdicts),
         DT_TEST(diff_verdicts_agree_with_the_report))
