/*
** diff: a run against a golden trace (see include/demtrace/diff.h).
**
** The bits come from bisect's search (dt_bisect_runs), the KPIs from both
** traces' tables, the field error norms from the last snapshot both runs
** share: restored, not re-executed, so that they are the golden's recorded
** bits even when this build could not reproduce them.
*/
#include "demtrace/diff.h"

#include "compare/bisect_internal.h"
#include "compare/state_diff.h"
#include "trace/trace_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Names of the run's final KPIs, appended to `names` (deduplicated). */
static int final_names(dt_trace *trace, int64_t run, char (*names)[DT_NAME_MAX], int *count, dt_error *err)
{
    dt_store *s = &trace->store;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT name FROM kpi_final WHERE run = ?1 ORDER BY name", err)) return -1;
    const char *doing = "listing the final KPIs";
    int row = dt_store_query(s, st, doing, err, "i", run);
    for (; row > 0; row = dt_store_next(s, st, doing, err)) {
        const char *name = dt_store_text(st, 0);
        bool known = false;
        for (int k = 0; k < *count && !known; k++) known = strcmp(names[k], name) == 0;
        if (!known && *count < DT_DIFF_KPIS) snprintf(names[(*count)++], DT_NAME_MAX, "%s", name);
    }
    sqlite3_finalize(st);
    return row < 0 ? -1 : 0;
}

static int series_names(dt_trace *trace, int64_t run, char (*names)[DT_NAME_MAX], int *count, dt_error *err)
{
    char **list;
    int n;
    if (dt_trace_kpi_names(trace, run, &list, &n, err)) return -1;
    for (int k = 0; k < n; k++) {
        bool known = false;
        for (int m = 0; m < *count && !known; m++) known = strcmp(names[m], list[k]) == 0;
        if (!known && *count < DT_DIFF_KPIS) snprintf(names[(*count)++], DT_NAME_MAX, "%s", list[k]);
    }
    dt_trace_free_names(list, n);
    return 0;
}

/* |a - b|, with two NaNs equal and one NaN infinitely far. */
static double distance(double a, double b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b) ? 0 : INFINITY;
    return fabs(a - b);
}

static void judge(dt_kpi_diff *d, const dt_golden_tolerances *t)
{
    d->band = d->final ? dt_golden_kpi_band(t, d->name) : -1;
    if (d->band >= 0) {
        /* NaN bounds pass nothing */
        d->rel_tol = NAN;
        d->pass = d->in_run && d->in_golden &&
                  (d->abs_diff == 0 || fabs(d->run - t->band_centre[d->band]) <= t->band_half[d->band]);
        return;
    }
    d->rel_tol = dt_golden_kpi_rel(t, d->name);
    bool within_rel = !isnan(d->rel_tol) && d->rel_diff <= d->rel_tol;
    bool within_abs = !isnan(t->kpi_abs) && d->abs_diff <= t->kpi_abs;
    d->pass = d->in_run && d->in_golden && (d->abs_diff == 0 || within_rel || within_abs);
}

static int diff_final(dt_rerun *run, dt_rerun *golden, dt_kpi_diff *d, dt_error *err)
{
    int in_run = dt_trace_read_kpi_final(run->trace, run->info.id, d->name, &d->run, NULL, err);
    if (in_run < 0) return -1;
    int in_golden = dt_trace_read_kpi_final(golden->trace, golden->info.id, d->name, &d->golden, NULL, err);
    if (in_golden < 0) return -1;
    d->final = true;
    d->in_run = in_run > 0, d->in_golden = in_golden > 0;
    if (!d->in_run || !d->in_golden) return 0;
    d->compared = 1;
    d->abs_diff = distance(d->run, d->golden);
    d->rel_diff = d->abs_diff == 0 ? 0 : d->abs_diff / fabs(d->golden);
    return 0;
}

static int diff_series(dt_rerun *run, dt_rerun *golden, dt_kpi_diff *d, dt_error *err)
{
    dt_kpi_sample *r = NULL, *g = NULL;
    size_t nr = 0, ng = 0;
    int rc = dt_trace_read_kpi_series(run->trace, run->info.id, d->name, &r, &nr, err);
    if (rc == 0) rc = dt_trace_read_kpi_series(golden->trace, golden->info.id, d->name, &g, &ng, err);
    d->in_run = nr > 0, d->in_golden = ng > 0;
    double scale = 0;
    for (size_t k = 0; k < ng; k++)
        if (isfinite(g[k].value) && fabs(g[k].value) > scale) scale = fabs(g[k].value);
    for (size_t kr = 0, kg = 0; rc == 0 && kr < nr && kg < ng;) {
        if (r[kr].step < g[kg].step) { kr++; continue; }
        if (g[kg].step < r[kr].step) { kg++; continue; }
        double dd = distance(r[kr].value, g[kg].value);
        if (d->compared++ == 0 || dd > d->abs_diff) {
            d->abs_diff = dd;
            d->worst_step = r[kr].step;
            d->run = r[kr].value, d->golden = g[kg].value;
        }
        kr++, kg++;
    }
    d->rel_diff = d->abs_diff == 0 ? 0 : d->abs_diff / scale;
    free(r);
    free(g);
    return rc;
}

static int diff_kpis(dt_rerun *run, dt_rerun *golden, dt_diff_result *out, dt_error *err)
{
    char names[DT_DIFF_KPIS][DT_NAME_MAX];
    int finals = 0, all = 0;
    if (final_names(run->trace, run->info.id, names, &finals, err) ||
        final_names(golden->trace, golden->info.id, names, &finals, err))
        return -1;
    all = finals;
    if (series_names(run->trace, run->info.id, names, &all, err) ||
        series_names(golden->trace, golden->info.id, names, &all, err))
        return -1;
    for (int k = 0; k < all; k++) {
        dt_kpi_diff *d = &out->kpis[out->kpi_count++];
        memset(d, 0, sizeof *d);
        /* the precision tells gcc what the array already bounds: for aarch64 it
        ** otherwise warns of a 4095-byte name (-Wformat-truncation) */
        snprintf(d->name, sizeof d->name, "%.*s", DT_NAME_MAX - 1, names[k]);
        int rc = k < finals ? diff_final(run, golden, d, err) : diff_series(run, golden, d, err);
        if (rc) return -1;
        judge(d, &out->tol);
        if (!d->in_run) out->missing_from_run++;
        else if (!d->in_golden) out->missing_from_golden++;
        else out->kpis_compared++, out->kpis_failed += !d->pass;
    }
    return 0;
}

static int diff_fields(dt_rerun *run, dt_rerun *golden, dt_diff_result *out, dt_error *err)
{
    uint64_t last = dt_rerun_last_step(run) < dt_rerun_last_step(golden) ? dt_rerun_last_step(run)
                                                                         : dt_rerun_last_step(golden);
    uint64_t at;
    int found = dt_rerun_common_snapshot(run, golden, last, &at, err);
    if (found <= 0) return found;
    if (dt_rerun_restore_at(run, at, err) || dt_rerun_restore_at(golden, at, err)) return -1;
    dt_state_diff_compute(run->world, golden->world, &out->fields);
    out->fields_valid = true;
    const dt_golden_tolerances *t = &out->tol;
    out->fields_pass = !isnan(t->position_abs) && out->fields.position_max <= t->position_abs &&
                       (isnan(t->velocity_abs) || out->fields.velocity_max <= t->velocity_abs);
    return 0;
}

/* The names of up to three KPIs with in_run == in_run and in_golden ==
** in_golden and pass == pass, "a, b, c and 2 more". */
static void kpi_names(const dt_diff_result *out, bool in_run, bool in_golden, bool pass, char *text,
                      size_t size)
{
    int listed = 0, more = 0;
    size_t used = 0;
    text[0] = '\0';
    for (int k = 0; k < out->kpi_count; k++) {
        const dt_kpi_diff *d = &out->kpis[k];
        if (d->in_run != in_run || d->in_golden != in_golden || d->pass != pass) continue;
        if (listed == 3) { more++; continue; }
        used += (size_t)snprintf(text + used, size - used, "%s%s", listed ? ", " : "", d->name);
        if (used >= size) used = size - 1;
        listed++;
    }
    if (more) snprintf(text + used, size - used, " and %d more", more);
}

/* "4 KPIs missing from the run (a, b, c and 1 more)", with the same for
** the golden after a "; "; "" when none is missing. */
static void missing_clause(const dt_diff_result *out, char *text, size_t size)
{
    char names[2][320];
    kpi_names(out, false, true, false, names[0], sizeof names[0]);
    kpi_names(out, true, false, false, names[1], sizeof names[1]);
    const int counts[2] = {out->missing_from_run, out->missing_from_golden};
    const char *from[2] = {"run", "golden"};
    size_t used = 0;
    text[0] = '\0';
    for (int k = 0; k < 2; k++) {
        if (!counts[k]) continue;
        used += (size_t)snprintf(text + used, size - used, "%s%d KPI%s missing from the %s (%s)",
                                 used ? "; " : "", counts[k], counts[k] == 1 ? "" : "s", from[k], names[k]);
        if (used >= size) return;
    }
}

/* Where the bits were compared: "at the 201 steps both recorded". */
static void compared_steps(const dt_bisect_result *b, char *text, size_t size)
{
    snprintf(text, size, "at the %llu step%s both recorded", (unsigned long long)b->common_steps,
             b->common_steps == 1 ? "" : "s");
}

static void verdict(dt_diff_result *out)
{
    const dt_bisect_result *b = &out->bits;
    out->ends_pass = b->a.last_step == b->b.last_step && strcmp(b->a.status, "completed") == 0;
    char steps[96], missing[700];
    compared_steps(b, steps, sizeof steps);
    missing_clause(out, missing, sizeof missing);
    bool kpis_equal = !missing[0] && out->kpis_failed == 0;
    if (b->a.perturbed || b->b.perturbed) {
        /* a bit flipped on purpose: whatever the record shows, that run is
        ** not the other's physics; with equal records the flip healed
        ** between two recorded steps, which the stride hides */
        const dt_run_summary *flipped = b->a.perturbed ? &b->a : &b->b;
        out->pass = false;
        char shown[160];
        if (out->identical)
            snprintf(shown, sizeof shown, "; no recorded hash shows the flipped bit (it healed between two "
                     "recorded steps, or came after the last)");
        else
            snprintf(shown, sizeof shown, "; the bits differ first at step %llu",
                     (unsigned long long)b->first_step);
        snprintf(out->verdict, sizeof out->verdict, "FAIL: the %s records a perturbation (a bit flipped on "
                 "purpose after step %llu, event \"%s\"), so it is not the %s's physics%s",
                 b->a.perturbed ? "run" : "golden", (unsigned long long)flipped->perturbed_step,
                 DT_PERTURBATION_EVENT, b->a.perturbed ? "golden" : "run", shown);
        return;
    }
    if (out->identical && out->ends_pass && kpis_equal) {
        out->pass = true;
        char strides[160] = "";
        if (!b->same_steps)
            snprintf(strides, sizeof strides, " %s (hash strides %u and %u)", steps, b->a.hash_stride,
                     b->b.hash_stride);
        snprintf(out->verdict, sizeof out->verdict, "PASS: bit-identical to the golden%s%s", strides,
                 out->judged_by_bits ? "" : " (even though the builds differ)");
        return;
    }
    if (out->judged_by_bits) {
        out->pass = false;
        if (!out->ends_pass)
            snprintf(out->verdict, sizeof out->verdict, "FAIL: the run ended at step %llu (%s), the "
                     "golden at step %llu", (unsigned long long)b->a.last_step, b->a.status,
                     (unsigned long long)b->b.last_step);
        else if (!out->identical) {
            char axes[128], where[192];
            dt_build_differences_list(out->build_differences, axes, sizeof axes);
            if (out->build_differences)
                snprintf(where, sizeof where, "across builds that differ in %s, where they are promised to "
                         "hold", axes);
            else
                snprintf(where, sizeof where, "on the golden's own build");
            snprintf(out->verdict, sizeof out->verdict, "FAIL: the bits differ %s (first at step %llu): "
                     "the physics changed%s; if that is intended, regenerate the golden traces "
                     "(scripts/regenerate-golden.sh) and say why in the commit", where,
                     (unsigned long long)b->first_step,
                     out->build_differences & ~(unsigned)DT_DIFFERS_SOURCE
                         ? ", or the build broke the promise (docs/determinism.md)" : "");
        }
        else if (missing[0])
            snprintf(out->verdict, sizeof out->verdict, "FAIL: the bits are identical %s, but %s: a KPI "
                     "that one trace lacks cannot be judged", steps, missing);
        else {
            char names[320];
            kpi_names(out, true, true, false, names, sizeof names);
            snprintf(out->verdict, sizeof out->verdict, "FAIL: the bits are identical %s, but %d KPI%s "
                     "differ%s from the golden's (%s): the KPI measurement changed", steps,
                     out->kpis_failed, out->kpis_failed == 1 ? "" : "s", out->kpis_failed == 1 ? "s" : "",
                     names);
        }
        return;
    }
    if (missing[0]) {
        out->pass = false;
        snprintf(out->verdict, sizeof out->verdict, "FAIL: the builds differ and %s: a KPI that one trace "
                 "lacks cannot be judged by tolerances", missing);
        return;
    }
    if (!out->tol.present || isnan(out->tol.kpi_rel) || isnan(out->tol.position_abs)) {
        out->pass = false;
        snprintf(out->verdict, sizeof out->verdict, "FAIL: the builds differ and the golden states no "
                 "tolerances (kpi_rel_tol, position_abs_tol in its golden table) to judge by");
        return;
    }
    out->pass = out->kpis_failed == 0 && out->fields_valid && out->fields_pass && out->ends_pass;
    if (out->pass)
        snprintf(out->verdict, sizeof out->verdict, "PASS by tolerances (the builds differ; bits %s)",
                 out->identical ? "identical" : "differ");
    else
        snprintf(out->verdict, sizeof out->verdict, "FAIL by tolerances (the builds differ): %d KPI%s "
                 "beyond tolerance, fields %s, end %s", out->kpis_failed, out->kpis_failed == 1 ? "" : "s",
                 !out->fields_valid ? "not compared" : out->fields_pass ? "within" : "beyond",
                 out->ends_pass ? "the same" : "differs");
}

int dt_diff_run(const char *run_path, const char *golden_path, const dt_diff_options *o,
                dt_diff_result *out, dt_error *err)
{
    dt_diff_options defaults = {0};
    if (!o) o = &defaults;
    memset(out, 0, sizeof *out);
    dt_bisect_options bo = {.run_a = o->run, .run_b = o->golden_run, .scene_a = o->scene,
                            .scene_b = o->golden_scene};
    dt_trace *tr = NULL, *tg = NULL;
    dt_rerun run, golden;
    int rc = dt_bisect_open(run_path, golden_path, &bo, &tr, &tg, &run, &golden, err);
    if (rc == 0) rc = dt_golden_read(tg, &out->tol, err);
    if (rc == 0) rc = dt_bisect_runs(&run, &golden, &out->bits, err);
    if (rc == 0) {
        /* only the steps both recorded can be compared: a run hashed at
        ** another stride can still be bit-identical */
        out->identical = !out->bits.differ;
        out->build_differences = out->bits.build_differences;
        out->judged_by_bits = dt_bits_promised(out->build_differences);
        rc = diff_kpis(&run, &golden, out, err);
    }
    if (rc == 0) rc = diff_fields(&run, &golden, out, err);
    if (rc == 0) verdict(out);
    dt_bisect_close(tr, tg, &run, &golden);
    return rc;
}
