/*
** Helpers shared by the trace tests: a temporary folder, a file's digest
** (to prove a refused file was not changed), recording a run into a trace
** through the real run loop, and the small scenes the tests record.
*/
#ifndef DT_TEST_TRACE_UTIL_H
#define DT_TEST_TRACE_UTIL_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <xxhash.h>

#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "trace/canonical.h"

/* dir/name in a fresh folder under $TMPDIR (or /tmp); static buffer per call site. */
static inline const char *tmp_dir(void)
{
    static char dir[512];
    if (dir[0]) return dir;
    const char *base = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/demtrace-trace-XXXXXX", base && base[0] ? base : "/tmp");
    if (!mkdtemp(dir)) dir[0] = '\0';
    return dir;
}

static inline void tmp_path(char *out, size_t size, const char *name)
{
    snprintf(out, size, "%s/%s", tmp_dir(), name);
    char side[2048];
    unlink(out);
    snprintf(side, sizeof side, "%s-wal", out);
    unlink(side);
    snprintf(side, sizeof side, "%s-shm", out);
    unlink(side);
}

/* XXH3-64 of a file's bytes, and its size; 0 and size 0 when missing. */
static inline uint64_t file_digest(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    *size = 0;
    if (!f) return 0;
    XXH3_state_t *s = XXH3_createState();
    XXH3_64bits_reset(s);
    char buffer[65536];
    size_t n;
    while ((n = fread(buffer, 1, sizeof buffer, f)) > 0) {
        XXH3_64bits_update(s, buffer, n);
        *size += (long)n;
    }
    fclose(f);
    uint64_t h = XXH3_64bits_digest(s);
    XXH3_freeState(s);
    return h;
}

static inline long file_size(const char *path)
{
    long size;
    file_digest(path, &size);
    return size;
}

/* Run `scene` for `steps` steps (0: its duration) with the run loop into
** `out`; returns dt_run_world's status. */
static inline int run_into(const dt_scene *scene, const dt_run_options *options, dt_output *out,
                    uint64_t steps, dt_error *err)
{
    dt_world *w = dt_world_create(scene, options, err);
    if (!w) return -1;
    dt_run_identity id = {.scene = scene, .options = w->options, .command_line = "test"};
    dt_run_control control = {.stop_after_step = steps, .quiet = true};
    int rc = dt_run_world(w, &id, out, &control, err);
    dt_world_destroy(w);
    return rc;
}

/* A trace of `scene` at `path` (overwritten). */
static inline int record(const char *path, const dt_scene *scene, const dt_trace_options *o,
                  uint64_t steps, dt_error *err)
{
    dt_trace_output *t = dt_trace_output_open(path, o, true, err);
    if (!t) return -1;
    dt_output out = dt_trace_output_make(t);
    int rc = run_into(scene, NULL, &out, steps, err);
    dt_trace_output_close(t);
    return rc;
}

/* Hashes of steps 0..steps of an uninterrupted run without any trace. */
static inline int plain_hashes(const dt_scene *scene, uint64_t steps, dt_state_hash *out)
{
    dt_error err;
    dt_world *w = dt_world_create(scene, NULL, &err);
    if (!w) return -1;
    int rc = dt_state_hash_compute(w, &out[0]);
    for (uint64_t s = 1; s <= steps && rc == 0; s++) {
        rc = dt_world_step(w, &err);
        if (rc == 0) rc = dt_state_hash_compute(w, &out[s]);
    }
    dt_world_destroy(w);
    return rc;
}

/* Scene B (grazing, tangential spring) starting just before contact, with
** two KPIs sampled every 10 steps. */
static inline void scene_b(dt_scene *scene, dt_integrator_kind integrator)
{
    collision_setup setup = collision_defaults();
    setup.integrator = integrator;
    setup.restitution = 0.1;
    setup.offset = 0.99;
    collision_scene(scene, &setup);
    scene->particles[1].position[0] = sqrt(1.0 - 0.99 * 0.99) + 2e-4;
    scene->output.kpi_every = 10;
    scene->output.kpi_count = 2;
    strcpy(scene->output.kpis[0], "contact.overlap_ratio");
    strcpy(scene->output.kpis[1], "contact.tangential_spring");
}

#endif
