/*
** The determinism audit (see include/demtrace/audit.h).
**
** Each run writes its own run into the one trace (a study). While it runs, a
** collector output keeps its final KPIs and the last sample of each KPI
** series, which are the values whose spread the report gives. Hash
** agreement is read back from the trace afterwards: every run against the
** first deterministic run (or the first run when there is none), step by
** step, over the steps both recorded. The verdict holds only the
** deterministic runs to it: a non-deterministic run that differs is what
** the audit measures, not a failure.
*/
#include "demtrace/audit.h"
#include "demtrace/perturb.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"
#include "run/progress.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_KPIS 64

typedef struct audit_run {
    int threads, repetition;
    bool nondeterministic;
    int64_t id;
    double seconds;
    int kpi_count;
    char names[MAX_KPIS][DT_NAME_MAX * 2];
    double values[MAX_KPIS];
    /* against the reference run */
    bool agrees;
    uint64_t first_difference, compared;
} audit_run;

static void remember(audit_run *run, const char *name, double value)
{
    for (int k = 0; k < run->kpi_count; k++)
        if (strcmp(run->names[k], name) == 0) {
            run->values[k] = value;
            return;
        }
    if (run->kpi_count == MAX_KPIS) return;
    snprintf(run->names[run->kpi_count], sizeof run->names[0], "%s", name);
    run->values[run->kpi_count++] = value;
}

static int collect_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                       dt_error *err)
{
    (void)w, (void)err;
    for (int k = 0; k < count; k++) remember(self, names[k], values[k]);
    return 0;
}

static int collect_final(void *self, const dt_world *w, const char *name, double value, const char *details,
                         dt_error *err)
{
    (void)w, (void)details, (void)err;
    remember(self, name, value);
    return 0;
}

static int run_one(const dt_audit_options *o, const dt_scene *scene, audit_run *run, bool first, dt_error *err)
{
    dt_run_options options = {.threads = run->threads, .nondeterministic = run->nondeterministic};
    dt_world *world = dt_world_create(scene, &options, err);
    if (!world) return -1;
    dt_trace_options trace_options = dt_default_trace_options();
    if (o->hash_stride) trace_options.hash_stride = o->hash_stride;
    dt_trace_output *trace = first ? dt_trace_output_open(o->trace_path, &trace_options, o->force, err)
                                   : dt_trace_output_open_study(o->trace_path, &trace_options, err);
    if (!trace) {
        dt_world_destroy(world);
        return -1;
    }
    dt_output trace_out = dt_trace_output_make(trace);
    dt_output collector = {.self = run, .kpi = collect_kpi, .final_kpi = collect_final};
    dt_output_fan fan = {.outputs = {&trace_out, &collector}, .count = 2};
    dt_output out = dt_output_fan_make(&fan);
    dt_perturb_output perturb;
    dt_perturb_wrap(&perturb, "demtrace audit: --perturb", first ? NULL : o->perturb, world, &out);
    char command[256];
    snprintf(command, sizeof command, "demtrace audit %s (threads %d, %s, repetition %d)", o->scene_path,
             run->threads, run->nondeterministic ? "nondet" : "det", run->repetition + 1);
    dt_run_identity id = {.scene = scene, .options = options, .command_line = command};
    dt_run_control control = {.stop_after_step = o->steps, .quiet = true};
    double started = dt_monotonic_seconds();
    int rc = dt_run_world(world, &id, &out, &control, err);
    run->seconds = dt_monotonic_seconds() - started;
    run->id = dt_trace_output_run(trace);
    dt_trace_output_close(trace);
    dt_world_destroy(world);
    return rc;
}

/* Steps recorded by both runs, in order: first difference of the state hash. */
static int compare_hashes(dt_trace *trace, const audit_run *reference, audit_run *run, dt_error *err)
{
    dt_step_hash *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    int rc = dt_trace_read_hashes(trace, reference->id, 0, UINT64_MAX, &a, &na, err);
    if (rc == 0) rc = dt_trace_read_hashes(trace, run->id, 0, UINT64_MAX, &b, &nb, err);
    run->agrees = true;
    run->compared = 0;
    for (size_t i = 0, j = 0; rc == 0 && i < na && j < nb;) {
        if (a[i].step < b[j].step) { i++; continue; }
        if (b[j].step < a[i].step) { j++; continue; }
        run->compared++;
        if (a[i].state != b[j].state) {
            run->agrees = false;
            run->first_difference = a[i].step;
            break;
        }
        i++, j++;
    }
    free(a);
    free(b);
    return rc;
}

typedef struct spread {
    double mean, std, range;
    int n;
} spread;

static spread spread_of(const audit_run *runs, int count, bool nondet, const char *name)
{
    double values[1024];
    int n = 0;
    for (int r = 0; r < count && n < 1024; r++) {
        if (runs[r].nondeterministic != nondet) continue;
        for (int k = 0; k < runs[r].kpi_count; k++)
            if (strcmp(runs[r].names[k], name) == 0) values[n++] = runs[r].values[k];
    }
    spread s = {0, 0, 0, n};
    if (n == 0) return s;
    /* summed about the first value, so that equal values have exactly that
    ** mean and a spread of exactly 0 (a sum of value / n can miss the value
    ** by an ulp: six runs of 442 contacts had std 6.2e-14) */
    double lo = values[0], hi = values[0], about_first = 0;
    for (int k = 0; k < n; k++) {
        about_first += values[k] - values[0];
        if (values[k] < lo) lo = values[k];
        if (values[k] > hi) hi = values[k];
    }
    s.mean = values[0] + about_first / n;
    for (int k = 0; k < n; k++) s.std += (values[k] - s.mean) * (values[k] - s.mean);
    s.std = n > 1 ? sqrt(s.std / (n - 1)) : 0.0;
    s.range = hi - lo;
    return s;
}

static double mean_seconds(const audit_run *runs, int count, bool nondet, int threads)
{
    double sum = 0;
    int n = 0;
    for (int r = 0; r < count; r++)
        if (runs[r].nondeterministic == nondet && runs[r].threads == threads) sum += runs[r].seconds, n++;
    return n ? sum / n : NAN;
}

/* The first deterministic run whose hashes differ from the reference's
** (itself deterministic), or NULL. */
static const audit_run *broken_determinism(const audit_run *runs, int count)
{
    if (runs[0].nondeterministic) return NULL;
    for (int r = 0; r < count; r++)
        if (!runs[r].nondeterministic && !runs[r].agrees) return &runs[r];
    return NULL;
}

static void print_verdict(FILE *f, const audit_run *runs, int count, const audit_run *reference)
{
    const audit_run *broken = broken_determinism(runs, count);
    int det = 0, nondet_differ = 0;
    for (int r = 0; r < count; r++) {
        det += !runs[r].nondeterministic;
        nondet_differ += runs[r].nondeterministic && !runs[r].agrees;
    }
    if (broken)
        fprintf(f, "\nFAIL: deterministic run %lld (%d thread%s, repetition %d) differs from run %lld first "
                "at step %llu: the deterministic mode did not repeat its bits\n", (long long)broken->id,
                broken->threads, broken->threads == 1 ? "" : "s", broken->repetition + 1,
                (long long)reference->id, (unsigned long long)broken->first_difference);
    else if (det)
        fprintf(f, "\nPASS: the %d deterministic run%s %s run %lld's state hash at every step both "
                "recorded%s\n", det, det == 1 ? "" : "s", det == 1 ? "is" : "have", (long long)reference->id,
                nondet_differ ? "; the non-deterministic runs that differ are not held to it" : "");
    else
        fprintf(f, "\nno deterministic run: none is held to repeat run %lld's bits\n",
                (long long)reference->id);
}

/* The report, into a memory stream so it can be printed and stored alike. */
static char *write_report(const dt_audit_options *o, const dt_scene *scene, const audit_run *runs, int count,
                          const audit_run *reference)
{
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    if (!f) return NULL;
    fprintf(f, "audit of %s%s%s: %d runs into %s\n", scene->name, scene->case_name[0] ? " / " : "",
            scene->case_name, count, o->trace_path);
    fprintf(f, "\nhash agreement against run %lld (%d thread%s, %s):\n", (long long)reference->id,
            reference->threads, reference->threads == 1 ? "" : "s", reference->nondeterministic ? "nondet" : "det");
    fprintf(f, "  %-5s %-7s %-6s %-4s %-10s %s\n", "run", "threads", "mode", "rep", "wall s", "hashes");
    for (int r = 0; r < count; r++) {
        const audit_run *a = &runs[r];
        char verdict[96];
        if (a->agrees) snprintf(verdict, sizeof verdict, "all %llu equal", (unsigned long long)a->compared);
        else snprintf(verdict, sizeof verdict, "differ first at step %llu", (unsigned long long)a->first_difference);
        fprintf(f, "  %-5lld %-7d %-6s %-4d %-10.3f %s\n", (long long)a->id, a->threads,
                a->nondeterministic ? "nondet" : "det", a->repetition + 1, a->seconds, verdict);
    }
    const bool modes[2] = {false, true};
    fprintf(f, "\nKPIs (final values) per mode: mean, standard deviation, max - min:\n");
    for (int k = 0; k < runs[0].kpi_count; k++) {
        for (int m = 0; m < 2; m++) {
            spread s = spread_of(runs, count, modes[m], runs[0].names[k]);
            if (s.n == 0) continue;
            fprintf(f, "  %-44s %-6s n=%-3d mean %-12.6g std %-10.3g range %.3g\n", runs[0].names[k],
                    modes[m] ? "nondet" : "det", s.n, s.mean, s.std, s.range);
        }
    }
    if (o->deterministic && o->nondeterministic) {
        fprintf(f, "\ncost of determinism (mean wall time det / nondet at the same thread count):\n");
        for (int t = 0; t < o->thread_count; t++) {
            double det = mean_seconds(runs, count, false, o->threads[t]);
            double nondet = mean_seconds(runs, count, true, o->threads[t]);
            fprintf(f, "  %2d thread%s  det %.3f s, nondet %.3f s, ratio %.3f\n", o->threads[t],
                    o->threads[t] == 1 ? " " : "s", det, nondet, det / nondet);
        }
    }
    print_verdict(f, runs, count, reference);
    fclose(f);
    return text;
}

int dt_audit(const dt_audit_options *o, FILE *report, dt_error *err)
{
    dt_scene scene;
    dt_scene_init(&scene);
    if (dt_scene_load(o->scene_path, o->overrides, o->override_count, o->case_name, &scene, err)) {
        dt_scene_free(&scene);
        return -1;
    }
    int modes = (o->deterministic ? 1 : 0) + (o->nondeterministic ? 1 : 0);
    int count = modes * o->thread_count * o->repeat;
    audit_run *runs = calloc((size_t)(count > 0 ? count : 1), sizeof *runs);
    int rc = runs ? 0 : dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    int r = 0;
    for (int m = 0; m < 2 && rc == 0; m++) {
        bool nondet = m == 1;
        if ((nondet && !o->nondeterministic) || (!nondet && !o->deterministic)) continue;
        for (int t = 0; t < o->thread_count && rc == 0; t++)
            for (int k = 0; k < o->repeat && rc == 0; k++, r++) {
                runs[r] = (audit_run){.threads = o->threads[t], .repetition = k, .nondeterministic = nondet};
                rc = run_one(o, &scene, &runs[r], r == 0, err);
            }
    }
    char *text = NULL;
    if (rc == 0) {
        dt_trace *trace = dt_trace_open(o->trace_path, err);
        rc = trace ? 0 : -1;
        for (int k = 0; k < count && rc == 0; k++) rc = compare_hashes(trace, &runs[0], &runs[k], err);
        dt_trace_close(trace);
    }
    if (rc == 0) {
        text = write_report(o, &scene, runs, count, &runs[0]);
        if (!text) rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory for the audit report");
    }
    if (rc == 0) {
        fputs(text, report);
        rc = dt_trace_store_report(o->trace_path, "audit", text, err);
    }
    if (rc == 0 && broken_determinism(runs, count)) rc = 1;
    free(text);
    free(runs);
    dt_scene_free(&scene);
    return rc;
}
