/*
** demtrace export: a recorded state for other tools, as CSV (exact doubles,
** for another code) or XML VTK (for ParaView), one step or a time series.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/trace.h"
#include "demtrace/vtk.h"

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_export_usage[] =
    "usage: demtrace export TRACE.db --step STEP --output STATE.csv [--run N]\n"
    "       demtrace export TRACE.db --step STEP --vtk STATE.vtu [--no-contacts] [--run N]\n"
    "       demtrace export TRACE.db --vtk-series DIR [--every K] [--no-contacts] [--run N]\n"
    "\n"
    "Writes the state at STEP (re-executed from the snapshot at or before it;\n"
    "a step after the run's last recorded one is refused).\n"
    "  --output FILE.csv   id,x [m],y [m],z [m],vx [m/s],...,wz [rad/s],radius [m]\n"
    "                      (exact doubles); - is standard output (the CSV alone)\n"
    "  --vtk FILE.vtu      the spheres for ParaView (points with radius, mass,\n"
    "                      velocity, speed, angular_velocity, force, material,\n"
    "                      contact_count; binary, zlib-compressed), the walls\n"
    "                      as polygons in FILE-walls.vtp and the contact network\n"
    "                      in FILE-contacts.vtp beside it: a line per live\n"
    "                      contact with its normal_force [N],\n"
    "                      elastic_normal_force [N], tangential_force [N],\n"
    "                      force [N], normal and overlap [m]\n"
    "  --vtk-series DIR    the same every K steps (default: the run's snapshot\n"
    "                      interval) and at the last step, with DIR/particles.pvd,\n"
    "                      DIR/walls.pvd and DIR/contacts.pvd to open in ParaView\n"
    "                      as time series\n"
    "  --no-contacts       leave the contact network out, and its cost: its forces\n"
    "                      are those of the step that made the state, so with it\n"
    "                      STEP is reached by stepping from STEP - 1, never by\n"
    "                      restoring a snapshot at STEP (up to a snapshot\n"
    "                      interval of steps more)\n"
    "Infinite planes are drawn as squares covering the state's extent\n"
    "(docs/figures.md).\n"
    "\n"
    "examples:\n"
    "  demtrace export a.db --step 1200 --output a-1200.csv\n"
    "  demtrace export D-drawdown-reduced.db --vtk-series vtk --every 5000\n";

/* FILE.vtu -> FILE-SUFFIX.vtp (any other name: NAME-SUFFIX.vtp) */
static void beside_path(const char *vtu, const char *suffix, char *out, size_t size)
{
    size_t n = strlen(vtu);
    if (n > 4 && strcmp(vtu + n - 4, ".vtu") == 0) n -= 4;
    snprintf(out, size, "%.*s-%s.vtp", (int)n, vtu, suffix);
}

static int one_step(dt_trace *trace, int run, int step, const char *csv, const char *vtu, bool no_contacts,
                    dt_error *err)
{
    dt_scene scene;
    dt_contact_forces contacts = {0};
    bool network = vtu && !no_contacts;
    dt_world *world = network ? dt_trace_world_with_contacts(trace, run, (uint64_t)step, NULL, &scene, &contacts, err)
                              : dt_trace_world_at(trace, run, (uint64_t)step, NULL, &scene, err);
    if (!world) {
        dt_contact_forces_free(&contacts);
        return -1;
    }
    char walls[4096] = "", network_path[4096] = "";
    int rc = 0;
    if (csv) {
        rc = dt_trace_export_csv(world, csv, err);
    } else {
        beside_path(vtu, "walls", walls, sizeof walls);
        beside_path(vtu, "contacts", network_path, sizeof network_path);
        rc = dt_vtk_write_particles(world, vtu, err);
        if (rc == 0) rc = dt_vtk_write_walls(world, walls, err);
        if (rc == 0 && network) rc = dt_vtk_write_contacts(world, &contacts, network_path, err);
    }
    /* on standard output the CSV stands alone */
    if (rc == 0 && !(csv && strcmp(csv, "-") == 0)) {
        printf("%s: %d particles at step %d (t = %.9g s)", csv ? csv : vtu, dt_world_particle_count(world), step,
               dt_world_time(world));
        if (vtu) printf("; walls in %s", walls);
        if (network) printf("; %d contacts in %s", contacts.count, network_path);
        putchar('\n');
    }
    dt_world_destroy(world);
    dt_scene_free(&scene);
    dt_contact_forces_free(&contacts);
    return rc;
}

int dt_cmd_export(int argc, char **argv)
{
    int run = 0, step = -1, every = 0;
    bool no_contacts = false;
    const char *csv = NULL, *vtu = NULL, *series = NULL;
    const dt_arg table[] = {
        {"--run", DT_ARG_COUNT, &run, 1},           {"--step", DT_ARG_COUNT, &step, 0},
        {"--output", DT_ARG_STRING, &csv, 0},       {"--vtk", DT_ARG_STRING, &vtu, 0},
        {"--vtk-series", DT_ARG_STRING, &series, 0}, {"--every", DT_ARG_COUNT, &every, 1},
        {"--no-contacts", DT_ARG_FLAG, &no_contacts, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("export", dt_cmd_export_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("export", &err);
    int outputs = (csv != NULL) + (vtu != NULL) + (series != NULL);
    if (positional_count != 1 || outputs != 1 || (series ? step >= 0 : step < 0) || (every && !series) ||
        (no_contacts && csv))
        return dt_args_expected("export", "a trace and one of --step STEP --output FILE.csv, --step STEP "
                                           "--vtk FILE.vtu [--no-contacts], or --vtk-series DIR [--every K] "
                                           "[--no-contacts]");
    if (vtu && strcmp(vtu, "-") == 0) {
        fputs("demtrace export: --vtk writes several files (the spheres, FILE-walls.vtp and FILE-contacts.vtp); "
              "expected a file name, not -\n", stderr);
        return 2;
    }
    dt_trace *trace = dt_trace_open(positional[0], &err);
    if (!trace) return dt_cli_report("export", &err);
    int rc;
    if (series) {
        dt_vtk_series_report report;
        dt_vtk_series_options options = {.every = (uint64_t)every, .no_contacts = no_contacts};
        rc = dt_vtk_write_series(trace, run, &options, series, &report, &err);
        if (rc == 0)
            printf("%s/particles.pvd, walls.pvd%s: %d states, steps %llu to %llu every %llu\n", series,
                   no_contacts ? "" : ", contacts.pvd", report.steps, (unsigned long long)report.first,
                   (unsigned long long)report.last, (unsigned long long)report.every);
    } else {
        rc = one_step(trace, run, step, csv, vtu, no_contacts, &err);
    }
    dt_trace_close(trace);
    return rc ? dt_cli_report("export", &err) : 0;
}
