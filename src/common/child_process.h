/*
** Another program run to its end: found by name in PATH, started with an
** argument vector (no shell between, so no word is split, expanded or
** quoted again), standard input from /dev/null, its standard output and
** error captured together in the order it wrote them, so that what it said
** can be shown where and when the caller decides (the audit's MPI runs,
** src/studies/audit_mpi.c).
*/
#ifndef DT_COMMON_CHILD_PROCESS_H
#define DT_COMMON_CHILD_PROCESS_H

#include <stdbool.h>
#include <stddef.h>

#include "demtrace/errors.h"

/* The most of a child's output kept; the rest is read and dropped, so a
** program that writes without end cannot exhaust the memory. */
#define DT_CHILD_OUTPUT_MAX (64 * 1024)

/* `name` itself when it holds a '/', else the first executable file of
** that name in a folder of $PATH, into out: 0, or -1 when there is none
** (or it is not executable). */
int dt_find_program(const char *name, char *out, size_t size);

typedef struct dt_child_result {
    bool signalled;     /* ended by a signal (`signal`), else it exited (`exit_status`) */
    int exit_status, signal;
    char *output;       /* standard output and error, NUL-terminated, at most
                        ** DT_CHILD_OUTPUT_MAX bytes of it (malloc'd) */
    bool output_cut;    /* it wrote more than was kept */
    bool timed_out;     /* it was stopped at the time limit (then signalled) */
} dt_child_result;

/* Run argv[0] (a path, as dt_find_program gives) with argv (NULL-ended) and
** this process's environment until it ends, or for at most `time_limit`
** seconds (0: no limit): then it is sent SIGTERM, and SIGKILL if it has not
** ended DT_CHILD_GRACE seconds later. -1 with err when it could not be
** started; otherwise 0, whatever its exit status. */
int dt_child_run(char *const argv[], double time_limit, dt_child_result *out, dt_error *err);

/* Seconds between SIGTERM and SIGKILL at the time limit: mpirun, told to
** end, stops its ranks first. */
#define DT_CHILD_GRACE 10.0
void dt_child_result_free(dt_child_result *result);

#endif
