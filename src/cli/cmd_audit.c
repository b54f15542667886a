/*
** demtrace audit: run a scene at several thread counts and repetitions in
** both modes, and on several MPI rank counts, into one trace, and report
** hash agreement, KPI spread and the cost of determinism
** (include/demtrace/audit.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/audit.h"
#include "demtrace/perturb.h"
#include "demtrace/world.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

const char dt_cmd_audit_usage[] =
    "usage: demtrace audit SCENE.json [options]\n"
    "\n"
    "Runs the scene at every thread count, repetition and mode into one trace,\n"
    "then reports: the state hash agreement of every run with the first\n"
    "deterministic run (first differing step), each KPI's mean, standard\n"
    "deviation and max - min per mode, and the wall-time cost of determinism.\n"
    "The report is printed and stored in the trace (table reports); its last\n"
    "line is the verdict.\n"
    "With --ranks, each rank count R above 1 adds deterministic runs at every\n"
    "thread count, each made by mpirun --oversubscribe -np R demtrace run ... into\n"
    "the same trace and held to the same bits; mpirun is $DEMTRACE_MPIRUN (a path\n"
    "or a name), else mpirun in PATH. A run on ranks that fails is reported in its\n"
    "row (mpirun's output goes to stderr) and fails the audit.\n"
    "Exit status 0 when every deterministic run has the first deterministic\n"
    "run's state hash at every step both recorded (a non-deterministic run that\n"
    "differs is what the audit measures, not a failure), 1 when one differs or\n"
    "a run on ranks failed, 2 bad input.\n"
    "\n"
    "options:\n"
    "  --threads LIST     thread counts, e.g. 1,2,4,8 (default 1,2)\n"
    "  --ranks LIST       MPI rank counts, e.g. 1,2,4 (default 1: the runs in this\n"
    "                     process, made whether listed or not, the reference)\n"
    "  --ranks-timeout S  seconds a run on ranks may take before mpirun is stopped and\n"
    "                     the run reported failed (default 10 x the slowest run in\n"
    "                     this process + 60)\n"
    "  --repeat K         runs of each combination (default 1)\n"
    "  --modes LIST       det, nondet or det,nondet (default det,nondet)\n"
    "  --trace FILE       the study's trace (default SCENE-NAME-audit.db)\n"
    "  --force            replace an existing trace\n"
    "  --case NAME        the scene's case (default: its first)\n"
    "  --set PATH=VALUE   override a scene value (repeatable)\n"
    "  --steps N          stop each run after N steps\n"
    "  --hash-stride N    record the state hash every N steps (default 1)\n"
    "  --perturb S:P:F    debug: flip the last bit of particle P's field F (x y z vx vy\n"
    "                     vz wx wy wz) after step S in every run but the first, to see\n"
    "                     the audit catch a difference (docs/bisect.md)\n"
    "\n"
    "examples:\n"
    "  demtrace audit scenes/D-drawdown-reduced.json --threads 1,2,4 --repeat 2 --trace audit.db\n"
    "  demtrace audit scenes/bench-bed.json --ranks 1,2,4 --threads 1,2 --steps 2000 --trace ranks.db\n";

/* A list of counts ("1,2,4") for `option`: up to `capacity` whole numbers
** from 1 to `largest`. */
static int parse_counts(const char *option, const char *text, int largest, int *out, int capacity, int *count,
                        dt_error *err)
{
    *count = 0;
    const char *p = text;
    while (*p) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < 1 || v > largest || (*end && *end != ',') || *count == capacity)
            return dt_fail(err, DT_ERR_INPUT,
                           "demtrace audit: %s: expected up to %d whole numbers from 1 to %d separated by "
                           "commas, got \"%s\"", option, capacity, largest, text);
        out[(*count)++] = (int)v;
        p = *end ? end + 1 : end;
    }
    return *count ? 0 : dt_fail(err, DT_ERR_INPUT, "demtrace audit: %s: expected a list, got \"\"", option);
}

/* Rank counts are distinct: a count twice would only repeat its runs,
** which is --repeat's job, under another name in the report. */
static int parse_ranks(const char *text, dt_audit_options *o, dt_error *err)
{
    if (parse_counts("--ranks", text, DT_AUDIT_LARGEST_RANK_COUNT, o->ranks, DT_AUDIT_MAX_RANKS, &o->rank_count,
                     err))
        return -1;
    for (int a = 0; a < o->rank_count; a++)
        for (int b = 0; b < a; b++)
            if (o->ranks[a] == o->ranks[b])
                return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: %d is listed twice in \"%s\"; expected "
                               "each rank count once (--repeat K makes K runs of each)", o->ranks[a], text);
    return 0;
}

static int parse_modes(const char *text, dt_audit_options *o, dt_error *err)
{
    o->deterministic = o->nondeterministic = false;
    char copy[64];
    snprintf(copy, sizeof copy, "%s", text);
    for (char *word = strtok(copy, ","); word; word = strtok(NULL, ",")) {
        if (strcmp(word, "det") == 0) o->deterministic = true;
        else if (strcmp(word, "nondet") == 0) o->nondeterministic = true;
        else return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --modes: expected det, nondet or det,nondet, got \"%s\"",
                            text);
    }
    return o->deterministic || o->nondeterministic ? 0
           : dt_fail(err, DT_ERR_INPUT, "demtrace audit: --modes: expected det, nondet or det,nondet, got \"%s\"", text);
}

int dt_cmd_audit(int argc, char **argv)
{
    const char *threads = "1,2", *ranks = "1", *modes = "det,nondet", *trace = NULL, *case_name = NULL,
               *perturb = NULL;
    int repeat = 1, steps = 0, stride = 0, ranks_timeout = 0;
    bool force = false;
    dt_arg_list sets = {.count = 0};
    const dt_arg table[] = {
        {"--threads", DT_ARG_STRING, &threads, 0}, {"--ranks", DT_ARG_STRING, &ranks, 0},
        {"--repeat", DT_ARG_COUNT, &repeat, 1},
        {"--modes", DT_ARG_STRING, &modes, 0},     {"--trace", DT_ARG_STRING, &trace, 0},
        {"--force", DT_ARG_FLAG, &force, 0},       {"--case", DT_ARG_STRING, &case_name, 0},
        {"--set", DT_ARG_LIST, &sets, 0},          {"--steps", DT_ARG_COUNT, &steps, 1},
        {"--hash-stride", DT_ARG_COUNT, &stride, 1}, {"--ranks-timeout", DT_ARG_COUNT, &ranks_timeout, 1},
        {"--perturb", DT_ARG_STRING, &perturb, 0},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("audit", dt_cmd_audit_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("audit", &err);
    if (positional_count != 1)
        return dt_args_expected("audit", "a scene file");
    dt_audit_options o = {.scene_path = positional[0], .case_name = case_name, .repeat = repeat,
                          .force = force, .steps = (uint64_t)steps, .hash_stride = (uint32_t)stride,
                          .ranks_timeout = ranks_timeout,
                          .perturb = perturb};
    if (parse_counts("--threads", threads, DT_MAX_THREADS, o.threads, DT_AUDIT_MAX_THREADS, &o.thread_count, &err) ||
        parse_ranks(ranks, &o, &err) || parse_modes(modes, &o, &err))
        return dt_cli_report("audit", &err);
    /* the runs on ranks start this very binary, whatever PATH holds */
    char self[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    self[n > 0 ? n : 0] = '\0';
    o.demtrace_path = n > 0 ? self : NULL;
    dt_perturbation perturbation;  /* refused before any trace is created */
    if (perturb && dt_perturbation_parse(perturb, "demtrace audit: --perturb", &perturbation, &err))
        return dt_cli_report("audit", &err);
    dt_override_set overrides;
    if (dt_parse_overrides(&sets, &overrides, &err)) return dt_cli_report("audit", &err);
    o.overrides = overrides.items;
    o.override_count = overrides.count;
    char default_trace[512];
    if (!trace) {
        dt_default_trace_name(positional[0], "-audit.db", default_trace, sizeof default_trace);
        trace = default_trace;
    }
    o.trace_path = trace;
    int rc = dt_audit(&o, stdout, &err);
    return rc < 0 ? dt_cli_report("audit", &err) : rc;
}
