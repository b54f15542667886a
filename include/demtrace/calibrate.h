/*
** demtrace calibrate: the values of a few scene parameters that bring a
** scene's KPIs to measured targets, found with few expensive runs
** (docs/calibrate.md).
**
** A study file names the scene, the parameters (each one or more scene
** paths set to one value, with a range), the target KPIs (value, tolerance,
** weight and, where known, the KPI's scheduling noise) and two stages:
** "coarse", a grid over the ranges on a cheaper variant of the scene (a
** reduced box), to which a quadratic response surface is fitted per KPI;
** and "fine", at most a given number of runs of the real scene, each at the
** minimum of the surface corrected by the fine runs' mean offset from it.
** Every run goes into one trace. A study run again on its trace takes
** every run it finds there (by its label and scene) instead of repeating
** it, and resumes one that was interrupted, so a study of long runs can be
** stopped and continued.
*/
#ifndef DEMTRACE_CALIBRATE_H
#define DEMTRACE_CALIBRATE_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "demtrace/errors.h"

typedef struct dt_calibrate_options {
    const char *study_path;
    const char *trace_path;   /* the study's trace */
    bool force;               /* replace an existing trace instead of reusing its runs */
    int threads;              /* worker threads of every run (the bits do not depend on it) */
    uint64_t snapshot_every;  /* steps between a run's snapshots, >= 1 */
    bool coarse_only;         /* stop after the coarse stage's fit */
    FILE *progress;           /* a line per run; NULL: none */
} dt_calibrate_options;

/* Run the study, print its report on `report` and store it in the trace's
** reports table (kind "calibrate"). Returns 0, or -1 with err set (a bad
** study file names the file, the key and what was expected). */
int dt_calibrate(const dt_calibrate_options *options, FILE *report, dt_error *err);

#endif
