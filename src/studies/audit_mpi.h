/*
** The audit's runs on MPI ranks (docs/determinism.md, "The audit"). Each is
** a child process,
**   MPIRUN --oversubscribe -np R DEMTRACE run SCENE --trace TRACE --append
**          --quiet --threads T [--case C] [--steps N] [--hash-stride N] [--set P=V]...
** whose rank 0 adds one run to the audit's trace, beside the runs made in
** the audit's own process, so that one trace holds every run and the
** report (demtrace info, bisect --run-a/--run-b, report read it whole).
** The audit holds no lock on the trace meanwhile: it is locked run by run
** (docs/trace-schema.md). A run that fails is a finding of the audit, not
** its end: its one-line reason goes to the report's row, mpirun's whole
** output to stderr.
*/
#ifndef DT_STUDIES_AUDIT_MPI_H
#define DT_STUDIES_AUDIT_MPI_H

#include <stddef.h>
#include <stdint.h>

#include "demtrace/audit.h"

/* Whether the audit's runs on `ranks` ranks can be made: MPI built in, an
** mpirun found ($DEMTRACE_MPIRUN, else "mpirun" in PATH; its path into
** mpirun[size]), the deterministic mode asked for (the runs on ranks are
** held to the serial deterministic bits), no --perturb (run refuses it
** under mpirun), the scene in a file (each run reads it again). 0, or -1
** with err (DT_ERR_INPUT) saying what was expected; checked before the
** audit makes any run. */
int dt_audit_mpi_check(const dt_audit_options *o, int ranks, char *mpirun, size_t size, dt_error *err);

typedef struct dt_audit_mpi_run {
    int64_t id;          /* the run rank 0 added to the trace; 0 when none */
    double seconds;      /* wall time of mpirun's whole job: its start, the
                         ** ranks' start and the run */
    char failure[512];   /* "": completed on the ranks asked for; else why
                         ** not, one line */
} dt_audit_mpi_run;

/* One deterministic run of the audit's scene on `ranks` ranks x `threads`
** threads into its trace (which exists), stopped after `time_limit`
** seconds (a hung mpirun or rank must not hold the audit for ever). 0,
** whether the run completed or failed (out->failure); -1 with err when the
** trace cannot be read. */
int dt_audit_mpi_run_one(const dt_audit_options *o, const char *mpirun, int ranks, int threads,
                         double time_limit, dt_audit_mpi_run *out, dt_error *err);

#endif
