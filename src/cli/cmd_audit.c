/*
** demtrace audit: run a scene at several thread counts and repetitions in
** both modes, into one trace, and report hash agreement, KPI spread and the
** cost of determinism (include/demtrace/audit.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/audit.h"
#include "demtrace/perturb.h"
#include "demtrace/world.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_audit_usage[] =
    "usage: demtrace audit SCENE.json [options]\n"
    "\n"
    "Runs the scene at every thread count, repetition and mode into one trace,\n"
    "then reports: the state hash agreement of every run with the first\n"
    "deterministic run (first differing step), each KPI's mean, standard\n"
    "deviation and max - min per mode, and the wall-time cost of determinism.\n"
    "The report is printed and stored in the trace (table reports); its last\n"
    "line is the verdict.\n"
    "Exit status 0 when every deterministic run has the first deterministic\n"
    "run's state hash at every step both recorded (a non-deterministic run that\n"
    "differs is what the audit measures, not a failure), 1 when one differs,\n"
    "2 bad input.\n"
    "\n"
    "options:\n"
    "  --threads LIST     thread counts, e.g. 1,2,4,8 (default 1,2)\n"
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
    "example:\n"
    "  demtrace audit scenes/D-drawdown-reduced.json --threads 1,2,4 --repeat 2 --trace audit.db\n";

static int parse_threads(const char *text, dt_audit_options *o, dt_error *err)
{
    o->thread_count = 0;
    const char *p = text;
    while (*p) {
        char *end;
        long v = strtol(p, &end, 10);
        if (end == p || v < 1 || v > DT_MAX_THREADS || (*end && *end != ',') || o->thread_count == DT_AUDIT_MAX_THREADS)
            return dt_fail(err, DT_ERR_INPUT,
                           "demtrace audit: --threads: expected up to %d whole numbers from 1 to %d separated by "
                           "commas, got \"%s\"", DT_AUDIT_MAX_THREADS, DT_MAX_THREADS, text);
        o->threads[o->thread_count++] = (int)v;
        p = *end ? end + 1 : end;
    }
    return o->thread_count ? 0 : dt_fail(err, DT_ERR_INPUT, "demtrace audit: --threads: expected a list, got \"\"");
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
    const char *threads = "1,2", *modes = "det,nondet", *trace = NULL, *case_name = NULL, *perturb = NULL;
    int repeat = 1, steps = 0, stride = 0;
    bool force = false;
    dt_arg_list sets = {.count = 0};
    const dt_arg table[] = {
        {"--threads", DT_ARG_STRING, &threads, 0}, {"--repeat", DT_ARG_COUNT, &repeat, 1},
        {"--modes", DT_ARG_STRING, &modes, 0},     {"--trace", DT_ARG_STRING, &trace, 0},
        {"--force", DT_ARG_FLAG, &force, 0},       {"--case", DT_ARG_STRING, &case_name, 0},
        {"--set", DT_ARG_LIST, &sets, 0},          {"--steps", DT_ARG_COUNT, &steps, 1},
        {"--hash-stride", DT_ARG_COUNT, &stride, 1},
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
                          .perturb = perturb};
    if (parse_threads(threads, &o, &err) || parse_modes(modes, &o, &err)) return dt_cli_report("audit", &err);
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
