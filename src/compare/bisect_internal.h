/*
** The parts of bisect that diff reuses (internal to src/compare): describing
** two runs side by side, and the bitwise search over two runs already
** opened for re-execution. One implementation serves `demtrace bisect` and
** `demtrace diff`.
*/
#ifndef DT_COMPARE_BISECT_INTERNAL_H
#define DT_COMPARE_BISECT_INTERNAL_H

#include "demtrace/bisect.h"
#include "compare/rerun.h"

void dt_run_summary_fill(dt_run_summary *s, const dt_rerun *r);
/* Version, compiler, build type, flags and CPU model all agree. */
/* "" when the canonical scene texts agree, else where they first part. */
void dt_scene_note(const dt_trace_run_info *a, const dt_trace_run_info *b, char *out, size_t size);

/* Open both runs (the same trace file may hold both); on failure both
** still need dt_rerun_close, and the traces dt_trace_close. */
int dt_bisect_open(const char *path_a, const char *path_b, const dt_bisect_options *o,
                   dt_trace **trace_a, dt_trace **trace_b, dt_rerun *a, dt_rerun *b,
                   dt_error *err);
void dt_bisect_close(dt_trace *trace_a, dt_trace *trace_b, dt_rerun *a, dt_rerun *b);

/* The bitwise search of dt_bisect_bitwise on open runs. */
int dt_bisect_runs(dt_rerun *a, dt_rerun *b, dt_bisect_result *out, dt_error *err);

/* The field-by-field part of a report, two-space indented. */
void dt_state_diff_print(FILE *to, const dt_state_diff *d);

/* The header lines both reports start with ("A = ...", "B = ...", builds,
** scenes). */
void dt_bisect_print_runs(FILE *to, const dt_run_summary *a, const dt_run_summary *b,
                          unsigned build_differences, const char *scene_note);

#endif
