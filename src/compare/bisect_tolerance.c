/*
** Tolerance-mode bisect (see include/demtrace/bisect.h): for runs that can
** never agree bit for bit, the first step where the chosen norm of the
** position difference exceeds a tolerance, and how the difference grows.
**
** With equal time steps both runs are re-executed side by side from their
** step-0 snapshots and compared after every step (the exact first step
** beyond the tolerance). With different time steps no step of one run is a
** state of the other, so the runs are compared where both recorded a state
** at the same simulated time: their common snapshot times (restored, not
** re-executed), which is as fine as the coarser snapshot grid allows.
*/
#include "common/out_file.h"
#include "compare/bisect_internal.h"

#include "compare/state_diff.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct tolerance_run {
    dt_tolerance_result *out;
    FILE *series;
    uint64_t every;   /* 0: every sample is a row */
} tolerance_run;

static void sample(tolerance_run *t, dt_rerun *a, dt_rerun *b, bool last_one)
{
    dt_tolerance_result *out = t->out;
    dt_state_diff norms;
    dt_state_norms(a->world, b->world, &norms);
    bool rms = out->norm == DT_NORM_RMS;
    dt_growth_row row = {.step_a = a->world->step, .step_b = b->world->step,
                         .time = (double)a->world->step * a->world->dt,
                         .position = rms ? norms.position_rms : norms.position_max,
                         .velocity = rms ? norms.velocity_rms : norms.velocity_max};
    bool first = out->samples++ == 0;
    bool exceeds = !out->exceeded && !(row.position <= out->tolerance);  /* NaN exceeds */
    if (exceeds) {
        out->exceeded = true;
        out->first = row;
        dt_state_diff_compute(a->world, b->world, &out->at_first);
    }
    if (first || !(row.position <= out->largest.position)) out->largest = row;
    out->last = row;
    for (int l = 0; l < out->levels; l++)
        if (out->reached[l].step_a == UINT64_MAX && row.position >= out->level[l]) out->reached[l] = row;
    bool write = t->every == 0 || row.step_a % t->every == 0 || exceeds || last_one;
    if (t->series && write) {
        fprintf(t->series, "%" PRIu64 ",%" PRIu64 ",%.17g,%.17g,%.17g\n", row.step_a, row.step_b,
                row.time, row.position, row.velocity);
        out->series_rows++;
    }
}

static int side_by_side(tolerance_run *t, dt_rerun *a, dt_rerun *b, dt_error *err)
{
    uint64_t end = dt_rerun_last_step(a) < dt_rerun_last_step(b) ? dt_rerun_last_step(a)
                                                                : dt_rerun_last_step(b);
    if (dt_rerun_seek(a, 0, err) || dt_rerun_seek(b, 0, err)) return -1;
    for (;;) {
        sample(t, a, b, a->world->step == end);
        if (a->world->step >= end) return 0;
        if (dt_rerun_step(a, err) || dt_rerun_step(b, err)) return -1;
    }
}

static int at_common_times(tolerance_run *t, dt_rerun *a, dt_rerun *b, dt_error *err)
{
    uint64_t *sa = NULL, *sb = NULL;
    size_t na = 0, nb = 0;
    int rc = dt_rerun_snapshot_steps(a, &sa, &na, err);
    if (rc == 0) rc = dt_rerun_snapshot_steps(b, &sb, &nb, err);
    double dta = a->info.time_step, dtb = b->info.time_step;
    double close = 1e-9 * fmin(dta, dtb);
    /* matches first, so that the last one is known when it is sampled */
    size_t matches = 0, *ma = NULL, *mb = NULL;
    if (rc == 0) {
        ma = malloc(sizeof *ma * (na + 1));
        mb = malloc(sizeof *mb * (na + 1));
        if (!ma || !mb) rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    for (size_t ka = 0, kb = 0; rc == 0 && ka < na && kb < nb;) {
        double ta = (double)sa[ka] * dta, tb = (double)sb[kb] * dtb;
        if (fabs(ta - tb) <= close) ma[matches] = ka++, mb[matches++] = kb++;
        else if (ta < tb) ka++;
        else kb++;
    }
    if (rc == 0 && matches == 0)
        rc = dt_fail(err, DT_ERR_INPUT, "%s: run %lld (dt %g s) and %s: run %lld (dt %g s) have no "
                     "snapshot at a common simulated time to compare", t->out->a.path,
                     (long long)a->info.id, dta, t->out->b.path, (long long)b->info.id, dtb);
    for (size_t m = 0; rc == 0 && m < matches; m++) {
        rc = dt_rerun_restore_at(a, sa[ma[m]], err);
        if (rc == 0) rc = dt_rerun_restore_at(b, sb[mb[m]], err);
        if (rc == 0) sample(t, a, b, m + 1 == matches);
    }
    free(ma);
    free(mb);
    free(sa);
    free(sb);
    return rc;
}

int dt_bisect_tolerance(const char *path_a, const char *path_b, const dt_bisect_options *o,
                        dt_tolerance_result *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    if (!(o->tolerance > 0))
        return dt_fail(err, DT_ERR_INPUT, "bisect: --tol: expected a tolerance > 0 m, got %g",
                       o->tolerance);
    out->tolerance = o->tolerance;
    out->norm = o->norm;
    out->levels = 0;
    for (int e = -16; e <= 2 && out->levels < DT_GROWTH_LEVELS; e++) {
        out->level[out->levels] = pow(10.0, e);
        out->reached[out->levels++].step_a = UINT64_MAX;  /* not reached yet */
    }
    dt_trace *ta = NULL, *tb = NULL;
    dt_rerun a, b;
    tolerance_run t = {.out = out};
    dt_out_file series = {.f = NULL};
    int rc = dt_bisect_open(path_a, path_b, o, &ta, &tb, &a, &b, err);
    if (rc == 0) {
        dt_run_summary_fill(&out->a, &a);
        dt_run_summary_fill(&out->b, &b);
        out->build_differences = dt_build_differences(&a.info, &b.info);
        dt_scene_note(&a.info, &b.info, out->scene_note, sizeof out->scene_note);
        double dta = a.info.time_step, dtb = b.info.time_step;
        out->same_time_step = fabs(dta - dtb) <= 1e-12 * fmax(dta, dtb);
        t.every = out->same_time_step ? (o->series_every ? o->series_every
                                         : (uint64_t)(a.use->output.kpi_every > 0 ? a.use->output.kpi_every : 1))
                                      : 0;
        out->series_every = t.every;
    }
    if (rc == 0 && o->series_path) {
        snprintf(out->series_path, sizeof out->series_path, "%s", o->series_path);
        rc = dt_out_file_open(&series, o->series_path, "the growth series", err);
        t.series = series.f;
        if (rc == 0)
            fprintf(t.series, "step_a,step_b,time_s,position_%s_m,velocity_%s_m_per_s\n",
                    dt_norm_name(o->norm), dt_norm_name(o->norm));
    }
    if (rc == 0) rc = out->same_time_step ? side_by_side(&t, &a, &b, err) : at_common_times(&t, &a, &b, err);
    if (t.series && rc == 0) rc = dt_out_file_commit(&series, err);
    dt_out_file_abandon(&series);
    dt_bisect_close(ta, tb, &a, &b);
    return rc;
}
