/*
** demtrace audit: a scene at several thread counts and repetitions, in the
** deterministic and the non-deterministic mode, all into one trace; then
** hash agreement per step across runs, the spread of every KPI per mode,
** and the wall-time cost of determinism measured in the same audit
** (docs/determinism.md, "The audit").
*/
#ifndef DEMTRACE_AUDIT_H
#define DEMTRACE_AUDIT_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

#define DT_AUDIT_MAX_THREADS 16

typedef struct dt_audit_options {
    const char *scene_path;
    const char *case_name;            /* NULL: the scene's first case */
    const dt_override *overrides;
    int override_count;
    int threads[DT_AUDIT_MAX_THREADS];
    int thread_count;
    int repeat;                       /* runs of each (mode, threads), >= 1 */
    bool deterministic, nondeterministic;
    const char *trace_path;
    bool force;                       /* replace an existing trace */
    uint64_t steps;                   /* 0: the scene's duration */
    uint32_t hash_stride;             /* 0: every step */
    const char *perturb;              /* debug: "STEP:PARTICLE:FIELD" flipped in every run
                                      ** but the first (demtrace/perturb.h), to see the
                                      ** audit catch it; NULL: none */
} dt_audit_options;

/* Run the audit, print its report on `report` and store it in the trace's
** reports table (kind "audit"). Returns 0 when every deterministic run has
** the reference run's hash at every step both recorded (or there is no
** deterministic run), 1 when one differs (the report says which and
** where), -1 with err set when the audit could not be made. A
** non-deterministic run that differs is a finding, not a failure. */
int dt_audit(const dt_audit_options *options, FILE *report, dt_error *err);

#endif
