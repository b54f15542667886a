/*
** The run loop (see include/demtrace/run.h): step, sample, hand over.
**
** Step 0 (the initial state) is handed to the output before the first step,
** so that a trace has the hash and snapshot a replay starts from. The
** time-step check's warning (above 0.3 of the Rayleigh step) is an event.
*/
#include "demtrace/run.h"
#include "engine/world_impl.h"
#include "run/probe_sampling.h"
#include "run/drawdown_kpis.h"
#include "run/progress.h"
#include "run/validity_run.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

uint64_t dt_scene_step_count(const dt_scene *scene)
{
    return (uint64_t)llround(scene->duration / scene->time_step);
}

static bool sample_due(const dt_output *out, const dt_probe_set *probes, const dt_world *world, uint64_t step)
{
    const dt_output_def *def = &world->scene->output;
    return out->kpi && probes->count > 0 && step % (uint64_t)(def->kpi_every > 0 ? def->kpi_every : 1) == 0;
}

static int sample(dt_output *out, dt_probe_set *probes, const dt_world *world, dt_error *err)
{
    if (!sample_due(out, probes, world, world->step)) return 0;
    if (dt_world_require_state(world, "the KPI sample", err)) return -1;
    dt_probe_set_sample(probes, world);
    return out->kpi(out->self, world, probes->names, probes->values, probes->count, err);
}

static int time_step_event(dt_output *out, const dt_world *world, dt_error *err)
{
    double rayleigh = dt_world_rayleigh_time_step(world);
    double ratio = world->dt / rayleigh;
    if (!out->event || !(ratio > 0.3)) return 0;
    char message[256];
    snprintf(message, sizeof message, "time step %.6g s is %.3f of the Rayleigh time step %.6g s (above 0.3)",
             world->dt, ratio, rayleigh);
    return out->event(out->self, world, "time_step_warning", message, err);
}

/* The draw-down's final KPIs are measured at two moments, each KPI named
** "<kpi>.<when>": the settled state just before the slides open, and the
** last step. */
typedef struct kpi_stage {
    const char *when;
    unsigned what;
} kpi_stage;

static const kpi_stage before_opening = {"before_opening", DT_KPI_MASS_LOWER | DT_KPI_BULK};
static const kpi_stage at_end = {"end", DT_KPI_MASS_LOWER | DT_KPI_REPOSE_TOP | DT_KPI_REPOSE_BOTTOM};

/* Each KPI group of the stage on its own: a measurement that cannot be made
** (a heap too small in a shortened run) is an event of the run, not its
** failure, and does not hide the groups that can be measured. */
static int drawdown_kpis(dt_world *world, const kpi_stage *stage, dt_output *out, dt_error *err)
{
    if (!world->scene->drawdown.present) return 0;
    if (dt_world_require_state(world, "the draw-down's KPIs", err)) return -1;
    const unsigned groups[] = {DT_KPI_MASS_LOWER, DT_KPI_BULK, DT_KPI_REPOSE_TOP, DT_KPI_REPOSE_BOTTOM};
    for (int g = 0; g < 4; g++) {
        if (!(stage->what & groups[g])) continue;
        dt_error why = {0};
        if (dt_drawdown_report(world, groups[g], stage->when, out, &why) == 0) continue;
        if (why.code != DT_ERR_INPUT) {
            if (err) *err = why;
            return -1;
        }
        if (out->event && out->event(out->self, world, "kpi_not_measured", why.message, err)) return -1;
    }
    return 0;
}

int dt_run_final_kpis_ahead(const dt_world *world, const char *when[DT_RUN_FINAL_STAGES])
{
    if (!world->scene->drawdown.present) return 0;
    int count = 0;
    /* measured after the step that reaches the settled step, so only when
    ** the world is still before it */
    if (dt_drawdown_settled_step(world) > world->step) when[count++] = before_opening.when;
    when[count++] = at_end.when;
    return count;
}

/* What the run loop and its outputs read after `step` (DT_STEP_NEEDS_*),
** asked before it: each term is the schedule its reader follows below, so
** that a stepper whose state is elsewhere brings in what is read. */
static unsigned step_needs(const dt_output *out, const dt_probe_set *probes, const dt_run_validity *validity,
                           const dt_world *world, uint64_t step, uint64_t settled, uint64_t last)
{
    unsigned needs = out->hash_stride && step % out->hash_stride == 0 ? DT_STEP_NEEDS_HASH : 0;
    bool state = step == last  /* the final KPIs; the trace's end: hash, snapshot */
                 || step == settled  /* the draw-down's KPIs before the opening */
                 || sample_due(out, probes, world, step) || dt_run_validity_reads(validity, step)
                 || (out->step && (!out->reads_state || out->reads_state(out->self, step)));
    return state ? needs | DT_STEP_NEEDS_STATE : needs;
}

int dt_run_world(dt_world *world, const dt_run_identity *id, dt_output *out,
                 const dt_run_control *control, dt_error *err)
{
    dt_probe_set probes;
    if (dt_probe_set_init(&probes, world, err)) return -1;
    uint64_t last = dt_scene_step_count(world->scene);
    if (control && control->stop_after_step && control->stop_after_step < last) last = control->stop_after_step;
    dt_world_keep_contact_records(world, out->hash_stride);
    if (world->step == 0) {
        if (out->begin && out->begin(out->self, id, world, err)) return -1;
        if (time_step_event(out, world, err)) return -1;
        if (out->step && out->step(out->self, world, err)) return -1;
        if (sample(out, &probes, world, err)) return -1;
    }
    dt_run_validity validity;
    int rc = dt_run_validity_start(&validity, world, last, out, err);
    dt_progress progress;
    dt_progress_start(&progress, world->step, last, world->dt, control && control->quiet);
    uint64_t settled = world->scene->drawdown.present ? dt_drawdown_settled_step(world) : 0;
    while (rc == 0 && world->step < last) {
        int stepped = 0;
        if (control && control->step) {
            unsigned needs = step_needs(out, &probes, &validity, world, world->step + 1, settled, last);
            stepped = control->step(control->step_context, world, needs, err);
        } else {
            stepped = dt_world_step(world, err);
        }
        if (stepped) { rc = -1; break; }
        if (dt_run_validity_after_step(&validity, world, out, err)) { rc = -1; break; }
        if (out->step && out->step(out->self, world, err)) { rc = -1; break; }
        if (sample(out, &probes, world, err)) { rc = -1; break; }
        if (world->step == settled && drawdown_kpis(world, &before_opening, out, err)) {
            rc = -1;
            break;
        }
        dt_progress_update(&progress, world->step);
    }
    dt_progress_finish(&progress);
    if (rc == 0 && drawdown_kpis(world, &at_end, out, err)) rc = -1;
    if (rc) dt_run_validity_failed(&validity, world, out, err);
    dt_run_validity_free(&validity);
    char status[1200];
    if (rc) snprintf(status, sizeof status, "failed: %s", err ? err->message : "");
    else snprintf(status, sizeof status, "completed");
    dt_error end_err;
    if (out->end && out->end(out->self, world, status, rc ? &end_err : err)) return -1;
    return rc;
}

/* Fan-out: every callback forwards to each output in order. */
#define FAN_FORWARD(callback, ...)                                            \
    dt_output_fan *fan = self;                                                \
    for (int k = 0; k < fan->count; k++) {                                    \
        dt_output *o = fan->outputs[k];                                       \
        if (o->callback && o->callback(o->self, __VA_ARGS__)) return -1;      \
    }                                                                         \
    return 0;

static int fan_begin(void *self, const dt_run_identity *id, const dt_world *w, dt_error *err)
{ FAN_FORWARD(begin, id, w, err) }
static int fan_step(void *self, const dt_world *w, dt_error *err)
{ FAN_FORWARD(step, w, err) }
static bool fan_reads_state(void *self, uint64_t step)
{
    dt_output_fan *fan = self;
    for (int k = 0; k < fan->count; k++) {
        const dt_output *o = fan->outputs[k];
        if (o->step && (!o->reads_state || o->reads_state(o->self, step))) return true;
    }
    return false;
}
static int fan_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                   dt_error *err)
{ FAN_FORWARD(kpi, w, names, values, count, err) }
static int fan_final_kpi(void *self, const dt_world *w, const char *name, double value, const char *details,
                         dt_error *err)
{ FAN_FORWARD(final_kpi, w, name, value, details, err) }
static int fan_event(void *self, const dt_world *w, const char *kind, const char *message, dt_error *err)
{ FAN_FORWARD(event, w, kind, message, err) }
static int fan_end(void *self, const dt_world *w, const char *status, dt_error *err)
{ FAN_FORWARD(end, w, status, err) }
static int fan_snapshot(void *self, const dt_world *w, dt_error *err)
{ FAN_FORWARD(snapshot, w, err) }

dt_output dt_output_fan_make(dt_output_fan *fan)
{
    uint64_t stride = 0;
    bool snapshots = false;
    for (int k = 0; k < fan->count && !stride; k++) stride = fan->outputs[k]->hash_stride;
    for (int k = 0; k < fan->count; k++) snapshots |= fan->outputs[k]->snapshot != NULL;
    return (dt_output){.self = fan, .hash_stride = stride, .begin = fan_begin, .step = fan_step,
                       .reads_state = fan_reads_state, .kpi = fan_kpi,
                       .final_kpi = fan_final_kpi, .event = fan_event, .end = fan_end,
                       .snapshot = snapshots ? fan_snapshot : NULL};
}
