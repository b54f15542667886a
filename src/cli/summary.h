/* The short table a command prints on stdout: final KPIs as "name value"
** rows, events on stderr. Shared by run and kpi. */
#ifndef DT_CLI_SUMMARY_H
#define DT_CLI_SUMMARY_H

#include "demtrace/run.h"

dt_output dt_summary_output(void);

#endif
