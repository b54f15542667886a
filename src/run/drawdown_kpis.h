/* The draw-down's KPIs measured from a world (docs/measurements.md): bulk
** density, voidage and kinetic energy just before the slides open; mass in
** the lower compartment and the top and bottom angles of repose at the end.
** Each goes to the output's final_kpi with its procedure as JSON. */
#ifndef DT_RUN_DRAWDOWN_KPIS_H
#define DT_RUN_DRAWDOWN_KPIS_H

#include "demtrace/kpi.h"
#include "demtrace/run.h"
#include "demtrace/world.h"

/* The measurement regions of the scene's draw-down (its depth and floor). */
dt_drawdown_regions dt_drawdown_regions_of(const dt_drawdown_def *def);

/* A view of the world's state for the measurements. */
dt_state_view dt_world_state_view(const dt_world *world);

/* Step at which the "before opening" KPIs are taken. */
uint64_t dt_drawdown_settled_step(const dt_world *world);

/* Measure `what` (DT_KPI_* flags) and hand each KPI, named "<kpi>.<when>",
** to the output. */
int dt_drawdown_report(const dt_world *world, unsigned what, const char *when, dt_output *out, dt_error *err);

/* The same for any state (positions imported from another code); `world` is
** only handed to the output's callbacks and may be NULL; step is -1 when the
** state has none. KPIs are named "<kpi>.<when>" ("voidage.before_opening"). */
int dt_drawdown_report_state(const dt_drawdown_def *def, const dt_state_view *view, const dt_world *world,
                             int64_t step, double time, unsigned what, const char *when, dt_output *out,
                             dt_error *err);

#endif
