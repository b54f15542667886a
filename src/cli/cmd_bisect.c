/*
** demtrace bisect: where two runs part, bitwise or beyond a tolerance. The
** command parses its options and prints the library's report
** (include/demtrace/bisect.h); the search and the report live there.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/bisect.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_bisect_usage[] =
    "usage: demtrace bisect A.db B.db [--run-a N] [--run-b N] [--tol X [--norm max|rms]\n"
    "                       [--series FILE.csv] [--series-every N]]\n"
    "\n"
    "Finds the first step where two runs differ. Bitwise (default): compares the\n"
    "recorded state hashes, pins the exact step by re-executing both runs from their\n"
    "last common snapshot when hashes are strided, and compares the two states\n"
    "there field by field: particles, walls, live contacts and their history, each\n"
    "difference absolute, relative and in ULPs.\n"
    "With --tol X (m): re-executes both runs side by side (equal time steps; else\n"
    "compares them at their common snapshot times) and reports the first step where\n"
    "the max (or rms) over particles of the position difference exceeds X, and the\n"
    "growth of the difference; --series writes it as CSV, a row every --series-every\n"
    "steps (default: run A's kpi_every).\n"
    "Exit status 0 identical (within the tolerance), 1 they differ, 2 bad input.\n"
    "\n"
    "options:\n"
    "  --run-a N, --run-b N  the run of each trace (default: its last)\n"
    "  --tol X               tolerance mode, X in m\n"
    "  --norm max|rms        the norm over particles (default max)\n"
    "  --series FILE.csv     tolerance mode: step_a,step_b,time_s,position_*,velocity_*\n"
    "  --series-every N      rows every N steps\n"
    "\n"
    "examples:\n"
    "  demtrace bisect one-thread.db two-threads.db\n"
    "  demtrace bisect se.db vv.db --tol 1e-6 --norm max --series growth.csv\n";

static int parse_tolerance(const char *text, double *out, dt_error *err)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (errno || end == text || *end || !(v > 0) || isinf(v))
        return dt_fail(err, DT_ERR_INPUT, "demtrace bisect: --tol: expected a length > 0 in m, got \"%s\"",
                       text);
    *out = v;
    return 0;
}

int dt_cmd_bisect(int argc, char **argv)
{
    int run_a = 0, run_b = 0, every = 0;
    const char *tol = NULL, *norm = NULL, *series = NULL;
    const dt_arg table[] = {
        {"--run-a", DT_ARG_COUNT, &run_a, 1}, {"--run-b", DT_ARG_COUNT, &run_b, 1},
        {"--tol", DT_ARG_STRING, &tol, 0}, {"--norm", DT_ARG_STRING, &norm, 0},
        {"--series", DT_ARG_STRING, &series, 0}, {"--series-every", DT_ARG_COUNT, &every, 1},
    };
    const char *positional[2];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("bisect", dt_cmd_bisect_usage, argc, argv, DT_ARG_TABLE(table), positional, 2,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("bisect", &err);
    if (positional_count != 2)
        return dt_args_expected("bisect", "two traces A.db B.db");
    if (!tol && (norm || series || every)) {
        fputs("demtrace bisect: --norm, --series and --series-every need --tol\n", stderr);
        return 2;
    }
    dt_bisect_options o = {.run_a = run_a, .run_b = run_b, .series_path = series,
                           .series_every = (uint64_t)every};
    if (norm && strcmp(norm, "max") != 0 && strcmp(norm, "rms") != 0) {
        fprintf(stderr, "demtrace bisect: --norm: expected max or rms, got \"%s\"\n", norm);
        return 2;
    }
    o.norm = norm && strcmp(norm, "rms") == 0 ? DT_NORM_RMS : DT_NORM_MAX;
    if (tol) {
        if (parse_tolerance(tol, &o.tolerance, &err)) return dt_cli_report("bisect", &err);
        dt_tolerance_result r;
        if (dt_bisect_tolerance(positional[0], positional[1], &o, &r, &err))
            return dt_cli_report("bisect", &err);
        dt_tolerance_print(stdout, &r);
        return r.exceeded ? 1 : 0;
    }
    dt_bisect_result r;
    if (dt_bisect_bitwise(positional[0], positional[1], &o, &r, &err)) return dt_cli_report("bisect", &err);
    dt_bisect_print(stdout, &r);
    return r.differ ? 1 : 0;
}
