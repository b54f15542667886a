/*
** demtrace replay | resume | info | verify: thin commands over the trace
** library (include/demtrace/trace.h). Each parses its options, calls one
** library function and prints its result; messages come from the library.
*/
#include "cli/args.h"
#include "cli/commands.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "parallel/parallel.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char dt_cmd_replay_usage[] =
    "usage: demtrace replay TRACE.db [--run N] [--from STEP] [--to STEP] [--threads N]\n"
    "\n"
    "Re-executes a run from its snapshot at or before --from (default: step 0)\n"
    "and verifies every recorded state hash and group hash; reports the first step\n"
    "that differs and which field groups (positions, velocities, rotations, walls,\n"
    "contacts), a row that disagrees with itself (the record is damaged), and a\n"
    "step on the hash stride without a row (a gap). Exit status 1 on any of them.\n"
    "\n"
    "example:\n"
    "  demtrace replay a.db --from 5000 --threads 2\n";

const char dt_cmd_resume_usage[] =
    "usage: demtrace resume TRACE.db [--run N] [--quiet]\n"
    "\n"
    "Continues a killed run from its last snapshot to the scene's end, appending\n"
    "to the trace (rows after that snapshot are recomputed). Refuses a completed\n"
    "run, a trace another demtrace process is writing, and a restored state whose\n"
    "hash is not the one the trace recorded at its step (exit status 2).\n"
    "\n"
    "example:\n"
    "  demtrace resume drawdown.db\n";

const char dt_cmd_info_usage[] =
    "usage: demtrace info TRACE.db\n"
    "\n"
    "Lists the trace's runs: scene, case, integrator, convention, threads, mode,\n"
    "recorded steps and snapshots, status and build.\n"
    "\n"
    "example:\n"
    "  demtrace info a.db\n";

const char dt_cmd_verify_usage[] =
    "usage: demtrace verify TRACE.db [--run N] [--replay] [--threads N]\n"
    "\n"
    "Checks a trace without changing it: SQLite's integrity check; then for each\n"
    "run (or --run N) its runs row, a steps row at every hash-stride step from 0\n"
    "to the last step and none off it, a snapshot at every snapshot interval and\n"
    "the final step, each decoded and checked as a restore checks it (checksums,\n"
    "header, particle count, scene fingerprint) and hashed against its step's\n"
    "row. With --replay every snapshot interval is re-executed against the\n"
    "recorded hashes, one after the other (a non-deterministic run is not).\n"
    "--threads N: worker threads of the worlds it builds (default: as recorded).\n"
    "One verdict line per run; exit status 0 all verified, 1 a FAIL, 2 a file\n"
    "that cannot be read as a trace or a run that cannot be checked.\n"
    "\n"
    "example:\n"
    "  demtrace verify golden/B-shear-collision-mu0.3-e1.db --replay\n";

/* Parse the common shape "CMD TRACE [options]"; 1: --help printed. */
static int parse(const char *name, const char *usage, int argc, char **argv, const dt_arg *table,
                 int count, const char **trace, dt_error *err)
{
    const char *positional[1];
    int positional_count;
    int parsed = dt_args_parse(name, usage, argc, argv, table, count, positional, 1, &positional_count, err);
    if (parsed != 0) return parsed;
    if (positional_count != 1)
        return dt_fail(err, DT_ERR_INPUT, "demtrace %s: expected a trace file; see demtrace %s --help",
                       name, name);
    *trace = positional[0];
    return 0;
}

int dt_cmd_replay(int argc, char **argv)
{
    int run = 0, from = 0, to = 0, threads = 0;
    const dt_arg table[] = {
        {"--run", DT_ARG_COUNT, &run, 1}, {"--from", DT_ARG_COUNT, &from, 0},
        {"--to", DT_ARG_COUNT, &to, 1}, {"--threads", DT_ARG_THREADS, &threads, 1},
    };
    const char *path = NULL;
    dt_error err = {0};
    int rc = parse("replay", dt_cmd_replay_usage, argc, argv, table, 4, &path, &err);
    if (rc) return rc > 0 ? 0 : dt_cli_report("replay", &err);
    dt_replay_options o = {.from_step = (uint64_t)from, .to_step = (uint64_t)to, .threads = threads};
    dt_replay_report report;
    if (dt_trace_replay_ex(path, run, &o, &report, &err)) return dt_cli_report("replay", &err);
    printf("%s: run %" PRId64 ": %" PRIu64 " hashes verified, steps %" PRIu64 " to %" PRIu64
           " (from the snapshot at step %" PRIu64 ") in %.2f s%s\n", path, report.run,
           report.hashes_checked, report.snapshot_step, report.last_step, report.snapshot_step,
           report.seconds, dt_bits_promised(report.build_differences) ? "" : "; written by another build");
    return 0;
}

int dt_cmd_resume(int argc, char **argv)
{
    int run = 0;
    bool quiet = false;
    const dt_arg table[] = {{"--run", DT_ARG_COUNT, &run, 1}, {"--quiet", DT_ARG_FLAG, &quiet, 0}};
    const char *path = NULL;
    dt_error err = {0};
    int rc = parse("resume", dt_cmd_resume_usage, argc, argv, table, 2, &path, &err);
    if (rc) return rc > 0 ? 0 : dt_cli_report("resume", &err);
    dt_resume_options o = {.quiet = quiet};
    /* under mpirun: the ranks step their parts from the snapshot, whatever
    ** the number of ranks that wrote it (src/parallel/) */
    dt_parallel_run *parallel = NULL;
    if (dt_parallel_active()) {
        if (!(parallel = dt_parallel_run_new(NULL, 0, quiet)))
            return dt_cli_report("resume", &(dt_error){.code = DT_ERR_INTERNAL, .message = "demtrace resume: out of memory"});
        o.step = dt_parallel_step;
        o.step_context = parallel;
    }
    uint64_t from;
    rc = dt_run_resume(path, run, &o, &from, &err);
    dt_parallel_run_end(parallel);
    if (rc) return dt_cli_report("resume", &err);
    printf("%s: resumed from the snapshot at step %" PRIu64 " and completed\n", path, from);
    return 0;
}

/* "2 MPI ranks x " for a run made under mpirun (its event "parallel",
** src/parallel/session.c), else "". */
static const char *run_ranks(dt_trace *trace, const dt_trace_run_info *r, char *out, size_t size)
{
    dt_error ignored = {0};
    int ranks;
    out[0] = '\0';
    if (dt_trace_read_ranks(trace, r->id, &ranks, &ignored) == 1)
        snprintf(out, size, "%d MPI rank%s x ", ranks, ranks == 1 ? "" : "s");
    return out;
}

static void print_run(dt_trace *trace, const dt_trace_run_info *r)
{
    char convention[160], ranks[32];
    printf("run %" PRId64 ": %s%s%s, %s, %s, %s%d thread%s, %s\n", r->id, r->scene_name,
           r->case_name[0] ? " / " : "", r->case_name, dt_integrator_name(r->integrator),
           dt_scene_text_convention_text(r->scene_text, r->convention, convention, sizeof convention),
           run_ranks(trace, r, ranks, sizeof ranks), r->options.threads,
           r->options.threads == 1 ? "" : "s",
           r->options.nondeterministic ? "non-deterministic" : "deterministic");
    printf("  %d particles, %d walls, dt %.6g s, duration %.6g s\n", r->particle_count,
           r->wall_count, r->time_step, r->duration);
    printf("  %" PRId64 " hashes (stride %u, last step %" PRIu64 "), %" PRId64
           " snapshots (every %" PRIu64 " steps, last %" PRIu64 ")\n", r->hash_rows, r->hash_stride,
           r->hash_rows ? r->last_hash_step : 0, r->snapshot_rows, r->snapshot_every,
           r->snapshot_rows ? r->last_snapshot_step : 0);
    printf("  status %s; started %s, ended %s%s\n", r->status, r->started_utc,
           r->ended_utc ? r->ended_utc : "-", r->resumed ? " (resumed)" : "");
    if (r->wall_milliseconds >= 0) {
        char resumptions[64] = "";
        if (r->resumed)
            snprintf(resumptions, sizeof resumptions, ", the run's and its %d resumption%s", r->resumed,
                     r->resumed == 1 ? "" : "s");
        printf("  wall time %.1f s%s\n", 1e-3 * (double)r->wall_milliseconds, resumptions);
    }
    printf("  build demtrace %s, %s, %s, flags \"%s\", cpu %s\n", r->build_version,
           r->build_compiler, r->build_type, r->build_flags, r->cpu_model);
    printf("  scene %s%s\n", r->scene_source && r->scene_source[0] ? r->scene_source : "(built in code)",
           r->scene_text ? "" : ", text not recorded");
}

int dt_cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    dt_error err = {0};
    int rc = parse("info", dt_cmd_info_usage, argc, argv, NULL, 0, &path, &err);
    if (rc) return rc > 0 ? 0 : dt_cli_report("info", &err);
    dt_trace *trace = dt_trace_open(path, &err);
    if (!trace) return dt_cli_report("info", &err);
    int64_t *ids;
    int count;
    rc = dt_trace_list_runs(trace, &ids, &count, &err);
    if (rc == 0) printf("%s: %d run%s\n", path, count, count == 1 ? "" : "s");
    for (int k = 0; rc == 0 && k < count; k++) {
        dt_trace_run_info info;
        rc = dt_trace_run_info_read(trace, ids[k], &info, &err);
        if (rc == 0) print_run(trace, &info);
        dt_trace_run_info_free(&info);
    }
    if (rc == 0) free(ids);
    dt_trace_close(trace);
    return rc ? dt_cli_report("info", &err) : 0;
}

int dt_cmd_verify(int argc, char **argv)
{
    int run = 0, threads = 0;
    bool replay = false;
    const dt_arg table[] = {
        {"--run", DT_ARG_COUNT, &run, 1}, {"--replay", DT_ARG_FLAG, &replay, 0},
        {"--threads", DT_ARG_COUNT, &threads, 1},
    };
    const char *path = NULL;
    dt_error err = {0};
    int rc = parse("verify", dt_cmd_verify_usage, argc, argv, DT_ARG_TABLE(table), &path, &err);
    if (rc) return rc > 0 ? 0 : dt_cli_report("verify", &err);
    dt_verify_options o = {.run = run, .replay = replay, .threads = threads};
    dt_verify_report report;
    if (dt_trace_verify(path, &o, &report, &err)) return dt_cli_report("verify", &err);
    printf("%s: %s\n", path, report.integrity);
    int status = report.integrity_ok ? 0 : 1;
    for (int k = 0; k < report.run_count; k++) {
        const dt_verify_run *v = &report.runs[k];
        printf("run %" PRId64 ": %s\n", v->id, v->verdict);
        if (v->outcome == DT_VERIFY_UNCHECKED) status = 2;
        else if (v->outcome == DT_VERIFY_FAIL && status == 0) status = 1;
    }
    dt_verify_report_free(&report);
    return status;
}
