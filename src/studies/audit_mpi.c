/*
** The audit's runs on MPI ranks, each under mpirun in a child process
** (audit_mpi.h).
**
** A run counts as made on R ranks only when the trace says so: rank 0
** records the event "parallel" ("R MPI ranks x T threads, ...",
** src/parallel/session.c). An mpirun that started R copies of demtrace
** that never became one MPI job (another MPI's launcher, a wrapper that
** drops -np) would otherwise give runs in one process each, whose hashes
** agree with the serial run for the wrong reason.
*/
#include "studies/audit_mpi.h"

#include "common/child_process.h"
#include "common/clock.h"
#include "demtrace/trace.h"
#include "parallel/parallel.h"

#include <ctype.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int dt_audit_mpi_check(const dt_audit_options *o, int ranks, char *mpirun, size_t size, dt_error *err)
{
    if (o->perturb)
        return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --perturb: not with runs on %d ranks (demtrace run "
                       "refuses --perturb under mpirun: it would flip a bit of the state gathered on rank 0, "
                       "which no rank steps); expected --perturb or --ranks above 1, not both", ranks);
    if (!o->deterministic)
        return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: runs on %d ranks are deterministic, held to "
                       "the serial deterministic run's bits; expected --modes det or det,nondet", ranks);
    if (strcmp(o->scene_path, "-") == 0)
        return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: runs on %d ranks read the scene from its "
                       "file; expected a scene file, not - (standard input)", ranks);
    if (!o->demtrace_path)
        return dt_fail(err, DT_ERR_INTERNAL, "demtrace audit: --ranks: no demtrace command for mpirun to start");
    if (!dt_parallel_built())
        return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: runs on %d ranks need MPI, and this build "
                       "has none; expected a build with it (meson setup -Dmpi=enabled, libopenmpi-dev "
                       "installed)", ranks);
    const char *given = getenv(DT_AUDIT_MPIRUN_VARIABLE);
    if (given && given[0]) {
        if (dt_find_program(given, mpirun, size) == 0) return 0;
        return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: %s=%s: %s; expected the path of an mpirun, "
                       "or its name in PATH", DT_AUDIT_MPIRUN_VARIABLE, given,
                       strchr(given, '/') ? "not an executable file" : "not in PATH");
    }
    if (dt_find_program("mpirun", mpirun, size) == 0) return 0;
    return dt_fail(err, DT_ERR_INPUT, "demtrace audit: --ranks: runs on %d ranks need mpirun, which is not in "
                   "PATH; expected Open MPI's mpirun (openmpi-bin) in PATH, or its path in %s", ranks,
                   DT_AUDIT_MPIRUN_VARIABLE);
}

/* The child's argument vector; its words are the audit's options as run's
** (audit_mpi.h). Every word is malloc'd; free with free_words. */
typedef struct words {
    char **items;
    int count;
    bool failed;  /* out of memory on the way */
} words;

static void add(words *w, const char *format, ...) __attribute__((format(printf, 2, 3)));

static void add(words *w, const char *format, ...)
{
    va_list ap;
    va_start(ap, format);
    if (vasprintf(&w->items[w->count], format, ap) < 0) {
        w->items[w->count] = NULL;
        w->failed = true;
    } else {
        w->count++;
    }
    va_end(ap);
}

static void free_words(words *w)
{
    for (int k = 0; k < w->count; k++) free(w->items[k]);
    free(w->items);
}

static int command(const dt_audit_options *o, const char *mpirun, int ranks, int threads, words *w)
{
    /* 19 words at most, two per --set, and the closing NULL */
    w->items = calloc((size_t)(20 + 2 * o->override_count), sizeof *w->items);
    w->count = 0;
    w->failed = !w->items;
    if (w->failed) return -1;
    add(w, "%s", mpirun);
    add(w, "--oversubscribe");  /* more ranks than cores, as a small audit asks */
    add(w, "-np");
    add(w, "%d", ranks);
    add(w, "%s", o->demtrace_path);
    add(w, "run");
    add(w, "%s", o->scene_path);
    add(w, "--trace");
    add(w, "%s", o->trace_path);
    add(w, "--append");
    add(w, "--quiet");
    add(w, "--threads");
    add(w, "%d", threads);
    if (o->case_name) add(w, "--case"), add(w, "%s", o->case_name);
    if (o->steps) add(w, "--steps"), add(w, "%llu", (unsigned long long)o->steps);
    if (o->hash_stride) add(w, "--hash-stride"), add(w, "%u", o->hash_stride);
    for (int k = 0; k < o->override_count; k++)
        add(w, "--set"), add(w, "%s=%s", o->overrides[k].path, o->overrides[k].value);
    return w->failed ? -1 : 0;
}

/* The trace's last run id (0 when it has none). */
static int last_run(const char *path, int64_t *last, dt_error *err)
{
    dt_trace *trace = dt_trace_open(path, err);
    if (!trace) return -1;
    int64_t *ids = NULL;
    int count = 0;
    int rc = dt_trace_list_runs(trace, &ids, &count, err);
    *last = rc == 0 && count ? ids[count - 1] : 0;
    free(ids);
    dt_trace_close(trace);
    return rc;
}

/* What the new run's record says against what was asked: "" when it
** completed on `ranks` ranks, else why not into failure[size]. */
static int check_record(const char *path, int64_t run, int ranks, char *failure, size_t size, dt_error *err)
{
    dt_trace *trace = dt_trace_open(path, err);
    if (!trace) return -1;
    dt_trace_run_info info;
    int rc = dt_trace_run_info_read(trace, run, &info, err);
    if (rc == 0) {
        int recorded = 0;
        int found = dt_trace_read_ranks(trace, run, &recorded, err);
        if (found < 0) rc = -1;
        else if (strcmp(info.status, "completed") != 0)
            snprintf(failure, size, "run %lld's status is \"%s\"", (long long)run, info.status);
        else if (!found)
            snprintf(failure, size, "run %lld records no MPI ranks (no event \"parallel\"): mpirun did not make "
                     "its copies of demtrace one MPI job; expected Open MPI's mpirun, the MPI this build has",
                     (long long)run);
        else if (recorded != ranks)
            snprintf(failure, size, "run %lld ran on %d ranks, not %d", (long long)run, recorded, ranks);
        dt_trace_run_info_free(&info);
    }
    dt_trace_close(trace);
    return rc;
}

/* The line of mpirun's output that says most: the first with a letter in
** it (the failing rank's message comes before mpirun's own banner of
** dashes and its account of the job), or "" when there is none. */
static void first_words(const char *output, char *out, size_t size)
{
    out[0] = '\0';
    for (const char *line = output; *line;) {
        size_t length = strcspn(line, "\n");
        for (size_t k = 0; k < length; k++)
            if (isalpha((unsigned char)line[k])) {
                snprintf(out, size, "%.*s", (int)length, line);
                return;
            }
        line += length + (line[length] == '\n');
    }
}

static void how_it_ended(const dt_child_result *r, char *out, size_t size)
{
    char said[384];
    first_words(r->output, said, sizeof said);
    int used = r->signalled ? snprintf(out, size, "mpirun was killed by signal %d", r->signal)
                            : snprintf(out, size, "mpirun exited with status %d", r->exit_status);
    if (said[0] && used >= 0 && (size_t)used < size) snprintf(out + used, size - (size_t)used, ": %s", said);
}

int dt_audit_mpi_run_one(const dt_audit_options *o, const char *mpirun, int ranks, int threads,
                         double time_limit, dt_audit_mpi_run *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    int64_t before, after;
    if (last_run(o->trace_path, &before, err)) return -1;
    words argv;
    if (command(o, mpirun, ranks, threads, &argv)) {
        free_words(&argv);
        return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    dt_child_result result;
    double started = dt_monotonic_seconds();
    dt_error spawn_err = {0};
    bool started_it = dt_child_run(argv.items, time_limit, &result, &spawn_err) == 0;
    out->seconds = dt_monotonic_seconds() - started;
    int rc = last_run(o->trace_path, &after, err);
    if (rc == 0 && after > before) out->id = after;
    if (rc == 0 && !started_it) snprintf(out->failure, sizeof out->failure, "%.500s", spawn_err.message);
    else if (rc == 0 && result.timed_out)
        snprintf(out->failure, sizeof out->failure, "mpirun had not ended after %.0f s (--ranks-timeout), so it "
                 "was stopped", time_limit);
    else if (rc == 0 && (result.signalled || result.exit_status != 0))
        how_it_ended(&result, out->failure, sizeof out->failure);
    else if (rc == 0 && !out->id)
        snprintf(out->failure, sizeof out->failure, "mpirun exited with status 0 but added no run to %s",
                 o->trace_path);
    else if (rc == 0)
        rc = check_record(o->trace_path, out->id, ranks, out->failure, sizeof out->failure, err);
    if (rc == 0 && out->failure[0] && started_it) {
        fprintf(stderr, "demtrace audit: the run on %d ranks x %d thread%s failed (%s); the output of", ranks,
                threads, threads == 1 ? "" : "s", out->failure);
        for (int k = 0; k < argv.count; k++) fprintf(stderr, " %s", argv.items[k]);
        fprintf(stderr, ":\n%s%s", result.output[0] ? result.output : "(no output)\n",
                result.output_cut ? "\n[... more output dropped]\n" : "");
    }
    if (started_it) dt_child_result_free(&result);
    free_words(&argv);
    return rc;
}
