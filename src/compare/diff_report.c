/*
** The readable report of diff: the bisect report of the bits (the same
** renderer as demtrace bisect), a KPI table, the field norms and one
** verdict line starting with PASS or FAIL.
*/
#include "demtrace/diff.h"

#include "compare/bisect_internal.h"

#include <inttypes.h>
#include <math.h>

static void print_tolerances(FILE *to, const dt_golden_tolerances *t)
{
    if (!t->present) {
        fputs("golden tolerances: none stated (the golden trace has no golden table)\n", to);
        return;
    }
    fprintf(to, "golden tolerances: KPIs relative %.3g (absolute %.3g, %d override%s, %d band%s), "
            "positions %.3g m, velocities %.3g m/s\n", t->kpi_rel, t->kpi_abs, t->overrides,
            t->overrides == 1 ? "" : "s", t->bands, t->bands == 1 ? "" : "s", t->position_abs, t->velocity_abs);
    if (t->toolchain[0]) fprintf(to, "golden made with: %s\n", t->toolchain);
}

static void print_kpi(FILE *to, const dt_kpi_diff *d, const dt_golden_tolerances *t)
{
    const char *mark = d->pass ? "ok" : "BEYOND";
    if (!d->in_run || !d->in_golden) {
        fprintf(to, "  %-42s %-6s only in the %s  MISSING from the %s\n", d->name,
                d->final ? "final" : "series", d->in_run ? "run" : "golden", d->in_run ? "golden" : "run");
        return;
    }
    char tol[32];
    if (isnan(d->rel_tol)) snprintf(tol, sizeof tol, "-");
    else snprintf(tol, sizeof tol, "%.3g", d->rel_tol);
    if (d->final && d->band >= 0)
        fprintf(to, "  %-42s final  golden %.10g, run %.10g; band %.6g +- %.3g  %s\n", d->name, d->golden,
                d->run, t->band_centre[d->band], t->band_half[d->band], mark);
    else if (d->final)
        fprintf(to, "  %-42s final  golden %.10g, run %.10g; diff %.3g, rel %.3g (tol %s)  %s\n", d->name,
                d->golden, d->run, d->abs_diff, d->rel_diff, tol, mark);
    else
        fprintf(to, "  %-42s series %" PRIu64 " samples; max diff %.3g at step %" PRIu64 ", rel %.3g "
                "(tol %s)  %s\n", d->name, d->compared, d->abs_diff, d->worst_step, d->rel_diff, tol, mark);
}

void dt_diff_print(FILE *to, const dt_diff_result *r)
{
    fputs("diff: A = the run, B = the golden\n", to);
    dt_bisect_print(to, &r->bits);
    if (!r->judged_by_bits) {
        char axes[128];
        /* the axes that break the promise; the "builds:" line above lists them all */
        dt_build_differences_list(r->build_differences & ~(unsigned)DT_BITS_HOLD_ACROSS, axes, sizeof axes);
        fprintf(to, "BUILDS DIFFER in %s: the golden's bits are not promised here; judged by its "
                "tolerances\n", axes);
    }
    print_tolerances(to, &r->tol);
    fprintf(to, "KPIs: %d compared, %d beyond tolerance", r->kpis_compared, r->kpis_failed);
    if (r->missing_from_run) fprintf(to, ", %d missing from the run", r->missing_from_run);
    if (r->missing_from_golden) fprintf(to, ", %d missing from the golden", r->missing_from_golden);
    fputc('\n', to);
    for (int k = 0; k < r->kpi_count; k++) print_kpi(to, &r->kpis[k], &r->tol);
    if (r->fields_valid) {
        fprintf(to, "fields at step %" PRIu64 " (the last common snapshot, recorded states):\n",
                r->fields.step_a);
        dt_state_diff_print(to, &r->fields);
    } else {
        fputs("fields: the runs have no common snapshot to compare\n", to);
    }
    fprintf(to, "%s\n", r->verdict);
}
