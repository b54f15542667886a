/*
** The golden table of a golden trace (docs/trace-schema.md, "golden"):
** the tolerances a run made by another build is judged by, and the
** toolchain the golden was made with. scripts/regenerate-golden.sh writes
** it; only diff reads it.
**
**   golden(name TEXT PRIMARY KEY, value REAL, text TEXT)
**   kpi_rel_tol, kpi_abs_tol, kpi_rel_tol:<KPI name>, kpi_band_centre:<KPI>,
**   kpi_band_half:<KPI>, position_abs_tol, velocity_abs_tol (value);
**   toolchain, command, note (text)
*/
#include "demtrace/diff.h"

#include "trace/trace_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define OVERRIDE_PREFIX "kpi_rel_tol:"
#define CENTRE_PREFIX "kpi_band_centre:"
#define HALF_PREFIX "kpi_band_half:"

/* The band of `name`, made when it is first named by either of its rows. */
static int band_slot(dt_golden_tolerances *t, const char *name)
{
    int k = dt_golden_kpi_band(t, name);
    if (k >= 0 || t->bands == DT_GOLDEN_OVERRIDES) return k;
    k = t->bands++;
    snprintf(t->band_name[k], DT_NAME_MAX, "%s", name);
    t->band_centre[k] = t->band_half[k] = NAN;
    return k;
}

static int has_table(dt_store *s, bool *out, dt_error *err)
{
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'golden'",
                         err))
        return -1;
    int row = dt_store_query(s, st, "looking for the golden table", err, "");
    *out = row > 0 && sqlite3_column_int(st, 0) > 0;
    sqlite3_finalize(st);
    return row < 0 ? -1 : 0;
}

int dt_golden_read(dt_trace *trace, dt_golden_tolerances *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    out->kpi_rel = out->kpi_abs = out->position_abs = out->velocity_abs = NAN;
    dt_store *s = &trace->store;
    if (has_table(s, &out->present, err)) return -1;
    if (!out->present) return 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT name, value, text FROM golden ORDER BY name", err)) return -1;
    const char *doing = "reading the golden table";
    int row = dt_store_query(s, st, doing, err, "");
    for (; row > 0; row = dt_store_next(s, st, doing, err)) {
        const char *name = dt_store_text(st, 0);
        bool numeric = sqlite3_column_type(st, 1) != SQLITE_NULL;
        double value = numeric ? sqlite3_column_double(st, 1) : NAN;
        if (strcmp(name, "kpi_rel_tol") == 0) out->kpi_rel = value;
        else if (strcmp(name, "kpi_abs_tol") == 0) out->kpi_abs = value;
        else if (strcmp(name, "position_abs_tol") == 0) out->position_abs = value;
        else if (strcmp(name, "velocity_abs_tol") == 0) out->velocity_abs = value;
        else if (strcmp(name, "toolchain") == 0)
            snprintf(out->toolchain, sizeof out->toolchain, "%s", dt_store_text(st, 2));
        else if (strncmp(name, OVERRIDE_PREFIX, strlen(OVERRIDE_PREFIX)) == 0 &&
                 out->overrides < DT_GOLDEN_OVERRIDES) {
            snprintf(out->override_name[out->overrides], DT_NAME_MAX, "%s", name + strlen(OVERRIDE_PREFIX));
            out->override_rel[out->overrides++] = value;
        } else if (strncmp(name, CENTRE_PREFIX, strlen(CENTRE_PREFIX)) == 0) {
            int k = band_slot(out, name + strlen(CENTRE_PREFIX));
            if (k >= 0) out->band_centre[k] = value;
        } else if (strncmp(name, HALF_PREFIX, strlen(HALF_PREFIX)) == 0) {
            int k = band_slot(out, name + strlen(HALF_PREFIX));
            if (k >= 0) out->band_half[k] = value;
        }
        /* other rows (command, note) are for people */
    }
    sqlite3_finalize(st);
    return row < 0 ? -1 : 0;
}

int dt_golden_kpi_band(const dt_golden_tolerances *t, const char *kpi)
{
    for (int k = 0; k < t->bands; k++)
        if (strcmp(t->band_name[k], kpi) == 0) return k;
    return -1;
}

double dt_golden_kpi_rel(const dt_golden_tolerances *t, const char *kpi)
{
    for (int k = 0; k < t->overrides; k++)
        if (strcmp(t->override_name[k], kpi) == 0) return t->override_rel[k];
    return t->kpi_rel;
}
