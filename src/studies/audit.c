/*
** The determinism audit (see include/demtrace/audit.h).
**
** Each run writes its own run into the one trace (a study). While a run
** of this process runs, a collector output keeps its final KPIs and the
** last sample of each KPI series, which are the values whose spread the
** report gives; a run on MPI ranks is another process's (audit_mpi.h), so
** its values are read back from the trace, by the reference run's names.
** Hash agreement is read back from the trace afterwards: every run against
** the first deterministic run (or the first run when there is none), step
** by step, over the steps both recorded. The runs of this process come
** first, so the reference is always one of them. The verdict holds only
** the deterministic runs to it, those on MPI ranks included: a
** non-deterministic run that differs is what the audit measures, not a
** failure; a run on ranks that failed is one, since nothing of it could be
** held to the bits.
*/
#include "demtrace/audit.h"
#include "common/clock.h"
#include "demtrace/perturb.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"
#include "studies/audit_mpi.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_KPIS 64

typedef struct audit_run {
    int ranks;                 /* 1: in this process; more: under mpirun */
    int threads, repetition;
    bool nondeterministic;
    int64_t id;
    double seconds;
    int kpi_count;
    char names[MAX_KPIS][DT_NAME_MAX * 2];
    double values[MAX_KPIS];
    char failure[512];         /* a run on ranks that did not complete: why; else "" */
    double time_limit;         /* s, a run on ranks */
    /* against the reference run */
    bool agrees;
    uint64_t first_difference, compared;
} audit_run;

/* The runs of one mode in this process, or of one rank count. */
typedef struct run_block {
    int ranks;
    bool nondeterministic;
} run_block;

/* What every run of one audit is made from. */
typedef struct audit_plan {
    const dt_audit_options *o;
    const dt_scene *scene;
    char mpirun[PATH_MAX];     /* "" when no run is on ranks */
} audit_plan;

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

static int run_in_process(const audit_plan *plan, audit_run *run, bool first, dt_error *err)
{
    const dt_audit_options *o = plan->o;
    const dt_scene *scene = plan->scene;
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

/* Never the first run: the runs of this process made the trace. */
static int run_on_ranks(const audit_plan *plan, audit_run *run, bool first, dt_error *err)
{
    (void)first;
    dt_audit_mpi_run made;
    if (dt_audit_mpi_run_one(plan->o, plan->mpirun, run->ranks, run->threads, run->time_limit, &made, err))
        return -1;
    run->id = made.id;
    run->seconds = made.seconds;
    snprintf(run->failure, sizeof run->failure, "%s", made.failure);
    return 0;
}

static int make_run(const audit_plan *plan, audit_run *run, bool first, dt_error *err)
{
    return (run->ranks > 1 ? run_on_ranks : run_in_process)(plan, run, first, err);
}

/* A run on ranks: the reference's KPIs as its trace recorded them, the
** final value where there is one, else the series' last sample, as the
** collector keeps them for a run of this process. */
static int read_back_kpis(dt_trace *trace, const audit_run *reference, audit_run *run, dt_error *err)
{
    for (int k = 0; k < reference->kpi_count; k++) {
        const char *name = reference->names[k];
        double value;
        int found = dt_trace_read_kpi_final(trace, run->id, name, &value, NULL, err);
        if (found < 0) return -1;
        if (found) {
            remember(run, name, value);
            continue;
        }
        dt_kpi_sample *series;
        size_t n;
        if (dt_trace_read_kpi_series(trace, run->id, name, &series, &n, err)) return -1;
        if (n) remember(run, name, series[n - 1].value);
        free(series);
    }
    return 0;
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

static double mean_seconds(const audit_run *runs, int count, bool nondet, int ranks, int threads)
{
    double sum = 0;
    int n = 0;
    for (int r = 0; r < count; r++)
        if (runs[r].nondeterministic == nondet && runs[r].ranks == ranks && runs[r].threads == threads &&
            !runs[r].failure[0])
            sum += runs[r].seconds, n++;
    return n ? sum / n : NAN;
}

/* "2 threads", or "3 ranks x 2 threads" for a run on ranks. */
static void describe(const audit_run *run, char *out, size_t size)
{
    int used = run->ranks > 1 ? snprintf(out, size, "%d ranks x ", run->ranks) : 0;
    snprintf(out + used, size - (size_t)used, "%d thread%s", run->threads, run->threads == 1 ? "" : "s");
}

/* The first deterministic run whose hashes differ from the reference's
** (itself deterministic), or that failed, or NULL. */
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
    int det = 0, on_ranks = 0, nondet_differ = 0;
    for (int r = 0; r < count; r++) {
        det += !runs[r].nondeterministic;
        on_ranks += runs[r].ranks > 1;
        nondet_differ += runs[r].nondeterministic && !runs[r].agrees;
    }
    char configuration[64], of_them[48] = "";
    if (broken) describe(broken, configuration, sizeof configuration);
    if (on_ranks) snprintf(of_them, sizeof of_them, " (%d of them on MPI ranks)", on_ranks);
    if (broken && broken->failure[0])
        fprintf(f, "\nFAIL: the run on %s (repetition %d) failed (its row says why), so it could not be held "
                "to run %lld's bits\n", configuration, broken->repetition + 1, (long long)reference->id);
    else if (broken)
        fprintf(f, "\nFAIL: deterministic run %lld (%s, repetition %d) differs from run %lld first at step %llu: "
                "the deterministic mode did not repeat its bits\n", (long long)broken->id, configuration,
                broken->repetition + 1, (long long)reference->id, (unsigned long long)broken->first_difference);
    else if (det)
        fprintf(f, "\nPASS: the %d deterministic run%s%s %s run %lld's state hash at every step both "
                "recorded%s\n", det, det == 1 ? "" : "s", of_them, det == 1 ? "is" : "have",
                (long long)reference->id,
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
    fprintf(f, "  %-5s %-5s %-7s %-6s %-4s %-10s %s\n", "run", "ranks", "threads", "mode", "rep", "wall s",
            "hashes");
    for (int r = 0; r < count; r++) {
        const audit_run *a = &runs[r];
        char id[24] = "-", verdict[600];
        if (a->id) snprintf(id, sizeof id, "%lld", (long long)a->id);
        if (a->failure[0]) snprintf(verdict, sizeof verdict, "failed: %s", a->failure);
        else if (a->agrees) snprintf(verdict, sizeof verdict, "all %llu equal", (unsigned long long)a->compared);
        else snprintf(verdict, sizeof verdict, "differ first at step %llu", (unsigned long long)a->first_difference);
        fprintf(f, "  %-5s %-5d %-7d %-6s %-4d %-10.3f %s\n", id, a->ranks, a->threads,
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
            double det = mean_seconds(runs, count, false, 1, o->threads[t]);
            double nondet = mean_seconds(runs, count, true, 1, o->threads[t]);
            fprintf(f, "  %2d thread%s  det %.3f s, nondet %.3f s, ratio %.3f\n", o->threads[t],
                    o->threads[t] == 1 ? " " : "s", det, nondet, det / nondet);
        }
    }
    bool on_ranks = false;
    for (int k = 0; k < o->rank_count; k++) on_ranks |= o->ranks[k] > 1;
    if (on_ranks) {
        fprintf(f, "\ncost of the ranks (mean wall time of mpirun's job, its start included, against one "
                "process, deterministic, at the same thread count):\n");
        for (int k = 0; k < o->rank_count; k++)
            for (int t = 0; t < o->thread_count && o->ranks[k] > 1; t++) {
                double ranks = mean_seconds(runs, count, false, o->ranks[k], o->threads[t]);
                double one = mean_seconds(runs, count, false, 1, o->threads[t]);
                fprintf(f, "  %2d ranks x %d thread%s  ", o->ranks[k], o->threads[t], o->threads[t] == 1 ? " " : "s");
                if (isnan(ranks)) fprintf(f, "no run completed\n");
                else fprintf(f, "%.3f s, one process %.3f s, ratio %.3f\n", ranks, one, ranks / one);
            }
    }
    print_verdict(f, runs, count, reference);
    fclose(f);
    return text;
}

/* Checked before anything is run: the runs on ranks can be made. */
static int plan_audit(const dt_audit_options *o, audit_plan *plan, dt_error *err)
{
    *plan = (audit_plan){.o = o};
    for (int k = 0; k < o->rank_count; k++)
        if (o->ranks[k] > 1) return dt_audit_mpi_check(o, o->ranks[k], plan->mpirun, sizeof plan->mpirun, err);
    return 0;
}

int dt_audit(const dt_audit_options *o, FILE *report, dt_error *err)
{
    audit_plan plan;
    if (plan_audit(o, &plan, err)) return -1;
    dt_scene scene;
    dt_scene_init(&scene);
    if (dt_scene_load(o->scene_path, o->overrides, o->override_count, o->case_name, &scene, err)) {
        dt_scene_free(&scene);
        return -1;
    }
    plan.scene = &scene;
    /* in run order: this process's modes (the reference is the first
    ** run), then each rank count above 1, deterministic; each at every
    ** thread count, --repeat times */
    run_block blocks[2 + DT_AUDIT_MAX_RANKS];
    int block_count = 0;
    if (o->deterministic) blocks[block_count++] = (run_block){1, false};
    if (o->nondeterministic) blocks[block_count++] = (run_block){1, true};
    for (int k = 0; k < o->rank_count; k++)
        if (o->ranks[k] > 1) blocks[block_count++] = (run_block){o->ranks[k], false};
    int count = block_count * o->thread_count * o->repeat;
    audit_run *runs = calloc((size_t)(count > 0 ? count : 1), sizeof *runs);
    int rc = runs ? 0 : dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    int r = 0;
    for (int b = 0; b < block_count && rc == 0; b++)
        for (int t = 0; t < o->thread_count && rc == 0; t++)
            for (int k = 0; k < o->repeat && rc == 0; k++, r++) {
                runs[r] = (audit_run){.ranks = blocks[b].ranks, .threads = o->threads[t], .repetition = k,
                                      .nondeterministic = blocks[b].nondeterministic};
                /* the runs in this process come first and say how long a run takes */
                double slowest = 0;
                for (int q = 0; q < r; q++)
                    if (runs[q].ranks == 1) slowest = fmax(slowest, runs[q].seconds);
                runs[r].time_limit = o->ranks_timeout > 0 ? o->ranks_timeout : 10.0 * slowest + 60.0;
                rc = make_run(&plan, &runs[r], r == 0, err);
            }
    char *text = NULL;
    if (rc == 0) {
        dt_trace *trace = dt_trace_open(o->trace_path, err);
        rc = trace ? 0 : -1;
        for (int k = 0; k < count && rc == 0; k++) {
            if (runs[k].failure[0]) continue;
            rc = compare_hashes(trace, &runs[0], &runs[k], err);
            if (rc == 0 && runs[k].ranks > 1) rc = read_back_kpis(trace, &runs[0], &runs[k], err);
        }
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
