/*
** The demtrace command: a table of subcommands (see commands.h).
*/
#include "cli/commands.h"
#include "common/vector_clones.h"
#include "parallel/parallel.h"
#include "trace/identity.h"

#include <stdbool.h>
#include <stdio.h>
#include <string.h>

static const dt_command commands[] = {
    {"run", "run a scene, writing its trace", dt_cmd_run_usage, dt_cmd_run},
    {"replay", "re-execute a trace from a snapshot, verifying every hash", dt_cmd_replay_usage, dt_cmd_replay},
    {"resume", "continue a killed run from its last snapshot", dt_cmd_resume_usage, dt_cmd_resume},
    {"info", "what a trace holds", dt_cmd_info_usage, dt_cmd_info},
    {"verify", "check a trace: integrity, rows, gaps, snapshots; --replay re-executes it",
     dt_cmd_verify_usage, dt_cmd_verify},
    {"export", "a step's state as CSV or VTK (ParaView), or a VTK time series", dt_cmd_export_usage,
     dt_cmd_export},
    {"report", "one HTML page of a trace: identity, KPIs, figures, comparison", dt_cmd_report_usage,
     dt_cmd_report},
    {"kpi", "the draw-down's measurements of a trace step or a positions file", dt_cmd_kpi_usage, dt_cmd_kpi},
    {"audit", "a scene at several thread and MPI rank counts, both modes: hash agreement, KPI spread, cost",
     dt_cmd_audit_usage, dt_cmd_audit},
    {"tradeoff", "a scene at several time steps, integrators, skins, tracing: wall time and KPI error",
     dt_cmd_tradeoff_usage, dt_cmd_tradeoff},
    {"calibrate", "scene parameters fitted to target KPIs: a coarse grid, then few fine runs",
     dt_cmd_calibrate_usage, dt_cmd_calibrate},
    {"bisect", "the first step where two runs differ, and what differs", dt_cmd_bisect_usage, dt_cmd_bisect},
    {"diff", "a run against a golden trace: bits, KPIs, tolerances", dt_cmd_diff_usage, dt_cmd_diff},
    {"positions", "a scene's initial positions as a file another code can read", dt_cmd_positions_usage,
     dt_cmd_positions},
    {"convert", "a material/interaction card from one convention to another", dt_cmd_convert_usage,
     dt_cmd_convert},
    {"deck", "a scene as a LIGGGHTS or LAMMPS input deck with its initial positions", dt_cmd_deck_usage,
     dt_cmd_deck},
    {"import", "a LIGGGHTS/LAMMPS dump as a positions file or a time series", dt_cmd_import_usage,
     dt_cmd_import},
};

#define COMMAND_COUNT ((int)(sizeof commands / sizeof commands[0]))

static void usage(FILE *to)
{
    fputs("usage: demtrace COMMAND [ARGS]\n\ncommands:\n", to);
    for (int k = 0; k < COMMAND_COUNT; k++) fprintf(to, "  %-10s %s\n", commands[k].name, commands[k].summary);
    fputs("\nSee demtrace COMMAND --help for each command's options and an example;\n"
          "demtrace --version prints the version and the build identity a trace records.\n", to);
}

/* The version and the build identity every run records in its trace
** (runs.build_*), in the words of `demtrace info`, so a trace's build can
** be matched to a binary by eye. */
static void version(void)
{
    dt_build_identity id;
    dt_build_identity_get(&id);
    printf("demtrace %s\nbuild: %s, %s, flags \"%s\"\n", id.version, id.compiler, id.build_type, id.flags);
    /* whether the build has MPI: not part of the identity either, any rank count gives the same bits */
    printf("mpi: %s\n", dt_parallel_built() ? "built in (mpirun -np N demtrace run|resume ...)" : "not built");
    /* not part of the identity: every clone gives the same bits */
    char clone[256];
    dt_vector_clone_describe(clone, sizeof clone);
    printf("vector clone: %s\n", clone);
}

int dt_cli_report(const char *command, const dt_error *err)
{
    (void)command;
    fprintf(stderr, "%s\n", err->message);
    switch (err->code) {
    case DT_ERR_NUMERIC:
    case DT_ERR_MISMATCH: return 1;
    default: return 2;
    }
}

int main(int argc, char **argv)
{
    if (argc < 2 || strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0) {
        usage(argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    /* a forced vector clone this build or CPU lacks stops every command
    ** here, before any work, rather than in the first vector loop */
    dt_error err;
    if (dt_vector_clone_select(&err)) {
        fprintf(stderr, "demtrace: %s\n", err.message);
        return 2;
    }
    if (strcmp(argv[1], "--version") == 0) {
        version();
        return 0;
    }
    /* run and resume under mpirun: rank 0 runs the command, the other ranks
    ** follow it (src/parallel/parallel.h) */
    bool parallel = strcmp(argv[1], "run") == 0 || strcmp(argv[1], "resume") == 0;
    if (parallel && dt_parallel_init(&argc, &argv, &err)) {
        fprintf(stderr, "%s\n", err.message);
        return 2;
    }
    if (parallel && dt_parallel_rank() > 0) {
        int rc = dt_parallel_follow();
        dt_parallel_finish();
        return rc;
    }
    for (int k = 0; k < COMMAND_COUNT; k++)
        if (strcmp(argv[1], commands[k].name) == 0) {
            int rc = commands[k].run(argc - 2, argv + 2);
            dt_parallel_finish();
            return rc;
        }
    fprintf(stderr, "demtrace: unknown command \"%s\"; expected one of:", argv[1]);
    for (int k = 0; k < COMMAND_COUNT; k++) fprintf(stderr, " %s", commands[k].name);
    fputs(" (demtrace --help lists them)\n", stderr);
    return 2;
}
