/*
** Re-executing a recorded run (see rerun.h).
**
** A restore always starts from a freshly created world, so that nothing of
** an earlier seek (neighbour lists, force slots) can leak into the state:
** the world is then exactly what replay and resume see.
*/
#include "compare/rerun.h"

#include "engine/world_impl.h"
#include "trace/trace_internal.h"

#include <stdlib.h>
#include <string.h>

int dt_rerun_open(dt_rerun *r, dt_trace *trace, int64_t run, const dt_scene *scene, dt_error *err)
{
    memset(r, 0, sizeof *r);
    r->trace = trace;
    dt_scene_init(&r->scene);
    if (dt_trace_run_info_read(trace, run, &r->info, err)) return -1;
    if (scene) {
        if (scene->particle_count != r->info.particle_count)
            return dt_fail(err, DT_ERR_INPUT, "%s: run %lld had %d particles, the scene given has %d",
                           dt_trace_path(trace), (long long)r->info.id, r->info.particle_count,
                           scene->particle_count);
        r->use = scene;
    } else {
        if (dt_trace_load_scene(trace, &r->info, &r->scene, err)) return -1;
        r->own_scene = true;
        r->use = &r->scene;
    }
    return dt_trace_read_perturbations(trace, r->info.id, &r->perturb, &r->perturb_count, err);
}

void dt_rerun_close(dt_rerun *r)
{
    dt_world_destroy(r->world);
    if (r->own_scene) dt_scene_free(&r->scene);
    dt_trace_run_info_free(&r->info);
    free(r->perturb);
    memset(r, 0, sizeof *r);
}

uint64_t dt_rerun_last_step(const dt_rerun *r)
{
    return dt_trace_run_last_step(&r->info);
}

static int restore(dt_rerun *r, uint64_t step, dt_error *err)
{
    const char *path = dt_trace_path(r->trace);
    uint64_t snapshot;
    int found = dt_trace_find_snapshot(r->trace, r->info.id, step, &snapshot, err);
    if (found < 0) return -1;
    if (found == 0)
        return dt_fail(err, DT_ERR_TRACE, "%s: run %lld has no snapshot at or before step %llu to "
                       "re-execute from", path, (long long)r->info.id, (unsigned long long)step);
    dt_world_destroy(r->world);
    r->world = dt_world_create(r->use, &r->info.options, err);
    if (!r->world) return dt_error_prefix(err, "%s: run %lld: ", path, (long long)r->info.id);
    r->restored_from = snapshot;
    return dt_trace_restore(r->trace, r->info.id, snapshot, r->world, err);
}

int dt_rerun_step(dt_rerun *r, dt_error *err)
{
    if (dt_world_step(r->world, err))
        return dt_error_prefix(err, "%s: run %lld: re-executing: ", dt_trace_path(r->trace),
                               (long long)r->info.id);
    for (size_t k = 0; k < r->perturb_count; k++) {
        if (r->perturb[k].step != r->world->step) continue;
        if (dt_perturbation_apply(r->world, &r->perturb[k], NULL, 0, err))
            return dt_error_prefix(err, "%s: run %lld: ", dt_trace_path(r->trace),
                                   (long long)r->info.id);
    }
    return 0;
}

int dt_rerun_seek(dt_rerun *r, uint64_t step, dt_error *err)
{
    /* Stepping on is cheaper than a restore unless a later snapshot is nearer. */
    uint64_t snapshot = 0;
    int found = dt_trace_find_snapshot(r->trace, r->info.id, step, &snapshot, err);
    if (found < 0) return -1;
    bool on_the_way = r->world && r->world->step <= step && (found == 0 || r->world->step >= snapshot);
    if (!on_the_way && restore(r, step, err)) return -1;
    while (r->world->step < step)
        if (dt_rerun_step(r, err)) return -1;
    return 0;
}

int dt_rerun_hash(dt_rerun *r, dt_state_hash *out, dt_error *err)
{
    if (dt_state_hash_compute(r->world, out))
        return dt_fail(err, DT_ERR_INTERNAL, "%s: run %lld: out of memory hashing step %llu",
                       dt_trace_path(r->trace), (long long)r->info.id,
                       (unsigned long long)r->world->step);
    return 0;
}

int dt_rerun_common_snapshot(dt_rerun *a, dt_rerun *b, uint64_t step, uint64_t *found,
                             dt_error *err)
{
    /* Walk down: the last snapshot of a at or before `step`, then b's at or
    ** before that, until they meet. Each round moves strictly down. */
    uint64_t at = step;
    for (;;) {
        uint64_t sa, sb;
        int fa = dt_trace_find_snapshot(a->trace, a->info.id, at, &sa, err);
        if (fa <= 0) return fa;
        int fb = dt_trace_find_snapshot(b->trace, b->info.id, sa, &sb, err);
        if (fb <= 0) return fb;
        if (sa == sb) {
            *found = sa;
            return 1;
        }
        at = sb;
    }
}

static int decode_step(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    (void)context;
    (void)err;
    *(uint64_t *)item = dt_store_u64(sqlite3_column_int64(st, 0));
    return 0;
}

int dt_rerun_snapshot_steps(dt_rerun *r, uint64_t **steps, size_t *count, dt_error *err)
{
    dt_store *s = &r->trace->store;
    *steps = NULL;
    *count = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT step FROM snapshots WHERE run = ?1 ORDER BY step", err))
        return -1;
    const char *doing = "listing the snapshots";
    int row = dt_store_query(s, st, doing, err, "i", r->info.id);
    void *list;
    if (dt_store_collect(s, st, row, doing, sizeof(uint64_t), decode_step, NULL, NULL, &list, count, err))
        return -1;
    *steps = list;
    return 0;
}

int dt_rerun_next_common_snapshot(dt_rerun *a, dt_rerun *b, uint64_t step, uint64_t *found,
                                  dt_error *err)
{
    uint64_t *sa = NULL, *sb = NULL;
    size_t na = 0, nb = 0;
    int result = -1;
    if (dt_rerun_snapshot_steps(a, &sa, &na, err) == 0 && dt_rerun_snapshot_steps(b, &sb, &nb, err) == 0) {
        result = 0;
        for (size_t ka = 0, kb = 0; ka < na && kb < nb;) {
            if (sa[ka] < sb[kb]) ka++;
            else if (sb[kb] < sa[ka]) kb++;
            else if (sa[ka] < step) ka++, kb++;
            else { *found = sa[ka]; result = 1; break; }
        }
    }
    free(sa);
    free(sb);
    return result;
}

int dt_rerun_restore_at(dt_rerun *r, uint64_t step, dt_error *err)
{
    if (restore(r, step, err)) return -1;
    if (r->restored_from != step)
        return dt_fail(err, DT_ERR_TRACE, "%s: run %lld has no snapshot at step %llu",
                       dt_trace_path(r->trace), (long long)r->info.id, (unsigned long long)step);
    return 0;
}
