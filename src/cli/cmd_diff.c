/*
** demtrace diff: a run against a golden trace. Parses the options and
** prints the library's report (include/demtrace/diff.h).
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/diff.h"

#include <stdio.h>

const char dt_cmd_diff_usage[] =
    "usage: demtrace diff RUN.db GOLDEN.db [--run N] [--golden-run N]\n"
    "\n"
    "Compares a run against a golden trace: bit-identical or not (the hash equal\n"
    "at every step both recorded, whatever the hash strides); if not, the first\n"
    "differing step and its fields (as demtrace bisect), the differences of every\n"
    "final KPI and KPI series, and the field error norms at the last common\n"
    "snapshot. A run made by the golden's build must be bit-identical, with equal\n"
    "KPIs; a run made by another build (compiler, flags, version, CPU) is judged\n"
    "by the tolerances in the golden's golden table instead, and the report says\n"
    "so. A KPI that only one of the traces has fails the diff, named as missing.\n"
    "Exit status 0 pass, 1 fail, 2 bad input.\n"
    "\n"
    "options:\n"
    "  --run N          the run of RUN.db (default: its last)\n"
    "  --golden-run N   the run of GOLDEN.db (default: its last)\n"
    "\n"
    "example:\n"
    "  demtrace diff c.db golden/C-rolling-slope-mu_r0.1.db\n";

int dt_cmd_diff(int argc, char **argv)
{
    int run = 0, golden_run = 0;
    const dt_arg table[] = {{"--run", DT_ARG_COUNT, &run, 1}, {"--golden-run", DT_ARG_COUNT, &golden_run, 1}};
    const char *positional[2];
    int positional_count;
    dt_error err = {0};
    int parsed = dt_args_parse("diff", dt_cmd_diff_usage, argc, argv, table, 2, positional, 2,
                               &positional_count, &err);
    if (parsed != 0) return parsed > 0 ? 0 : dt_cli_report("diff", &err);
    if (positional_count != 2)
        return dt_args_expected("diff", "RUN.db GOLDEN.db");
    dt_diff_options o = {.run = run, .golden_run = golden_run};
    static dt_diff_result r;  /* large: off the stack */
    if (dt_diff_run(positional[0], positional[1], &o, &r, &err)) return dt_cli_report("diff", &err);
    dt_diff_print(stdout, &r);
    return r.pass ? 0 : 1;
}
