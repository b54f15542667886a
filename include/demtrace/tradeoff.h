/*
** demtrace tradeoff: what speed costs in accuracy, measured on one scene.
**
** The scene is run at several settings: time step (as fractions of its
** Rayleigh time step), integrator, neighbour-list skin and tracing (none,
** state hashes, hashes and snapshots). For each setting the study records
** the wall and CPU time of the run loop and the relative error of the
** scene's KPIs against the finest setting: the smallest time step at the
** scene's own integrator and skin, without a trace. The report is printed and stored in
** the study's trace (table reports, kind "tradeoff"); docs/tradeoff.md has
** the results for scenes A, C and the reduced draw-down.
**
** The KPIs compared are the scene's (docs/tradeoff.md):
**   collision (scenes A, B): the peak of contact.normal_force, the time with
**     contact.overlap_ratio > 0 (contact duration) and the last
**     particle[0].vx (rebound velocity), sampled every step;
**   rolling (scene C): the last particle[0].omega_deg, at the scene's end;
**   draw-down: the final KPIs (voidage and bulk density before opening, the
**     lower compartment's mass and the two mean angles of repose at the end);
**   any other scene: the last sample of each of its output.kpis.
*/
#ifndef DEMTRACE_TRADEOFF_H
#define DEMTRACE_TRADEOFF_H

#include <stdbool.h>
#include <stdio.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

#define DT_TRADEOFF_MAX_VALUES 16  /* per axis */

typedef enum dt_tracing {
    DT_TRACING_NONE = 0,      /* no trace written */
    DT_TRACING_HASHES = 1,    /* a state hash every step */
    DT_TRACING_SNAPSHOTS = 2, /* hashes and a snapshot every 1000 steps */
    DT_TRACING_COUNT
} dt_tracing;

/* "none", "hash", "hash+snapshots"; from a name: -1 when unknown. */
const char *dt_tracing_name(dt_tracing tracing);
int dt_tracing_from_name(const char *name);

typedef struct dt_tradeoff_options {
    const char *scene_path;
    const char *case_name;            /* NULL: the scene's first case */
    const dt_override *overrides;
    int override_count;
    /* The axes. An empty axis is its default: time steps 0.05, 0.1, 0.2,
    ** 0.3 and 0.5 of the Rayleigh step; all integrators; the scene's skin
    ** times 0.5, 1 and 2; every tracing option. The scene's own time step,
    ** integrator and skin, untraced, are always run: that is the setting
    ** the others vary around. */
    double dt_fractions[DT_TRADEOFF_MAX_VALUES];  /* in (0, 1] */
    int dt_fraction_count;
    dt_integrator_kind integrators[DT_INTEGRATOR_COUNT];
    int integrator_count;
    double skins[DT_TRADEOFF_MAX_VALUES];         /* m, > 0 */
    int skin_count;
    dt_tracing tracing[DT_TRACING_COUNT];
    int tracing_count;
    /* false: one axis at a time around the scene's setting (time steps at
    ** the scene's integrator and skin, and so on); true: every combination */
    bool grid;
    int repeat;                       /* runs of each setting, >= 1; the shortest wall time is kept */
    const char *trace_path;
    bool force;                       /* replace an existing trace */
} dt_tradeoff_options;

/* Run the study, print its report on `report` and store it in the trace.
** Returns 0, or -1 with err set (a bad scene or option, an unwritable
** trace). A run that blows up is a row of the report, not an error. */
int dt_tradeoff(const dt_tradeoff_options *options, FILE *report, dt_error *err);

#endif
