/* The two clocks the tools read, in seconds: the monotonic wall clock (for
** durations, deadlines and commit intervals; never for anything that
** reaches a state hash) and the process's CPU time (for the trade-off
** study's cost column). */
#ifndef DT_COMMON_CLOCK_H
#define DT_COMMON_CLOCK_H

double dt_monotonic_seconds(void);
double dt_cpu_seconds(void);

#endif
