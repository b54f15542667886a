/*
** A run as a VTK time series (include/demtrace/vtk.h): every `every` steps
** one particle file and one wall file, and series.pvd listing them with
** their times, which ParaView opens as one animated data set.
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

static int write_state(const dt_world *world, const char *dir, FILE *pvd, dt_error *err)
{
    char particles[4096], walls[4096];
    unsigned long long step = (unsigned long long)dt_world_step_index(world);
    snprintf(particles, sizeof particles, "%s/particles_%09llu.vtu", dir, step);
    snprintf(walls, sizeof walls, "%s/walls_%09llu.vtp", dir, step);
    if (dt_vtk_write_particles(world, particles, err) || dt_vtk_write_walls(world, walls, err)) return -1;
    double t = dt_world_time(world);
    fprintf(pvd, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"particles_%09llu.vtu\"/>\n"
                 "    <DataSet timestep=\"%.17g\" group=\"\" part=\"1\" file=\"walls_%09llu.vtp\"/>\n",
            t, step, t, step);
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
    char pvd_path[4096];
    snprintf(pvd_path, sizeof pvd_path, "%s/series.pvd", dir);
    dt_out_file pvd_file;
    if (dt_out_file_open(&pvd_file, pvd_path, "the series", err)) return -1;
    FILE *pvd = pvd_file.f;
    fputs("<?xml version=\"1.0\"?>\n"
          "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
          "  <Collection>\n", pvd);
    dt_world *world = NULL;
    dt_scene scene;
    dt_scene_init(&scene);
    int rc = 0;
    for (uint64_t step = 0; rc == 0; step = step + every < last ? step + every : last) {
        rc = world_at(trace, run, step, &world, &scene, err);
        if (rc == 0) rc = write_state(world, dir, pvd, err);
        if (rc == 0) {
            if (out->steps++ == 0) out->first = step;
            out->last = step;
        }
        if (step == last) break;
    }
    dt_world_destroy(world);
    dt_scene_free(&scene);
    fputs("  </Collection>\n</VTKFile>\n", pvd);
    if (rc == 0) return dt_out_file_commit(&pvd_file, err);
    dt_out_file_abandon(&pvd_file);
    return rc;
}
