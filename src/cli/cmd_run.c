/*
** demtrace run: load a scene (with its case and overrides), build the world,
** run it to the end, and write the outputs.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "cli/summary.h"
#include "common/clock.h"
#include "demtrace/perturb.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/scene.h"
#include "demtrace/world.h"
#include "parallel/parallel.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_run_usage[] =
    "usage: demtrace run SCENE.json [options]\n"
    "\n"
    "Runs a scene to its duration and writes its KPI time series. SCENE.json\n"
    "may be - for standard input (not with --all-cases).\n"
    "\n"
    "options:\n"
    "  --case NAME          the scene's case to run (default: the first)\n"
    "  --all-cases          run every case of the scene, one after the other\n"
    "  --set PATH=VALUE     override a scene value (repeatable), e.g.\n"
    "                       --set interactions[0].restitution=0.5\n"
    "  --threads N          worker threads, 1 to " DT_ARG_STRING_OF(DT_MAX_THREADS) " (default 1); results are\n"
    "                       bit-identical for any N unless --nondeterministic\n"
    "  --nondeterministic   accumulate forces in thread-schedule order\n"
    "  --trace FILE         the trace database (default: SCENE-NAME.db here);\n"
    "                       with --all-cases every case is one run in it\n"
    "  --force              replace an existing trace\n"
    "  --append             add the run to the existing trace FILE (a study of several\n"
    "                       runs, as audit writes) rather than create one\n"
    "  --no-trace           write no trace\n"
    "  --hash-stride N      record the state hash every N steps (default 1)\n"
    "  --snapshot-every N   a restartable snapshot every N steps (default 1000)\n"
    "  --csv FILE           also write the KPI series as CSV (with --all-cases the\n"
    "                       case name is inserted before the extension); - is\n"
    "                       standard output, and implies --quiet\n"
    "  --steps N            stop after N steps (default: the scene's duration)\n"
    "  --quiet              no progress line, final KPIs or closing line; warnings\n"
    "                       and errors still go to stderr\n"
    "  --perturb S:P:F      debug: flip the last bit of particle P's field F (x y z vx vy\n"
    "                       vz wx wy wz) after step S, to test bisect (docs/bisect.md)\n"
    "\n"
    "example:\n"
    "  demtrace run scenes/A-normal-collision.json --case hertz-e0.1 --trace a.db --csv a.csv\n";

typedef struct run_args {
    const char *case_name;
    bool all_cases;
    dt_arg_list sets;
    int threads;
    bool nondeterministic;
    const char *csv;
    const char *trace;
    bool force, no_trace;
    bool append;  /* the first run too goes into an existing trace (a study) */
    int hash_stride, snapshot_every;
    int steps;
    bool quiet;
    const char *perturb;
} run_args;

/* CSV path for a case when several cases run: "a.csv" -> "a-CASE.csv". */
static void case_path(const char *base, const char *case_name, bool several, char *out, size_t size)
{
    if (!several || !case_name[0]) {
        snprintf(out, size, "%s", base);
        return;
    }
    const char *dot = strrchr(base, '.');
    const char *slash = strrchr(base, '/');
    if (!dot || (slash && dot < slash)) dot = base + strlen(base);
    snprintf(out, size, "%.*s-%s%s", (int)(dot - base), base, case_name, dot);
}

/* The trace of this case: a new file for the first run, the same file (a
** study) for the next cases of --all-cases; with --append, the existing
** file for every run. */
static dt_trace_output *open_trace(const dt_scene *scene, const run_args *args, bool first, dt_error *err)
{
    char path[1024];
    if (args->trace) snprintf(path, sizeof path, "%s", args->trace);
    else snprintf(path, sizeof path, "%s.db", scene->name);
    dt_trace_options options = dt_default_trace_options();
    if (args->hash_stride) options.hash_stride = (uint32_t)args->hash_stride;
    if (args->snapshot_every) options.snapshot_every = (uint64_t)args->snapshot_every;
    if (first && !args->append) return dt_trace_output_open(path, &options, args->force, err);
    return dt_trace_output_open_study(path, &options, err);
}

static int run_case(const char *scene_path, const char *case_name, bool several, bool first,
                    const run_args *args, const dt_override_set *overrides, const char *command_line,
                    dt_error *err)
{
    dt_scene scene;
    dt_scene_init(&scene);
    if (dt_scene_load(scene_path, overrides->items, overrides->count, case_name, &scene, err)) {
        dt_scene_free(&scene);
        return -1;
    }
    dt_run_options options = {.threads = args->threads, .nondeterministic = args->nondeterministic};
    dt_world *world = dt_world_create(&scene, &options, err);
    if (!world) {
        dt_scene_free(&scene);
        return -1;
    }
    dt_output_fan fan = {.count = 0};
    dt_output summary = dt_summary_output();
    /* --quiet hides what informs (the progress line, the final KPIs, the
    ** closing line), never a warning: the events still reach stderr */
    if (args->quiet) summary.final_kpi = NULL;
    fan.outputs[fan.count++] = &summary;
    dt_output csv_out, trace_out;
    dt_csv_output *csv = NULL;
    dt_trace_output *trace = NULL;
    int rc = 0;
    if (!args->no_trace) {
        trace = open_trace(&scene, args, first, err);
        if (!trace) rc = -1;
        else {
            trace_out = dt_trace_output_make(trace);
            fan.outputs[fan.count++] = &trace_out;
        }
    }
    if (rc == 0 && args->csv) {
        char path[1024];
        case_path(args->csv, scene.case_name, several, path, sizeof path);
        csv = dt_csv_output_open(path, err);
        if (!csv) rc = -1;
        else {
            csv_out = dt_csv_output_make(csv);
            fan.outputs[fan.count++] = &csv_out;
        }
    }
    if (rc == 0) {
        dt_output out = dt_output_fan_make(&fan);
        dt_perturb_output perturb;
        dt_perturb_wrap(&perturb, "demtrace run: --perturb", args->perturb, world, &out);
        dt_run_identity id = {.scene = &scene, .options = options, .command_line = command_line};
        dt_run_control control = {.stop_after_step = (uint64_t)args->steps, .quiet = args->quiet};
        /* under mpirun the ranks step their parts and rank 0's world is
        ** the whole state, gathered after every step (src/parallel/) */
        dt_parallel_run *parallel = NULL;
        if (dt_parallel_active()) {
            parallel = dt_parallel_run_new(&out, (uint64_t)args->steps, args->quiet);
            control.step = dt_parallel_step;
            control.step_context = parallel;
        }
        double started = dt_monotonic_seconds();
        rc = parallel || !dt_parallel_active() ? dt_run_world(world, &id, &out, &control, err)
                                               : dt_fail(err, DT_ERR_INTERNAL, "out of memory");
        double seconds = dt_monotonic_seconds() - started;
        dt_parallel_run_end(parallel);
        double particle_steps = (double)dt_world_step_index(world) * dt_world_particle_count(world);
        char ranks[32] = "", convention[160];
        if (dt_parallel_active()) snprintf(ranks, sizeof ranks, "%d MPI ranks x ", dt_parallel_size());
        if (rc == 0 && !args->quiet)
            printf("%s%s%s: %llu steps, t = %.6g s, %s, %s, %s%d thread%s%s; "
                   "%.3f s wall, %.4g particle-steps/s, %.3g min per simulated second\n",
                   scene.name, scene.case_name[0] ? " / " : "", scene.case_name,
                   (unsigned long long)dt_world_step_index(world), dt_world_time(world),
                   dt_integrator_name(scene.integrator),
                   dt_scene_convention_text(&scene, convention, sizeof convention), ranks, args->threads,
                   args->threads == 1 ? "" : "s", args->nondeterministic ? ", non-deterministic" : "",
                   seconds, particle_steps / seconds, seconds / 60.0 / dt_world_time(world));
    }
    dt_csv_output_close(csv);
    dt_trace_output_close(trace);
    dt_world_destroy(world);
    dt_scene_free(&scene);
    return rc;
}

int dt_cmd_run(int argc, char **argv)
{
    run_args args = {.threads = 1};
    const dt_arg table[] = {
        {"--case", DT_ARG_STRING, &args.case_name, 0},
        {"--all-cases", DT_ARG_FLAG, &args.all_cases, 0},
        {"--set", DT_ARG_LIST, &args.sets, 0},
        {"--threads", DT_ARG_THREADS, &args.threads, 1},
        {"--nondeterministic", DT_ARG_FLAG, &args.nondeterministic, 0},
        {"--csv", DT_ARG_STRING, &args.csv, 0},
        {"--trace", DT_ARG_STRING, &args.trace, 0},
        {"--force", DT_ARG_FLAG, &args.force, 0},
        {"--no-trace", DT_ARG_FLAG, &args.no_trace, 0},
        {"--append", DT_ARG_FLAG, &args.append, 0},
        {"--hash-stride", DT_ARG_COUNT, &args.hash_stride, 1},
        {"--snapshot-every", DT_ARG_COUNT, &args.snapshot_every, 1},
        {"--steps", DT_ARG_COUNT, &args.steps, 1},
        {"--quiet", DT_ARG_FLAG, &args.quiet, 0},
        {"--perturb", DT_ARG_STRING, &args.perturb, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("run", dt_cmd_run_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("run", &err);
    if (positional_count != 1)
        return dt_args_expected("run", "a scene file");
    if (args.all_cases && args.case_name) {
        fputs("demtrace run: --case and --all-cases exclude each other\n", stderr);
        return 2;
    }
    /* --all-cases reads the scene once for its cases and once per case, and
    ** standard input can be read once; the cases' CSVs need names */
    if (args.all_cases && (strcmp(positional[0], "-") == 0 || (args.csv && strcmp(args.csv, "-") == 0))) {
        fputs("demtrace run: --all-cases takes the scene from a file and writes each case's CSV to a file; "
              "expected no - with it\n", stderr);
        return 2;
    }
    /* with the CSV on standard output, the summary lines would be rows of it */
    if (args.csv && strcmp(args.csv, "-") == 0) args.quiet = true;
    dt_override_set overrides;
    if (dt_parse_overrides(&args.sets, &overrides, &err)) return dt_cli_report("run", &err);

    if (args.perturb && dt_parallel_active()) {
        fprintf(stderr, "demtrace run: --perturb: not under mpirun (it would flip a bit of the state gathered "
                "on rank 0, which no rank steps); expected a serial run\n");
        return 2;
    }
    dt_perturbation perturbation;
    if (args.perturb && dt_perturbation_parse(args.perturb, "--perturb", &perturbation, &err))
        return dt_cli_report("run", &err);  /* before any trace is created */
    if (args.trace && args.no_trace) {
        fputs("demtrace run: --trace and --no-trace exclude each other\n", stderr);
        return 2;
    }
    if (args.append && (args.force || args.no_trace)) {
        fprintf(stderr, "demtrace run: --append and %s exclude each other\n", args.force ? "--force" : "--no-trace");
        return 2;
    }
    char command_line[4096];
    size_t used = (size_t)snprintf(command_line, sizeof command_line, "demtrace run");
    for (int a = 0; a < argc && used < sizeof command_line; a++)
        used += (size_t)snprintf(command_line + used, sizeof command_line - used, " %s", argv[a]);

    char names[DT_MAX_CASES][DT_NAME_MAX];
    int cases = 0;
    if (args.all_cases) {
        cases = dt_scene_list_cases(positional[0], names, DT_MAX_CASES, &err);
        if (cases < 0) return dt_cli_report("run", &err);
    }
    if (cases == 0) {
        if (run_case(positional[0], args.case_name, false, true, &args, &overrides, command_line, &err))
            return dt_cli_report("run", &err);
        return 0;
    }
    for (int c = 0; c < cases; c++)
        if (run_case(positional[0], names[c], true, c == 0, &args, &overrides, command_line, &err))
            return dt_cli_report("run", &err);
    return 0;
}
