/*
** The demtrace command's subcommands. Each takes the arguments after its
** name and returns the process exit status: 0 success, 1 the run or check
** failed (a blow-up, a mismatch), 2 bad input (arguments, scene, trace).
*/
#ifndef DT_CLI_COMMANDS_H
#define DT_CLI_COMMANDS_H

#include "demtrace/errors.h"

typedef struct dt_command {
    const char *name;
    const char *summary;
    const char *usage;      /* full --help text, with an example */
    int (*run)(int argc, char **argv);
} dt_command;

int dt_cmd_run(int argc, char **argv);
int dt_cmd_replay(int argc, char **argv);
int dt_cmd_resume(int argc, char **argv);
int dt_cmd_info(int argc, char **argv);
int dt_cmd_export(int argc, char **argv);
int dt_cmd_kpi(int argc, char **argv);
int dt_cmd_positions(int argc, char **argv);
int dt_cmd_audit(int argc, char **argv);
int dt_cmd_verify(int argc, char **argv);
extern const char dt_cmd_run_usage[], dt_cmd_replay_usage[], dt_cmd_resume_usage[],
    dt_cmd_info_usage[], dt_cmd_verify_usage[], dt_cmd_export_usage[], dt_cmd_kpi_usage[],
    dt_cmd_positions_usage[], dt_cmd_audit_usage[];
int dt_cmd_bisect(int argc, char **argv);
int dt_cmd_diff(int argc, char **argv);
extern const char dt_cmd_bisect_usage[], dt_cmd_diff_usage[];
int dt_cmd_convert(int argc, char **argv);
int dt_cmd_deck(int argc, char **argv);
int dt_cmd_import(int argc, char **argv);
extern const char dt_cmd_convert_usage[], dt_cmd_deck_usage[], dt_cmd_import_usage[];
int dt_cmd_tradeoff(int argc, char **argv);
int dt_cmd_calibrate(int argc, char **argv);
extern const char dt_cmd_tradeoff_usage[], dt_cmd_calibrate_usage[];

int dt_cmd_report(int argc, char **argv);
extern const char dt_cmd_report_usage[];

/* Print the error as "demtrace CMD: message" and return its exit status. */
int dt_cli_report(const char *command, const dt_error *err);

#endif
