/*
** demtrace bisect: where two recorded runs part (docs/bisect.md).
**
** Bitwise: the runs' recorded step hashes are compared at the steps both
** recorded; the first that differs is pinned to the exact step by
** re-executing both runs from their last common snapshot when hashes are
** strided, and the two states at that step are compared field by field:
** particles, walls, live contacts (by (i, j)) and their history, with each
** difference given absolute, relative and in ULPs.
**
** Tolerance: for runs that can never be bitwise equal (integrators,
** conventions, builds), both are re-executed side by side and the first
** step where the norm of the position difference exceeds a tolerance is
** reported, with the growth of the difference. Runs with different time
** steps are compared at the simulated times where both have a snapshot.
**
** Results are plain structs filled by the library and rendered by
** dt_bisect_print / dt_tolerance_print; diff (demtrace/diff.h) reuses the
** bitwise result and its rendering.
*/
#ifndef DEMTRACE_BISECT_H
#define DEMTRACE_BISECT_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"
#include "demtrace/trace.h"

/* ---- comparing two states ---------------------------------------------- */

/* Distance between two doubles' ordered integer representations: 0 for
** equal values (and for +0 and -0), 1 for neighbours; UINT64_MAX when
** either is NaN. */
uint64_t dt_ulp_distance(double a, double b);

#define DT_DIFF_LIST 4          /* differences listed per group */

typedef enum dt_item_kind { DT_ITEM_PARTICLE, DT_ITEM_WALL, DT_ITEM_CONTACT } dt_item_kind;

typedef struct dt_contact_key {
    int i, j;                   /* particles i < j, or particle i and wall j */
    bool wall;
} dt_contact_key;

typedef struct dt_value_diff {
    dt_item_kind kind;
    int index;                  /* particle or wall */
    dt_contact_key contact;     /* kind == DT_ITEM_CONTACT */
    const char *field;          /* "vx", "point.z", "spring.x", "eepa.delta_e" (static text) */
    double a, b;                /* the value in run A and in run B */
    double abs_diff;            /* |a - b| */
    double rel_diff;            /* |a - b| / max(|a|, |b|) */
    uint64_t ulps;              /* dt_ulp_distance(a, b) */
} dt_value_diff;

/* The differences within one field group (dt_hash_group_name order). */
typedef struct dt_diff_group {
    long values;                /* values whose bits differ */
    long items;                 /* particles, walls or contacts with such a value */
    int listed;
    dt_value_diff first[DT_DIFF_LIST];  /* the first ones in canonical (id) order */
    dt_value_diff largest;      /* the largest abs_diff (valid when values > 0) */
} dt_diff_group;

typedef struct dt_state_diff {
    uint64_t step_a, step_b;
    double time_a, time_b;      /* s */
    int particles;              /* compared: the runs have the same count */
    dt_diff_group group[DT_HASH_GROUPS];  /* positions, velocities, rotations, walls, contacts */
    long contacts_a, contacts_b;          /* live contacts in each state */
    long only_a, only_b;                  /* live in one state only */
    int listed_only_a, listed_only_b;
    dt_contact_key first_only_a[DT_DIFF_LIST], first_only_b[DT_DIFF_LIST];
    /* Over particles k of d_k = |r_a,k - r_b,k| (Euclidean): max and
    ** sqrt(mean d_k^2); likewise for velocities and angular velocities. */
    double position_max, position_rms;    /* m */
    double velocity_max, velocity_rms;    /* m/s */
    double rotation_max, rotation_rms;    /* rad/s */
} dt_state_diff;

/* ---- bisect -------------------------------------------------------------- */

typedef enum dt_norm_kind { DT_NORM_MAX = 0, DT_NORM_RMS = 1 } dt_norm_kind;

typedef struct dt_bisect_options {
    int64_t run_a, run_b;             /* 0: each trace's last run */
    const dt_scene *scene_a, *scene_b;/* NULL: the runs' recorded scene text */
    double tolerance;                 /* m; tolerance mode only */
    dt_norm_kind norm;
    const char *series_path;          /* tolerance mode: the growth series as CSV, or NULL */
    uint64_t series_every;            /* rows every N steps; 0: run A's kpi_every */
} dt_bisect_options;

/* What the report says about each run. */
typedef struct dt_run_summary {
    char path[1024];
    int64_t run;
    char scene[2 * DT_NAME_MAX + 4];  /* "name / case" */
    char integrator[32];
    char convention[160];      /* "edem convention", with the rules its scene sets */
    int threads;
    bool nondeterministic;
    double time_step;                 /* s */
    int particles;
    uint64_t last_step;
    uint32_t hash_stride;
    uint64_t snapshot_every;
    char build[1024];                 /* version, compiler, build type, flags */
    char cpu[256];
    char status[128];
    /* the trace records a perturbation, a bit flipped on purpose
    ** (include/demtrace/perturb.h); the first one's step */
    bool perturbed;
    uint64_t perturbed_step;
} dt_run_summary;

typedef struct dt_bisect_result {
    dt_run_summary a, b;
    unsigned build_differences;       /* DT_DIFFERS_* bits (include/demtrace/trace.h); 0: the same build */
    char scene_note[512];             /* "" when the scene texts agree, else where they part */
    /* recorded hashes */
    uint64_t common_steps;            /* steps both runs recorded a hash for */
    uint64_t first_common, last_common;
    bool same_steps;                  /* both recorded exactly the same steps */
    bool differ;                      /* some common recorded step differs */
    bool has_equal;                   /* a common step before the difference agrees ... */
    uint64_t last_equal;              /* ... the last such */
    uint64_t recorded_diff;           /* the first common recorded step that differs */
    unsigned recorded_groups;         /* bit g: group g differs there */
    /* the exact step */
    bool pinned;                      /* first_step is exact */
    uint64_t first_step;              /* the first step whose state differs (else recorded_diff) */
    unsigned first_groups;
    bool reexecuted;                  /* pinned by re-execution from rerun_from */
    uint64_t rerun_from;
    bool reproduced_a, reproduced_b;  /* re-execution repeated the recorded hashes */
    uint64_t unreproduced_a, unreproduced_b;  /* the first step it did not, when not */
    /* the fields */
    bool state_valid;
    dt_state_diff state;              /* at first_step, or at state_step when not reproducible */
    bool state_from_snapshots;        /* the recorded states of the next common snapshot */
    /* The fields of run A (B) are a fresh re-execution's at a step that run
    ** recorded no hash for, and its bits need not repeat (non-deterministic,
    ** or written by another build than this one): nothing confirms them. */
    bool unconfirmed_a, unconfirmed_b;
    char note[512];
} dt_bisect_result;

/* Compare the runs bitwise; out->differ tells the outcome. Returns 0, or -1
** when they cannot be compared (unreadable trace, different particle
** counts, no common recorded step). */
int dt_bisect_bitwise(const char *path_a, const char *path_b, const dt_bisect_options *options,
                      dt_bisect_result *out, dt_error *err);
void dt_bisect_print(FILE *to, const dt_bisect_result *r);

#define DT_GROWTH_LEVELS 24

typedef struct dt_growth_row {
    uint64_t step_a, step_b;
    double time;                      /* s */
    double position, velocity;        /* the chosen norm, m and m/s */
} dt_growth_row;

typedef struct dt_tolerance_result {
    dt_run_summary a, b;
    unsigned build_differences;
    char scene_note[512];
    double tolerance;
    dt_norm_kind norm;
    bool same_time_step;              /* stepped side by side; else compared at snapshots */
    uint64_t samples;                 /* states compared */
    bool exceeded;
    dt_growth_row first;              /* the first sample beyond the tolerance */
    dt_state_diff at_first;           /* its field differences */
    dt_growth_row last, largest;      /* the last sample; the largest position norm */
    int levels;                       /* the first sample reaching 1e-15 m, 1e-14 m, ... */
    double level[DT_GROWTH_LEVELS];
    dt_growth_row reached[DT_GROWTH_LEVELS];
    uint64_t series_rows, series_every;
    char series_path[1024];
} dt_tolerance_result;

/* Tolerance mode; out->exceeded tells the outcome. Returns 0 or -1. */
int dt_bisect_tolerance(const char *path_a, const char *path_b, const dt_bisect_options *options,
                        dt_tolerance_result *out, dt_error *err);
void dt_tolerance_print(FILE *to, const dt_tolerance_result *r);

const char *dt_norm_name(dt_norm_kind norm);

#endif
