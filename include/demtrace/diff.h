/*
** demtrace diff: a run against a golden trace (docs/bisect.md,
** "diff against a golden trace"; the golden table: docs/trace-schema.md, "golden").
**
** The verdict: a run whose recorded hashes equal the golden's at every
** step both recorded (the hash strides may differ), that ends where the
** golden ends and has the golden's KPIs, equal, passes bit-identical. A KPI
** that only one trace has fails, named as missing: it cannot be judged.
** Otherwise, when the run was made by the
** golden's build (version, compiler, build type, flags and CPU), different
** bits fail: the physics changed. When the builds differ, the run is judged
** by the tolerances the golden states in its `golden` table instead: every
** KPI (final values and series) and the field error norms at the last
** common snapshot. The first differing step and its fields come from
** bisect's bitwise search (demtrace/bisect.h), the one implementation.
*/
#ifndef DEMTRACE_DIFF_H
#define DEMTRACE_DIFF_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "demtrace/bisect.h"

/* What a golden trace states about itself (table golden: name, value, text). */
#define DT_GOLDEN_OVERRIDES 32
typedef struct dt_golden_tolerances {
    bool present;                /* the trace has a golden table */
    double kpi_rel, kpi_abs;     /* NaN when not stated */
    double position_abs;         /* m, on the max norm at the last common snapshot; NaN: none */
    double velocity_abs;         /* m/s, likewise */
    int overrides;               /* kpi_rel_tol:NAME rows */
    char override_name[DT_GOLDEN_OVERRIDES][DT_NAME_MAX];
    double override_rel[DT_GOLDEN_OVERRIDES];
    /* kpi_band_centre:NAME and kpi_band_half:NAME rows: a final KPI of a
    ** chaotic golden passes when it lies within centre +- half, the spread
    ** of that KPI over other starting beds (golden/README.md), instead of
    ** within a tolerance around the golden's one value */
    int bands;
    char band_name[DT_GOLDEN_OVERRIDES][DT_NAME_MAX];
    double band_centre[DT_GOLDEN_OVERRIDES], band_half[DT_GOLDEN_OVERRIDES];
    char toolchain[512];         /* text of the toolchain row, "" when absent */
} dt_golden_tolerances;

/* Read the golden table of an open trace (absent: present = false, the
** values NaN). */
int dt_golden_read(dt_trace *trace, dt_golden_tolerances *out, dt_error *err);
/* The relative tolerance of one KPI: its override, else kpi_rel. */
double dt_golden_kpi_rel(const dt_golden_tolerances *t, const char *kpi);
/* The band of a final KPI (index into band_*), or -1. */
int dt_golden_kpi_band(const dt_golden_tolerances *t, const char *kpi);

typedef struct dt_kpi_diff {
    char name[DT_NAME_MAX];
    bool final;                  /* a final KPI; else a time series */
    bool in_run, in_golden;
    uint64_t compared;           /* series: samples at steps both recorded */
    double run, golden;          /* final: the values; series: at the worst step */
    uint64_t worst_step;         /* series */
    double abs_diff;             /* |run - golden| (series: the largest) */
    double rel_diff;             /* final: over |golden|; series: over the series' max |golden| */
    double rel_tol;              /* NaN: none stated */
    int band;                    /* dt_golden_kpi_band, or -1: judged by rel_tol */
    bool pass;
} dt_kpi_diff;

#define DT_DIFF_KPIS 64

typedef struct dt_diff_options {
    int64_t run, golden_run;     /* 0: each trace's last run */
    const dt_scene *scene, *golden_scene;  /* NULL: the recorded scene text */
} dt_diff_options;

typedef struct dt_diff_result {
    dt_bisect_result bits;       /* A = the run, B = the golden */
    bool identical;              /* the hashes equal at every step both recorded */
    unsigned build_differences;  /* DT_DIFFERS_* bits between the run's build and the golden's */
    bool judged_by_bits;         /* the bits are promised across those differences (dt_bits_promised) */
    dt_golden_tolerances tol;
    int kpi_count;
    dt_kpi_diff kpis[DT_DIFF_KPIS];
    int kpis_compared;           /* in both traces */
    int kpis_failed;             /* compared and beyond tolerance */
    int missing_from_run, missing_from_golden;  /* KPIs only the other trace has */
    bool fields_valid;
    dt_state_diff fields;        /* at the last common snapshot */
    bool fields_pass;
    bool ends_pass;              /* the run completed at the golden's last step */
    bool pass;
    char verdict[768];
} dt_diff_result;

int dt_diff_run(const char *run_path, const char *golden_path, const dt_diff_options *options,
                dt_diff_result *out, dt_error *err);
void dt_diff_print(FILE *to, const dt_diff_result *r);

#endif
