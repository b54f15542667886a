/*
** A run as VTK time series (include/demtrace/vtk.h): every `every` steps
** one particle file, one wall file and (unless left out) one contact file,
** and particles.pvd, walls.pvd and contacts.pvd listing them with their
** times. One collection per kind rather than one with several parts, so
** that ParaView shows the spheres, the walls and the contact network as
** separate objects, each coloured and shown on its own.
**
** Each state comes from the trace: the snapshot at or before the step,
** stepped forward. Going through the steps in order, the world is carried
** on from the previous state unless a snapshot lies in between, where
** restoring it is cheaper than stepping there (and gives the same bits).
** The contact network is the force evaluation that made the state, which
** no snapshot holds: each state's last step is taken with its contacts
** kept (dt_world_step_with_contacts), so the world is carried on to the
** step before, and a snapshot at the state's own step is stepped to rather
** than restored.
*/
#include "demtrace/vtk.h"

#include "common/out_file.h"

#include <stdio.h>
#include <string.h>

/* The world at `step`: `*world` carried forward when no snapshot lies
** between it and `target` (step, or step - 1 with contacts), else rebuilt
** from the trace; with contacts, the last step keeps them. */
static int world_at(dt_trace *trace, int64_t run, uint64_t step, dt_world **world, dt_scene *scene,
                    dt_contact_forces *contacts, dt_error *err)
{
    uint64_t target = contacts && step > 0 ? step - 1 : step, snapshot = 0;
    if (*world && dt_world_step_index(*world) <= target && (contacts == NULL || step > 0)) {
        if (dt_trace_find_snapshot(trace, run, target, &snapshot, err) < 0) return -1;
        if (snapshot <= dt_world_step_index(*world)) {
            while (dt_world_step_index(*world) < target)
                if (dt_world_step(*world, err)) return -1;
            return contacts ? dt_world_step_with_contacts(*world, contacts, err) : 0;
        }
    }
    dt_world_destroy(*world);
    dt_scene_free(scene);
    *world = contacts ? dt_trace_world_with_contacts(trace, run, step, NULL, scene, contacts, err)
                      : dt_trace_world_at(trace, run, step, NULL, scene, err);
    return *world ? 0 : -1;
}

/* One collection file: its opening, a data set per state, its closing. */
static const char pvd_head[] = "<?xml version=\"1.0\"?>\n"
                               "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
                               "header_type=\"UInt64\">\n  <Collection>\n";
static const char pvd_tail[] = "  </Collection>\n</VTKFile>\n";

/* The kinds of file, in the order of the collections. */
enum { PARTICLES, WALLS, CONTACTS, KINDS };
static const char *const kind_name[KINDS] = {"particles", "walls", "contacts"};
static const char *const kind_extension[KINDS] = {"vtu", "vtp", "vtp"};

static int write_state(const dt_world *world, const dt_contact_forces *contacts, const char *dir, dt_out_file *pvd,
                       dt_error *err)
{
    char path[KINDS][4096];
    unsigned long long step = (unsigned long long)dt_world_step_index(world);
    int kinds = contacts ? KINDS : CONTACTS;
    for (int k = 0; k < kinds; k++)
        snprintf(path[k], sizeof path[k], "%s/%s_%09llu.%s", dir, kind_name[k], step, kind_extension[k]);
    if (dt_vtk_write_particles(world, path[PARTICLES], err) || dt_vtk_write_walls(world, path[WALLS], err) ||
        (contacts && dt_vtk_write_contacts(world, contacts, path[CONTACTS], err)))
        return -1;
    double t = dt_world_time(world);
    for (int k = 0; k < kinds; k++)
        fprintf(pvd[k].f, "    <DataSet timestep=\"%.17g\" file=\"%s_%09llu.%s\"/>\n", t, kind_name[k], step,
                kind_extension[k]);
    return 0;
}

int dt_vtk_write_series(dt_trace *trace, int64_t run, const dt_vtk_series_options *options, const char *dir,
                        dt_vtk_series_report *out, dt_error *err)
{
    dt_trace_run_info info;
    if (dt_trace_run_info_read(trace, run, &info, err)) return -1;
    run = info.id;
    uint64_t last = info.hash_rows ? info.last_hash_step : 0;
    if (info.snapshot_rows && info.last_snapshot_step > last) last = info.last_snapshot_step;
    uint64_t every = options->every;
    if (every == 0) every = info.snapshot_every ? info.snapshot_every : (last ? last : 1);
    dt_trace_run_info_free(&info);
    memset(out, 0, sizeof *out);
    out->every = every;
    if (dt_make_folder(dir, err)) return -1;
    const int kinds = options->no_contacts ? CONTACTS : KINDS;
    dt_out_file pvd[KINDS];
    int opened = 0;
    for (; opened < kinds; opened++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s.pvd", dir, kind_name[opened]);
        if (dt_out_file_open(&pvd[opened], path, "the series", err)) break;
        fputs(pvd_head, pvd[opened].f);
    }
    dt_world *world = NULL;
    dt_scene scene;
    dt_scene_init(&scene);
    dt_contact_forces forces = {0}, *contacts = options->no_contacts ? NULL : &forces;
    int rc = opened == kinds ? 0 : -1;
    for (uint64_t step = 0; rc == 0; step = step + every < last ? step + every : last) {
        rc = world_at(trace, run, step, &world, &scene, contacts, err);
        if (rc == 0) rc = write_state(world, contacts, dir, pvd, err);
        if (rc == 0) {
            if (out->steps++ == 0) out->first = step;
            out->last = step;
            out->contacts += contacts ? (uint64_t)forces.count : 0;
        }
        if (step == last) break;
    }
    dt_world_destroy(world);
    dt_scene_free(&scene);
    dt_contact_forces_free(&forces);
    for (int k = 0; k < opened; k++) {
        if (rc == 0) fputs(pvd_tail, pvd[k].f);
        if (rc == 0) rc = dt_out_file_commit(&pvd[k], err);
        else dt_out_file_abandon(&pvd[k]);
    }
    return rc;
}
