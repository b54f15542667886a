/*
** demtrace tradeoff: a scene at several time steps, integrators, skins and
** tracing options; wall time and KPI error against the finest setting
** (include/demtrace/tradeoff.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/tradeoff.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_tradeoff_usage[] =
    "usage: demtrace tradeoff SCENE.json [options]\n"
    "\n"
    "Runs the scene at several settings, one axis at a time around the scene's\n"
    "own (its time step, integrator and skin, untraced): time steps as fractions\n"
    "of the Rayleigh time step, integrators, neighbour skins and tracing options.\n"
    "For each it reports the wall and CPU time and the relative error of the KPIs\n"
    "against the finest setting (the smallest time step at the scene's\n"
    "integrator and skin, untraced). The report is printed and stored in the\n"
    "trace (table reports). One thread, deterministic mode.\n"
    "\n"
    "options:\n"
    "  --dt-fractions LIST  time steps / Rayleigh step, in (0, 1] (default 0.05,0.1,0.2,0.3,0.5)\n"
    "  --integrators LIST   explicit_euler, symplectic_euler, velocity_verlet (default all)\n"
    "  --skins LIST         neighbour skins in m (default the scene's x 0.5 and x 2)\n"
    "  --tracing LIST       none, hash, hash+snapshots (default all)\n"
    "  --grid               every combination of the lists instead of one axis at a time\n"
    "  --repeat K           runs of each setting; the fastest is kept (default 1)\n"
    "  --trace FILE         the study's trace (default SCENE-NAME-tradeoff.db)\n"
    "  --force              replace an existing trace\n"
    "  --case NAME          the scene's case (default: its first)\n"
    "  --set PATH=VALUE     override a scene value (repeatable), e.g. --set duration=0.9\n"
    "\n"
    "example:\n"
    "  demtrace tradeoff scenes/A-normal-collision.json --case hertz-e0.1 --trace a-tradeoff.db\n";

/* A comma-separated list of `what` into out[] through `take` (which returns
** 0, or -1 when the word is not one); the message names the option. */
typedef int (*take_fn)(const char *word, void *out, int index);

static int parse_list(const char *option, const char *expected, const char *text, take_fn take, void *out,
                      int capacity, int *count, dt_error *err)
{
    char copy[1024];
    *count = 0;
    if (snprintf(copy, sizeof copy, "%s", text) >= (int)sizeof copy || !text[0] || text[0] == ',' ||
        text[strlen(text) - 1] == ',' || strstr(text, ",,"))
        goto bad;
    for (char *save, *word = strtok_r(copy, ",", &save); word; word = strtok_r(NULL, ",", &save)) {
        if (*count == capacity || take(word, out, *count)) goto bad;
        ++*count;
    }
    if (*count) return 0;
bad:
    return dt_fail(err, DT_ERR_INPUT, "demtrace tradeoff: %s: expected %s separated by commas (at most %d), got \"%s\"",
                   option, expected, capacity, text);
}

static int take_number(const char *word, void *out, int index)
{
    char *end;
    errno = 0;
    double v = strtod(word, &end);
    if (errno || end == word || *end) return -1;
    ((double *)out)[index] = v;
    return 0;
}

static int take_integrator(const char *word, void *out, int index)
{
    int v = dt_integrator_from_name(word);
    if (v < 0) return -1;
    ((dt_integrator_kind *)out)[index] = (dt_integrator_kind)v;
    return 0;
}

static int take_tracing(const char *word, void *out, int index)
{
    int v = dt_tracing_from_name(word);
    if (v < 0) return -1;
    ((dt_tracing *)out)[index] = (dt_tracing)v;
    return 0;
}

int dt_cmd_tradeoff(int argc, char **argv)
{
    const char *fractions = NULL, *integrators = NULL, *skins = NULL, *tracing = NULL, *trace = NULL,
               *case_name = NULL;
    bool grid = false, force = false;
    int repeat = 1;
    dt_arg_list sets = {.count = 0};
    const dt_arg table[] = {
        {"--dt-fractions", DT_ARG_STRING, &fractions, 0}, {"--integrators", DT_ARG_STRING, &integrators, 0},
        {"--skins", DT_ARG_STRING, &skins, 0},            {"--tracing", DT_ARG_STRING, &tracing, 0},
        {"--grid", DT_ARG_FLAG, &grid, 0},                {"--trace", DT_ARG_STRING, &trace, 0},
        {"--force", DT_ARG_FLAG, &force, 0},              {"--case", DT_ARG_STRING, &case_name, 0},
        {"--set", DT_ARG_LIST, &sets, 0},                 {"--repeat", DT_ARG_COUNT, &repeat, 1},
    };
    const char *positional[1];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("tradeoff", dt_cmd_tradeoff_usage, argc, argv, DT_ARG_TABLE(table), positional, 1,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("tradeoff", &err);
    if (positional_count != 1)
        return dt_args_expected("tradeoff", "a scene file");
    dt_tradeoff_options o = {.scene_path = positional[0], .case_name = case_name, .grid = grid, .force = force,
                          .repeat = repeat};
    if ((fractions && parse_list("--dt-fractions", "numbers in (0, 1]", fractions, take_number, o.dt_fractions,
                                 DT_TRADEOFF_MAX_VALUES, &o.dt_fraction_count, &err)) ||
        (integrators && parse_list("--integrators", "explicit_euler, symplectic_euler or velocity_verlet",
                                   integrators, take_integrator, o.integrators, DT_INTEGRATOR_COUNT,
                                   &o.integrator_count, &err)) ||
        (skins && parse_list("--skins", "lengths in m", skins, take_number, o.skins, DT_TRADEOFF_MAX_VALUES,
                             &o.skin_count, &err)) ||
        (tracing && parse_list("--tracing", "none, hash or hash+snapshots", tracing, take_tracing, o.tracing,
                               DT_TRACING_COUNT, &o.tracing_count, &err)))
        return dt_cli_report("tradeoff", &err);
    dt_override_set overrides;
    if (dt_parse_overrides(&sets, &overrides, &err)) return dt_cli_report("tradeoff", &err);
    o.overrides = overrides.items;
    o.override_count = overrides.count;
    char default_trace[512];
    if (!trace) {
        dt_default_trace_name(positional[0], "-tradeoff.db", default_trace, sizeof default_trace);
        trace = default_trace;
    }
    o.trace_path = trace;
    return dt_tradeoff(&o, stdout, &err) ? dt_cli_report("tradeoff", &err) : 0;
}
