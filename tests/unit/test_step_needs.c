/*
** The step needs of the run loop (demtrace/run.h, DT_STEP_NEEDS_*) without
** MPI: a stepper that keeps the state in a world of its own, as an MPI
** run's ranks do, and brings into the run loop's world only what each
** step needs (the whole state, or its hash); the outputs read a world
** whose particles are an earlier step's everywhere else. Such a run gives
** every hash, KPI sample and snapshot of the plain run, and is asked for
** the whole state after exactly the steps whose readers follow a schedule
** (KPI samples, validity checks, snapshots, the last step); an output that
** reads the state on a step it did not declare is refused with an error,
** not given a stale state.
*/
#include "test_trace_util.h"

#include "trace/snapshot.h"

enum { STEPS = 200, KPI_EVERY = 7, VALIDITY_EVERY = 20, SNAPSHOT_EVERY = 50 };

/* What the outputs saw: a hash every step, the KPI samples, a digest of
** each snapshot's bytes. */
typedef struct capture {
    bool undeclared;             /* take the snapshots without declaring them */
    dt_state_hash hashes[STEPS + 1];
    double kpis[2 * (STEPS / KPI_EVERY + 1)];
    int kpi_values;
    uint64_t snapshots[STEPS / SNAPSHOT_EVERY + 1];
    dt_snapshot_buffers buffers;
} capture;

static int capture_step(void *self, const dt_world *w, dt_error *err)
{
    capture *c = self;
    if (dt_state_hash_of_step(w, &c->hashes[w->step], err)) return -1;
    if (w->step % SNAPSHOT_EVERY) return 0;
    if (dt_snapshot_encode(w, &c->buffers, err)) return -1;
    c->snapshots[w->step / SNAPSHOT_EVERY] = XXH3_64bits(c->buffers.raw.data, c->buffers.raw.size);
    return 0;
}

static bool capture_reads_state(void *self, uint64_t step)
{
    const capture *c = self;
    return !c->undeclared && step % SNAPSHOT_EVERY == 0;
}

static int capture_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                       dt_error *err)
{
    (void)w, (void)names, (void)err;
    capture *c = self;
    for (int k = 0; k < count; k++) c->kpis[c->kpi_values++] = values[k];
    return 0;
}

/* The stepper: `real` is stepped; the run loop's world gets its step,
** walls and statistics every step, its state or its hash as asked. */
typedef struct remote {
    dt_world *real;
    dt_snapshot_buffers buffers;
    int state_steps, hash_steps;
    bool state_expected_elsewhere;  /* a step asked for the state where the schedule has no reader */
} remote;

static bool scheduled(uint64_t s)
{
    return s % KPI_EVERY == 0 || s % VALIDITY_EVERY == 0 || s % SNAPSHOT_EVERY == 0 || s == STEPS;
}

static int remote_step(void *context, dt_world *world, unsigned needs, dt_error *err)
{
    remote *r = context;
    if (dt_world_step(r->real, err)) return -1;
    if (needs & DT_STEP_NEEDS_STATE) {
        r->state_steps++;
        r->state_expected_elsewhere |= !scheduled(r->real->step);
        return dt_snapshot_encode(r->real, &r->buffers, err) ||
               dt_world_restore_raw_snapshot(world, r->buffers.raw.data, r->buffers.raw.size, err);
    }
    world->step = r->real->step;
    for (int k = 0; k < world->wall_count; k++) {
        memcpy(world->walls[k].point, r->real->walls[k].point, sizeof world->walls[k].point);
        memcpy(world->walls[k].velocity, r->real->walls[k].velocity, sizeof world->walls[k].velocity);
    }
    world->stats = r->real->stats;
    world->state_elsewhere = true;
    world->has_remote_hash = (needs & DT_STEP_NEEDS_HASH) != 0;
    if (!world->has_remote_hash) return 0;
    r->hash_steps++;
    dt_state_hash h;
    if (dt_state_hash_compute(r->real, &h)) return dt_fail(err, DT_ERR_INTERNAL, "test: out of memory");
    world->remote_hash = (dt_remote_hash){.step = h.step, .state = h.state};
    memcpy(world->remote_hash.group, h.group, sizeof h.group);
    return 0;
}

static void bed(dt_scene *scene)
{
    falling_bed(scene, 400, DT_MODEL_HERTZ_MINDLIN, true, 3);
    scene->output.kpi_every = KPI_EVERY;
    scene->output.kpi_count = 2;
    strcpy(scene->output.kpis[0], "kinetic_energy");
    strcpy(scene->output.kpis[1], "contact_count");
    scene->validity.every = VALIDITY_EVERY;
    scene->validity.limits[DT_CHECK_OVERLAP] = (dt_check_limits){.warn = 0.1, .stop = 0.5};
}

/* The bed's run into `c`, stepped by `r` (NULL: the plain run loop). */
static int run_bed(capture *c, remote *r, dt_error *err)
{
    dt_scene scene;
    bed(&scene);
    dt_world *w = dt_world_create(&scene, NULL, err);
    if (r && !(r->real = dt_world_create(&scene, NULL, err))) {
        dt_world_destroy(w);
        w = NULL;
    }
    int rc = -1;
    if (w) {
        dt_output out = {.self = c, .hash_stride = 1, .step = capture_step, .reads_state = capture_reads_state,
                         .kpi = capture_kpi};
        dt_run_identity id = {.scene = &scene, .options = w->options, .command_line = "test"};
        dt_run_control control = {.stop_after_step = STEPS, .quiet = true, .step = r ? remote_step : NULL,
                                  .step_context = r};
        rc = dt_run_world(w, &id, &out, &control, err);
    }
    dt_world_destroy(w);
    if (r) {
        dt_world_destroy(r->real);
        dt_snapshot_buffers_free(&r->buffers);
    }
    dt_snapshot_buffers_free(&c->buffers);
    dt_scene_free(&scene);
    return rc;
}

static void a_stepper_that_keeps_the_state_elsewhere_gives_the_plain_run(void)
{
    static capture plain, remote_run;
    remote r = {0};
    dt_error err;
    CHECK_MSG(run_bed(&plain, NULL, &err) == 0, "%s", err.message);
    CHECK_MSG(run_bed(&remote_run, &r, &err) == 0, "%s", err.message);
    CHECK(memcmp(plain.hashes, remote_run.hashes, sizeof plain.hashes) == 0);
    CHECK(plain.kpi_values == 2 * (STEPS / KPI_EVERY + 1) && remote_run.kpi_values == plain.kpi_values);
    CHECK(memcmp(plain.kpis, remote_run.kpis, sizeof plain.kpis) == 0);
    CHECK(memcmp(plain.snapshots, remote_run.snapshots, sizeof plain.snapshots) == 0);
    int expected = 0;
    for (uint64_t s = 1; s <= STEPS; s++) expected += scheduled(s);
    CHECK_MSG(r.state_steps == expected && !r.state_expected_elsewhere && r.hash_steps == STEPS - expected,
              "the whole state asked after %d steps (the schedule has %d readers), the hash alone after %d",
              r.state_steps, expected, r.hash_steps);
    dt_test_report("%d steps: the whole state brought in after %d (KPIs every %d, checks every %d, snapshots "
                   "every %d, the last), the hash alone after %d; every hash, KPI and snapshot the plain run's",
                   STEPS, r.state_steps, KPI_EVERY, VALIDITY_EVERY, SNAPSHOT_EVERY, r.hash_steps);
}

static void an_undeclared_read_of_the_state_is_refused(void)
{
    static capture c;
    c.undeclared = true;
    remote r = {0};
    dt_error err = {0};
    CHECK(run_bed(&c, &r, &err) == -1);
    CHECK_MSG(err.code == DT_ERR_INTERNAL && strstr(err.message, "a snapshot read the state after step") &&
                  strstr(err.message, "stayed on the MPI ranks"),
              "%s", err.message);
    dt_test_report("refused: %s", err.message);
}

DT_TESTS(DT_TEST(a_stepper_that_keeps_the_state_elsewhere_gives_the_plain_run),
         DT_TEST(an_undeclared_read_of_the_state_is_refused))
