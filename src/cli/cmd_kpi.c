/*
** demtrace kpi: the draw-down's measurements for any state, so that the same
** post-processing applies to a demtrace run at any step and to positions
** from another code.
**
**   demtrace kpi TRACE.db --step N [--run R]
**   demtrace kpi --positions FILE --scene SCENE.json
**
** A measurement that cannot be made in that state (no heap yet) is said on
** stderr and the others are still printed.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/summary.h"
#include "demtrace/kpi.h"
#include "demtrace/positions.h"
#include "demtrace/scene.h"
#include "demtrace/trace.h"
#include "run/drawdown_kpis.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_kpi_usage[] =
    "usage: demtrace kpi TRACE.db --step STEP [--run N] [--image]\n"
    "       demtrace kpi --positions FILE --scene SCENE.json [--image]\n"
    "\n"
    "Measures the draw-down KPIs of a state: mass below the floor, bulk density,\n"
    "voidage and kinetic energy density in the bulk bins, and the top and bottom\n"
    "angles of repose (grid-image method), left, right and mean. The state is a\n"
    "step of a trace (re-executed from the snapshot at or before it) or a\n"
    "positions file (x,y,z,radius: no velocities, so the kinetic energy is 0),\n"
    "measured with the geometry and density of a draw-down scene. --image prints\n"
    "the binary images with their edge points.\n"
    "\n"
    "examples:\n"
    "  demtrace kpi D-drawdown-pellets.db --step 400000 --image\n"
    "  demtrace kpi --positions liggghts-final.csv --scene scenes/D-drawdown-pellets.json\n";

typedef struct kpi_args {
    int step, run;
    const char *positions, *scene;
    bool image;
} kpi_args;

static void print_images(const dt_drawdown_def *def, const dt_state_view *view)
{
    dt_drawdown_regions regions = dt_drawdown_regions_of(def);
    const unsigned flags[2] = {DT_KPI_REPOSE_TOP, DT_KPI_REPOSE_BOTTOM};
    for (int a = 0; a < 2; a++) {
        dt_drawdown_kpis k;
        dt_error err;
        if (dt_measure_drawdown(view, &regions, flags[a], &k, &err) == 0) {
            const dt_repose_result *r = a == 0 ? &k.top : &k.bottom;
            for (int s = 0; s < 2; s++) {
                char *text = dt_repose_render(&r->sides[s]);
                printf("\n%s angle, %s side (%.2f deg; '#' heap, 'o' detached, 'E' edge points):\n%s",
                       r->params.name, s == 0 ? "left" : "right", r->sides[s].angle_deg, text ? text : "");
                free(text);
            }
        }
        dt_drawdown_kpis_free(&k);
    }
}

/* Every KPI group on its own, so one that cannot be measured does not hide
** the others. */
static void measure_all(const dt_drawdown_def *def, const dt_state_view *view, const dt_world *world,
                        int64_t step, double time, bool image)
{
    dt_output out = dt_summary_output();
    const unsigned groups[] = {DT_KPI_MASS_LOWER, DT_KPI_BULK, DT_KPI_REPOSE_TOP, DT_KPI_REPOSE_BOTTOM};
    for (int g = 0; g < 4; g++) {
        dt_error err = {0};
        if (dt_drawdown_report_state(def, view, world, step, time, groups[g], "state", &out, &err))
            fprintf(stderr, "demtrace kpi: %s\n", err.message);
    }
    if (image) print_images(def, view);
}

/* The run's scene is read first: a trace of another scene is refused before
** anything is re-executed, naming the run by its id (--run 0 is the last). */
static int from_trace(const char *path, const kpi_args *args, dt_error *err)
{
    dt_trace *trace = dt_trace_open(path, err);
    if (!trace) return -1;
    dt_trace_run_info info = {0};
    dt_scene scene, unused;
    dt_scene_init(&scene);
    dt_scene_init(&unused);
    int rc = dt_trace_run_info_read(trace, args->run, &info, err);
    if (rc == 0) rc = dt_trace_load_scene(trace, &info, &scene, err);
    if (rc == 0 && !scene.drawdown.present)
        rc = dt_fail(err, DT_ERR_INPUT, "%s: run %lld: scene \"%s\" is not a draw-down; expected a trace of scene D",
                     path, (long long)info.id, scene.name);
    dt_world *world = rc == 0 ? dt_trace_world_at(trace, info.id, (uint64_t)args->step, &scene, &unused, err) : NULL;
    if (world) {
        printf("%s, step %d (t = %.6g s):\n", path, args->step, dt_world_time(world));
        dt_state_view view = dt_world_state_view(world);
        measure_all(&scene.drawdown, &view, world, args->step, dt_world_time(world), args->image);
        dt_world_destroy(world);
    } else {
        rc = -1;
    }
    dt_scene_free(&unused);
    dt_scene_free(&scene);
    dt_trace_run_info_free(&info);
    dt_trace_close(trace);
    return rc;
}

static int from_positions(const kpi_args *args, dt_error *err)
{
    dt_scene scene;
    dt_scene_init(&scene);
    double *xyzr = NULL;
    int count = 0, rc = -1;
    if (dt_scene_load(args->scene, NULL, 0, NULL, &scene, err) == 0 &&
        dt_positions_read(args->positions, &xyzr, &count, err) == 0) {
        if (!scene.drawdown.present || scene.particle_count == 0) {
            dt_fail(err, DT_ERR_INPUT, "%s: expected a draw-down scene with particles (for the geometry and "
                    "the density)", args->scene);
        } else {
            size_t n = (size_t)count;
            double *soa = malloc(sizeof(double) * 4 * (n ? n : 1));
            if (!soa) {
                dt_fail(err, DT_ERR_INTERNAL, "out of memory for %d particles", count);
            } else {
                for (size_t k = 0; k < n; k++)
                    for (int c = 0; c < 4; c++) soa[c * n + k] = xyzr[4 * k + (size_t)c];
                dt_state_view view = {.count = count, .px = soa, .py = soa + n, .pz = soa + 2 * n,
                                      .radius = soa + 3 * n,
                                      .density = scene.materials[scene.particles[0].material].density};
                printf("%s (%d particles), measured as %s:\n", args->positions, count, scene.name);
                measure_all(&scene.drawdown, &view, NULL, -1, 0.0, args->image);
                free(soa);
                rc = 0;
            }
        }
    }
    free(xyzr);
    dt_scene_free(&scene);
    return rc;
}

int dt_cmd_kpi(int argc, char **argv)
{
    kpi_args args = {.step = -1};
    const dt_arg table[] = {
        {"--step", DT_ARG_COUNT, &args.step, 0},      {"--run", DT_ARG_COUNT, &args.run, 1},
        {"--positions", DT_ARG_STRING, &args.positions, 0}, {"--scene", DT_ARG_STRING, &args.scene, 0},
        {"--image", DT_ARG_FLAG, &args.image, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("kpi", dt_cmd_kpi_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("kpi", &err);
    int rc;
    if (positional_count == 1 && !args.positions && !args.scene) {
        if (args.step < 0) {
            fputs("demtrace kpi: --step: expected the step to measure; see demtrace kpi --help\n", stderr);
            return 2;
        }
        rc = from_trace(positional[0], &args, &err);
    } else if (positional_count == 0 && args.positions && args.scene) {
        rc = from_positions(&args, &err);
    } else {
        return dt_args_expected("kpi", "a trace and --step, or --positions and --scene");
    }
    return rc ? dt_cli_report("kpi", &err) : 0;
}
