/*
** Snapshots: a run restarted from a snapshot in a fresh world continues with
** exactly the hashes of the uninterrupted run (every integrator; tangential
** history, rolling, EEPA; another thread count), and a snapshot that is not
** one of this world's is refused with its exact message, leaving the world
** untouched.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "trace/canonical.h"
#include "trace/snapshot.h"

#include <stdlib.h>
#include <zstd.h>

static const char *const integrator_label[DT_INTEGRATOR_COUNT] = {
    "explicit_euler", "symplectic_euler", "velocity_verlet"};

/* Hashes of steps 0..steps (index = step) of an uninterrupted run. */
static int reference_hashes(const dt_scene *scene, int steps, dt_state_hash *out)
{
    dt_error err;
    dt_world *w = dt_world_create(scene, NULL, &err);
    if (!w) { printf("  %s\n", err.message); return -1; }
    int rc = dt_state_hash_compute(w, &out[0]);
    for (int s = 1; s <= steps && rc == 0; s++) {
        rc = dt_world_step(w, &err);
        if (rc == 0) rc = dt_state_hash_compute(w, &out[s]);
    }
    if (rc) printf("  %s\n", err.message);
    dt_world_destroy(w);
    return rc;
}

static int run_to(dt_world *w, int step, dt_error *err)
{
    while ((int)w->step < step)
        if (dt_world_step(w, err)) return -1;
    return 0;
}

typedef struct restart_result {
    int first_difference;  /* step, or -1 */
    size_t packed, raw;
    long contacts;
    bool stats_kept;       /* the restored world's counters are the snapshot's */
} restart_result;

/* Run to `k`, snapshot, destroy; restore into a fresh world with `threads`
** workers and compare steps k..steps with the reference. */
static int restart_at(const dt_scene *scene, int steps, int k, int threads,
                      const dt_state_hash *reference, restart_result *out)
{
    dt_error err;
    dt_snapshot_buffers b = {0};
    dt_world *w = dt_world_create(scene, NULL, &err);
    if (!w || run_to(w, k, &err) || dt_snapshot_take(w, DT_SNAPSHOT_DEFAULT_LEVEL, &b, &err)) {
        printf("  %s\n", err.message);
        dt_world_destroy(w);
        return -1;
    }
    dt_bytes scratch = {0};
    out->contacts = dt_canonical_contacts(w, &scratch);
    dt_world_stats stats = w->stats;
    dt_world_destroy(w);
    out->packed = b.packed.size;
    out->raw = b.raw.size;

    dt_run_options options = {.threads = threads};
    w = dt_world_create(scene, &options, &err);
    int rc = w ? dt_world_restore_snapshot(w, b.packed.data, b.packed.size, &err) : -1;
    out->stats_kept = rc == 0 && w->stats.neighbour_builds == stats.neighbour_builds &&
                      w->stats.coulomb_slides == stats.coulomb_slides &&
                      w->stats.normal_clamps == stats.normal_clamps;
    out->first_difference = -1;
    dt_state_hash h;
    for (int s = k; rc == 0 && s <= steps; s++) {
        if (s > k) rc = dt_world_step(w, &err);
        if (rc == 0) rc = dt_state_hash_compute(w, &h);
        if (rc == 0 && h.state != reference[s].state) {
            out->first_difference = s;
            break;
        }
    }
    if (rc) printf("  %s\n", err.message);
    dt_bytes_free(&scratch);
    dt_snapshot_buffers_free(&b);
    dt_world_destroy(w);
    return rc;
}

/* Restart at each of `ks` and require the reference's hashes. */
#define CHECK_RESTARTS(scene, steps, ks, threads, label)                                   \
    do {                                                                                   \
        dt_state_hash *ref_ = calloc((size_t)(steps) + 1, sizeof *ref_);                   \
        CHECK(reference_hashes((scene), (steps), ref_) == 0);                              \
        for (size_t q_ = 0; q_ < sizeof(ks) / sizeof(ks)[0]; q_++) {                       \
            restart_result r_;                                                             \
            CHECK(restart_at((scene), (steps), (ks)[q_], (threads), ref_, &r_) == 0);      \
            CHECK_MSG(r_.first_difference < 0, "%s: restarted at %d, differs at step %d",  \
                      (label), (ks)[q_], r_.first_difference);                             \
            CHECK_MSG(r_.stats_kept, "%s: restored at %d with other counters", (label),    \
                      (ks)[q_]);                                                           \
            dt_test_report("%s: restart at %d ok to %d (%ld live contacts; snapshot %zu "  \
                           "bytes, %zu raw)", (label), (ks)[q_], (steps), r_.contacts,     \
                           r_.packed, r_.raw);                                             \
        }                                                                                  \
        free(ref_);                                                                        \
    } while (0)

static void collision_restarts_every_integrator(void)
{
    static const int ks[] = {0, 1, 2, 300, 700};
    for (int i = 0; i < DT_INTEGRATOR_COUNT; i++) {
        collision_setup setup = collision_defaults();
        setup.integrator = (dt_integrator_kind)i;
        setup.restitution = 0.1;
        setup.offset = 0.99;       /* scene B: a grazing contact builds a spring */
        dt_scene scene;
        collision_scene(&scene, &setup);
        /* start where the grazing contact is about to begin */
        scene.particles[1].position[0] = sqrt(1.0 - 0.99 * 0.99) + 2e-4;
        char label[64];
        snprintf(label, sizeof label, "scene B %s", integrator_label[i]);
        CHECK_RESTARTS(&scene, 1200, ks, 1, label);
        dt_scene_free(&scene);
    }
}

static void eepa_collision_restarts(void)
{
    static const int ks[] = {150, 400};
    collision_setup setup = collision_defaults();
    setup.model = DT_MODEL_EEPA;
    setup.restitution = 0.1;
    setup.eepa = ore_eepa(-1250.0);
    dt_scene scene;
    collision_scene(&scene, &setup);
    CHECK_RESTARTS(&scene, 900, ks, 1, "scene A EEPA F0 = -1250 N");
    dt_scene_free(&scene);
}

static void rolling_restarts_every_integrator(void)
{
    static const int ks[] = {8500, 9500};
    for (int i = 0; i < DT_INTEGRATOR_COUNT; i++) {
        dt_scene scene;
        rolling_scene(&scene, 0.1, 10.0, 0.08, (dt_integrator_kind)i);
        char label[64];
        snprintf(label, sizeof label, "scene C %s", integrator_label[i]);
        CHECK_RESTARTS(&scene, 10000, ks, 1, label);
        dt_scene_free(&scene);
    }
}

static void bed_restarts_every_integrator(void)
{
    static const int ks[] = {400, 900};
    for (int i = 0; i < DT_INTEGRATOR_COUNT; i++) {
        dt_scene scene;
        falling_bed(&scene, 300, DT_MODEL_EEPA, true, 7);
        scene.integrator = (dt_integrator_kind)i;
        char label[64];
        snprintf(label, sizeof label, "bed 300 EEPA+rolling %s", integrator_label[i]);
        CHECK_RESTARTS(&scene, 1200, ks, 1, label);
        dt_scene_free(&scene);
    }
}

static void bed_restarts_with_other_thread_count(void)
{
    static const int ks[] = {700};
    dt_scene scene;
    falling_bed(&scene, 300, DT_MODEL_HERTZ_MINDLIN, false, 11);
    CHECK_RESTARTS(&scene, 1000, ks, 2, "bed 300 Hertz-Mindlin, restored with 2 threads");
    dt_scene_free(&scene);
}

/* ---- refusals ----------------------------------------------------------- */

static size_t packed_of(const dt_bytes *raw, unsigned char **out)
{
    size_t bound = ZSTD_compressBound(raw->size);
    *out = malloc(bound);
    return ZSTD_compress(*out, bound, raw->data, raw->size, 1);
}

/* Restore `raw` (compressed here) and require `message`; the world's
** state hash must not move. */
static int refused(dt_world *w, const dt_bytes *raw, const char *message)
{
    dt_state_hash before, after;
    dt_state_hash_compute(w, &before);
    unsigned char *packed;
    size_t size = packed_of(raw, &packed);
    dt_error err = {0};
    int rc = dt_world_restore_snapshot(w, packed, size, &err);
    free(packed);
    dt_state_hash_compute(w, &after);
    if (rc == 0) { printf("  accepted, expected \"%s\"\n", message); return -1; }
    if (strcmp(err.message, message) != 0) {
        printf("  got      \"%s\"\n  expected \"%s\"\n", err.message, message);
        return -1;
    }
    if (err.code != DT_ERR_TRACE || before.state != after.state) return -1;
    return 0;
}

static void refuses_what_it_does_not_understand(void)
{
    dt_scene bed, other;
    falling_bed(&bed, 60, DT_MODEL_EEPA, true, 3);
    falling_bed(&other, 60, DT_MODEL_EEPA, true, 4);   /* other radii */
    dt_error err;
    dt_world *w = dt_world_create(&bed, NULL, &err);
    CHECK(w && run_to(w, 200, &err) == 0);
    dt_snapshot_buffers b = {0};
    CHECK(dt_snapshot_take(w, 3, &b, &err) == 0);
    dt_bytes raw = {0};
    dt_bytes_append(&raw, b.raw.data, b.raw.size);
    dt_world *fresh = dt_world_create(&bed, NULL, &err);
    dt_world *stranger = dt_world_create(&other, NULL, &err);
    CHECK(fresh && stranger);

    dt_error e = {0};
    CHECK(dt_world_restore_snapshot(fresh, "hello, world", 12, &e) < 0);
    CHECK_STR(e.message, "snapshot: not a zstd frame (12 bytes); expected a demtrace snapshot");
    CHECK(dt_world_restore_snapshot(fresh, b.packed.data, b.packed.size / 2, &e) < 0);
    CHECK_STR(e.message, "snapshot: cannot decompress: Src size is incorrect (the blob is "
                         "truncated or altered)");

    raw.data[0] = 'X';
    CHECK(refused(fresh, &raw, "snapshot: bad magic; expected a demtrace snapshot") == 0);
    raw.data[0] = 'd';
    raw.data[8] = 2;
    CHECK(refused(fresh, &raw, "snapshot: format version 2, this demtrace reads version 1") == 0);
    raw.data[8] = 1;
    raw.data[24] ^= 1;  /* particle count, header checksum now wrong */
    CHECK(refused(fresh, &raw, "snapshot: the header is corrupt (checksum mismatch)") == 0);
    raw.data[24] ^= 1;
    raw.data[500] ^= 0x10;
    CHECK(refused(fresh, &raw, "snapshot: the body is corrupt (checksum mismatch)") == 0);
    raw.data[500] ^= 0x10;
    raw.size -= 8;
    char expected[160];
    snprintf(expected, sizeof expected, "snapshot: truncated: %zu bytes, expected %zu",
             raw.size, raw.size + 8);
    CHECK(refused(fresh, &raw, expected) == 0);
    raw.size += 8;
    CHECK(refused(stranger, &raw, "snapshot: taken of another scene (particle radii, masses or "
                                  "the time step differ)") == 0);
    dt_world_destroy(stranger);

    dt_scene smaller;
    falling_bed(&smaller, 59, DT_MODEL_EEPA, true, 3);
    stranger = dt_world_create(&smaller, NULL, &err);
    CHECK(refused(stranger, &raw, "snapshot: 60 particles, the world has 59") == 0);
    dt_world_destroy(stranger);
    dt_scene_free(&smaller);

    dt_scene plain;
    falling_bed(&plain, 60, DT_MODEL_HERTZ_MINDLIN, false, 3);
    stranger = dt_world_create(&plain, NULL, &err);
    CHECK(refused(stranger, &raw, "snapshot: taken with rolling resistance and EEPA, the world "
                                  "has no rolling resistance and no EEPA") == 0);
    dt_world_destroy(stranger);
    dt_scene_free(&plain);

    /* and the intact one is accepted */
    CHECK(dt_world_restore_snapshot(fresh, b.packed.data, b.packed.size, &e) == 0);
    CHECK(fresh->step == 200);
    dt_bytes_free(&raw);
    dt_snapshot_buffers_free(&b);
    dt_world_destroy(w);
    dt_world_destroy(fresh);
    dt_scene_free(&bed);
    dt_scene_free(&other);
}

DT_TESTS(DT_TEST(collision_restarts_every_integrator), DT_TEST(eepa_collision_restarts),
         DT_TEST(rolling_restarts_every_integrator), DT_TEST(bed_restarts_every_integrator),
         DT_TEST(bed_restarts_with_other_thread_count),
         DT_TEST(refuses_what_it_does_not_understand))
