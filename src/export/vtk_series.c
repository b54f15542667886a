/*
** A run as two VTK time series (include/demtrace/vtk.h): every `every`
** steps one particle file and one wall file, and particles.pvd and
** walls.pvd listing them with their times. Two collections rather than one
** with two parts, so that ParaView shows the spheres and the walls as two
** objects, each coloured and shown on its own.
**
** Each state comes from the trace: the snapshot at or before the step,
** stepped forward. Going through the steps in order, the world is carried
** on from the previous state unless a snapshot lies in between, where
** restoring it is cheaper than stepping there (and gives the same bits).
*/
#include "demtrace/vtk.h"

#include "common/out_file.h"

#include <stdio.h>
#include <string.h>

/* The world at `step`: `*world` carried forward when no snapshot lies
** between it and `step`, else rebuilt from the trace. */
static int world_at(dt_trace *trace, int64_t run, uint64_t step, dt_world **world, dt_scene *scene,
                    dt_error *err)
{
    uint64_t snapshot = 0;
    if (*world && dt_world_step_index(*world) <= step) {
        if (dt_trace_find_snapshot(trace, run, step, &snapshot, err) < 0) return -1;
        if (snapshot <= dt_world_step_index(*world)) {
            while (dt_world_step_index(*world) < step)
                if (dt_world_step(*world, err)) return -1;
            return 0;
        }
    }
    dt_world_destroy(*world);
    dt_scene_free(scene);
    *world = dt_trace_world_at(trace, run, step, NULL, scene, err);
    return *world ? 0 : -1;
}

/* One collection file: its opening, a data set per state, its closing. */
static const char pvd_head[] = "<?xml version=\"1.0\"?>\n"
                               "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
                               "header_type=\"UInt64\">\n  <Collection>\n";
static const char pvd_tail[] = "  </Collection>\n</VTKFile>\n";

static int write_state(const dt_world *world, const char *dir, FILE *particles_pvd, FILE *walls_pvd, dt_error *err)
{
    char particles[4096], walls[4096];
    unsigned long long step = (unsigned long long)dt_world_step_index(world);
    snprintf(particles, sizeof particles, "%s/particles_%09llu.vtu", dir, step);
    snprintf(walls, sizeof walls, "%s/walls_%09llu.vtp", dir, step);
    if (dt_vtk_write_particles(world, particles, err) || dt_vtk_write_walls(world, walls, err)) return -1;
    double t = dt_world_time(world);
    fprintf(particles_pvd, "    <DataSet timestep=\"%.17g\" file=\"particles_%09llu.vtu\"/>\n", t, step);
    fprintf(walls_pvd, "    <DataSet timestep=\"%.17g\" file=\"walls_%09llu.vtp\"/>\n", t, step);
    return 0;
}

int dt_vtk_write_series(dt_trace *trace, int64_t run, uint64_t every, const char *dir,
                        dt_vtk_series_report *out, dt_error *err)
{
    dt_trace_run_info info;
    if (dt_trace_run_info_read(trace, run, &info, err)) return -1;
    run = info.id;
    uint64_t last = info.hash_rows ? info.last_hash_step : 0;
    if (info.snapshot_rows && info.last_snapshot_step > last) last = info.last_snapshot_step;
    if (every == 0) every = info.snapshot_every ? info.snapshot_every : (last ? last : 1);
    dt_trace_run_info_free(&info);
    memset(out, 0, sizeof *out);
    out->every = every;
    if (dt_make_folder(dir, err)) return -1;
    char path[2][4096];
    snprintf(path[0], sizeof path[0], "%s/particles.pvd", dir);
    snprintf(path[1], sizeof path[1], "%s/walls.pvd", dir);
    dt_out_file pvd[2];
    if (dt_out_file_open(&pvd[0], path[0], "the series", err)) return -1;
    if (dt_out_file_open(&pvd[1], path[1], "the series", err)) {
        dt_out_file_abandon(&pvd[0]);
        return -1;
    }
    for (int k = 0; k < 2; k++) fputs(pvd_head, pvd[k].f);
    dt_world *world = NULL;
    dt_scene scene;
    dt_scene_init(&scene);
    int rc = 0;
    for (uint64_t step = 0; rc == 0; step = step + every < last ? step + every : last) {
        rc = world_at(trace, run, step, &world, &scene, err);
        if (rc == 0) rc = write_state(world, dir, pvd[0].f, pvd[1].f, err);
        if (rc == 0) {
            if (out->steps++ == 0) out->first = step;
            out->last = step;
        }
        if (step == last) break;
    }
    dt_world_destroy(world);
    dt_scene_free(&scene);
    for (int k = 0; k < 2; k++) fputs(pvd_tail, pvd[k].f);
    if (rc == 0) rc = dt_out_file_commit(&pvd[0], err);
    if (rc == 0) return dt_out_file_commit(&pvd[1], err);
    dt_out_file_abandon(&pvd[0]);
    dt_out_file_abandon(&pvd[1]);
    return rc;
}
