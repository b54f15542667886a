/*
** demtrace calibrate: the scene parameters that bring a scene's KPIs to
** measured targets, from a study file (include/demtrace/calibrate.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/calibrate.h"
#include "demtrace/world.h"

#include <stdio.h>

const char dt_cmd_calibrate_usage[] =
    "usage: demtrace calibrate STUDY.json [options]\n"
    "\n"
    "Finds the values of a few scene parameters (each one or more scene paths,\n"
    "with a range) that bring the scene's KPIs to targets, with few expensive\n"
    "runs: a grid on a cheap variant of the scene (the study's \"coarse\" stage,\n"
    "e.g. a reduced box) fitted by a quadratic response surface per KPI, then\n"
    "at most the study's \"fine\" runs of the real scene, each at the minimum of\n"
    "the surface corrected by the fine runs' offsets from it. Every run goes\n"
    "into one trace; run again on that trace, the study takes the runs it\n"
    "finds there and resumes an interrupted one, so it can be stopped and\n"
    "continued. The report (every run, the fits, the calibrated values with\n"
    "their residuals against the targets and the scheduling noise, and the\n"
    "values as --set overrides) is printed and stored in the trace (table\n"
    "reports). The study file: docs/calibrate.md.\n"
    "\n"
    "options:\n"
    "  --trace FILE          the study's trace (default STUDY-NAME-calibrate.db)\n"
    "  --force               replace an existing trace instead of reusing its runs\n"
    "  --threads N           worker threads of every run, 1 to " DT_ARG_STRING_OF(DT_MAX_THREADS) " (default 1;\n"
    "                        the bits do not depend on it)\n"
    "  --snapshot-every N    steps between each run's snapshots (default 20000)\n"
    "  --coarse-only         stop after the coarse stage and its fit\n"
    "  --quiet               no progress lines\n"
    "\n"
    "example:\n"
    "  demtrace calibrate scenes/calibrate-ore-rolling.json --threads 2\n";

int dt_cmd_calibrate(int argc, char **argv)
{
    const char *trace = NULL;
    int threads = 1, snapshot_every = 20000;
    bool force = false, coarse_only = false, quiet = false;
    const dt_arg table[] = {
        {"--trace", DT_ARG_STRING, &trace, 0},        {"--force", DT_ARG_FLAG, &force, 0},
        {"--threads", DT_ARG_THREADS, &threads, 1},   {"--snapshot-every", DT_ARG_COUNT, &snapshot_every, 1},
        {"--coarse-only", DT_ARG_FLAG, &coarse_only, 0}, {"--quiet", DT_ARG_FLAG, &quiet, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("calibrate", dt_cmd_calibrate_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("calibrate", &err);
    if (positional_count != 1) return dt_args_expected("calibrate", "a study file");
    char default_trace[512];
    if (!trace) {
        dt_default_trace_name(positional[0], "-calibrate.db", default_trace, sizeof default_trace);
        trace = default_trace;
    }
    dt_calibrate_options o = {.study_path = positional[0], .trace_path = trace, .force = force,
                              .threads = threads, .snapshot_every = (uint64_t)snapshot_every,
                              .coarse_only = coarse_only, .progress = quiet ? NULL : stderr};
    return dt_calibrate(&o, stdout, &err) ? dt_cli_report("calibrate", &err) : 0;
}
