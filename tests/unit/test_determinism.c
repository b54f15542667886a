/*
** The determinism contract: in deterministic mode the state hash after
** every step is the same for 1, 2, 3, 4 and 8 threads (more threads than
** cores included); the non-deterministic mode is allowed to differ.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "trace/canonical.h"

#include <math.h>
#include <stdlib.h>

/* Hashes of every step of a run, into hashes[steps]. */
static int run_hashes(const dt_scene *scene, int threads, bool nondeterministic, int steps,
                      dt_state_hash *hashes)
{
    dt_run_options options = {.threads = threads, .nondeterministic = nondeterministic};
    dt_error err;
    dt_world *w = dt_world_create(scene, &options, &err);
    if (!w) { printf("  %s\n", err.message); return -1; }
    int rc = 0;
    for (int s = 0; s < steps && rc == 0; s++) {
        rc = dt_world_step(w, &err);
        if (rc == 0) rc = dt_state_hash_compute(w, &hashes[s]);
    }
    if (rc) printf("  %s\n", err.message);
    dt_world_destroy(w);
    return rc;
}

static int first_difference(const dt_state_hash *a, const dt_state_hash *b, int steps)
{
    for (int s = 0; s < steps; s++)
        if (a[s].state != b[s].state) return s;
    return -1;
}

static void check_threads(dt_scene *scene, int steps, const char *label)
{
    const int threads[] = {2, 3, 4, 8};
    dt_state_hash *reference = calloc((size_t)steps, sizeof *reference);
    dt_state_hash *other = calloc((size_t)steps, sizeof *other);
    CHECK(run_hashes(scene, 1, false, steps, reference) == 0);
    for (int t = 0; t < 4; t++) {
        CHECK(run_hashes(scene, threads[t], false, steps, other) == 0);
        int diff = first_difference(reference, other, steps);
        CHECK_MSG(diff < 0, "%s: %d threads differ from 1 thread first at step %d", label, threads[t], diff + 1);
    }
    dt_test_report("%s: %d steps, hashes equal for 1, 2, 3, 4, 8 threads (last %016llx)", label, steps,
                   (unsigned long long)reference[steps - 1].state);
    free(reference);
    free(other);
}

static void scene_a_hashes_equal_across_threads(void)
{
    dt_scene scene;
    collision_setup s = collision_defaults();
    s.restitution = 0.1;
    collision_scene(&scene, &s);
    check_threads(&scene, 1500, "scene A");
    dt_scene_free(&scene);
}

static void scene_b_hashes_equal_across_threads(void)
{
    dt_scene scene;
    collision_setup s = collision_defaults();
    s.offset = 0.99;
    s.friction = 0.3;
    collision_scene(&scene, &s);
    check_threads(&scene, 1500, "scene B");
    dt_scene_free(&scene);
}

static void scene_c_hashes_equal_across_threads(void)
{
    dt_scene scene;
    rolling_scene(&scene, 0.1, 10.0, 0.01, DT_INTEGRATOR_VELOCITY_VERLET);
    check_threads(&scene, 3000, "scene C");
    dt_scene_free(&scene);
}

static void bed_hertz_rolling_hashes_equal_across_threads(void)
{
    dt_scene scene;
    falling_bed(&scene, 3000, DT_MODEL_HERTZ_MINDLIN, true, 7);
    check_threads(&scene, 300, "3000-particle bed, Hertz-Mindlin + rolling");
    dt_scene_free(&scene);
}

static void bed_eepa_hashes_equal_across_threads(void)
{
    dt_scene scene;
    falling_bed(&scene, 2000, DT_MODEL_EEPA, false, 11);
    check_threads(&scene, 300, "2000-particle bed, EEPA");
    dt_scene_free(&scene);
}

/* The atomic accumulation adds in schedule order. With one thread that
** order happens to be the canonical one (pairs sorted by (i, j), then the
** walls); with two, a particle whose contacts fall in both workers' ranges
** gets the second worker's early pairs before the first worker's late ones,
** so the bits part as soon as such a particle has contacts. */
static void nondeterministic_mode_differs(void)
{
    dt_scene scene;
    falling_bed(&scene, 3000, DT_MODEL_HERTZ_MINDLIN, false, 5);
    /* squeeze the lattice so that every particle starts with several contacts */
    for (int k = 0; k < scene.particle_count; k++)
        for (int c = 0; c < 3; c++) scene.particles[k].position[c] *= 0.9;
    int steps = 400;
    dt_state_hash *det = calloc((size_t)steps, sizeof *det), *nondet = calloc((size_t)steps, sizeof *nondet);
    CHECK(run_hashes(&scene, 1, false, steps, det) == 0);
    CHECK(run_hashes(&scene, 2, true, steps, nondet) == 0);
    int diff = first_difference(det, nondet, steps);
    dt_test_report("non-deterministic, 2 threads: first differs from deterministic at step %d of %d", diff + 1,
                   steps);
    CHECK(diff >= 0);
    free(det);
    free(nondet);
    dt_scene_free(&scene);
}

/* The trace's counters count what happened: scene B's grazing contact,
** stepped here, slides on its Coulomb limit (|S| = mu_s F_n^elastic after
** the step) and, with the clamp and e = 0.1, has its total normal force
** held at 0 while the elastic force is still positive. Counting those
** steps from the contact's state gives the counters' values, and the
** counters are the same for 1, 2 and 3 threads. */
static void counters_count_slides_and_clamps(void)
{
    collision_setup s = collision_defaults();
    s.offset = 0.99;
    s.friction = 0.3;
    s.restitution = 0.1;
    s.clamp_normal_force = true;
    dt_scene scene;
    collision_scene(&scene, &s);
    scene.duration = 0.6;  /* the spheres meet at 0.43 s and part 0.07 s later */
    uint64_t slides[3] = {0}, clamps[3] = {0}, seen_slides = 0, seen_clamps = 0;
    for (int t = 0; t < 3; t++) {
        dt_run_options options = {.threads = t + 1};
        dt_error err;
        dt_world *w = dt_world_create(&scene, &options, &err);
        CHECK_MSG(w != NULL, "%s", w ? "" : err.message);
        if (!w) break;
        for (int k = 0; k < 12000; k++) {
            CHECK(dt_world_step(w, &err) == 0);
            if (t > 0 || w->pp.count == 0 || !w->pp.touching[0]) continue;
            const double *S = &w->pp.spring[0];
            double limit = s.friction * w->pp.fn_elastic[0];
            seen_slides += fabs(sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]) - limit) <= 1e-12 * limit;
            seen_clamps += w->pp.fn_total[0] == 0.0 && w->pp.fn_elastic[0] > 0.0;
        }
        slides[t] = w->stats.coulomb_slides;
        clamps[t] = w->stats.normal_clamps;
        dt_world_destroy(w);
    }
    dt_test_report("scene B, mu_s 0.3, clamped: %llu slides and %llu clamps counted in the state, "
                   "counters %llu / %llu / %llu slides and %llu / %llu / %llu clamps for 1 / 2 / 3 threads",
                   (unsigned long long)seen_slides, (unsigned long long)seen_clamps,
                   (unsigned long long)slides[0], (unsigned long long)slides[1], (unsigned long long)slides[2],
                   (unsigned long long)clamps[0], (unsigned long long)clamps[1], (unsigned long long)clamps[2]);
    CHECK(seen_slides > 100 && seen_clamps > 10);
    for (int t = 0; t < 3; t++) CHECK(slides[t] == seen_slides && clamps[t] == seen_clamps);
    dt_scene_free(&scene);
}

DT_TESTS(DT_TEST(counters_count_slides_and_clamps), DT_TEST(scene_a_hashes_equal_across_threads), DT_TEST(scene_b_hashes_equal_across_threads),
         DT_TEST(scene_c_hashes_equal_across_threads), DT_TEST(bed_hertz_rolling_hashes_equal_across_threads),
         DT_TEST(bed_eepa_hashes_equal_across_threads), DT_TEST(nondeterministic_mode_differs))
