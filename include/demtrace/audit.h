/*
** demtrace audit: a scene at several thread counts and repetitions, in the
** deterministic and the non-deterministic mode, and on several MPI rank
** counts, all into one trace; then hash agreement per step across runs,
** the spread of every KPI per mode, and the wall-time cost of determinism
** and of the ranks measured in the same audit (docs/determinism.md, "The
** audit").
*/
#ifndef DEMTRACE_AUDIT_H
#define DEMTRACE_AUDIT_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

#define DT_AUDIT_MAX_THREADS 16
#define DT_AUDIT_MAX_RANKS 16             /* rank counts in one audit */
#define DT_AUDIT_LARGEST_RANK_COUNT 1024
/* The environment variable that names the mpirun to start (a path, or a
** name looked up in PATH); unset: "mpirun" in PATH. */
#define DT_AUDIT_MPIRUN_VARIABLE "DEMTRACE_MPIRUN"

typedef struct dt_audit_options {
    const char *scene_path;
    const char *case_name;            /* NULL: the scene's first case */
    const dt_override *overrides;
    int override_count;
    int threads[DT_AUDIT_MAX_THREADS];
    int thread_count;
    int repeat;                       /* runs of each (mode, threads) and (ranks, threads), >= 1 */
    /* Rank counts, distinct. 1 stands for the runs in this process, which
    ** are made whether it is listed or not: they hold the reference. Each
    ** count R above 1 adds deterministic runs at every thread count,
    ** each `mpirun --oversubscribe -np R DEMTRACE run ... --append` into
    ** the same trace (src/studies/audit_mpi.h). */
    int ranks[DT_AUDIT_MAX_RANKS];
    int rank_count;                   /* 0: no list, as {1} */
    int ranks_timeout;                /* s a run on ranks may take before it is stopped
                                      ** and reported failed; 0: 10 x the slowest run
                                      ** in this process + 60 s */
    const char *demtrace_path;        /* the demtrace command mpirun starts (the
                                      ** command line's: its own binary); needed
                                      ** with a rank count above 1 */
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
** deterministic run), 1 when one differs or a run on MPI ranks failed (the
** report says which and where or why; the failed run's output goes to
** stderr), -1 with err set when the audit could not be made. A
** non-deterministic run that differs is a finding, not a failure. */
int dt_audit(const dt_audit_options *options, FILE *report, dt_error *err);

#endif
