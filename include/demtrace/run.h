/*
** demtrace runs: stepping a world through its scene's duration and handing
** what happens to an output (a CSV writer, the SQLite trace, or both).
**
** The run loop owns the schedule (which steps sample KPIs, when the run
** ends); an output only records. Outputs see the world through the engine's
** internal header, so they can hash and snapshot it.
*/
#ifndef DEMTRACE_RUN_H
#define DEMTRACE_RUN_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"
#include "demtrace/world.h"

/* What identifies a run, beyond its scene's canonical text. */
typedef struct dt_run_identity {
    const dt_scene *scene;
    dt_run_options options;
    const char *command_line;  /* as typed, for the record */
} dt_run_identity;

/* What the run loop and its outputs read of the world after a step,
** beyond its step, time, walls and statistics, which are always current.
** A stepper that does not keep the whole state in the run loop's world (an
** MPI run's rank 0: src/parallel/parallel.h) is told before each step and
** brings exactly that into it; a reader of anything else refuses the
** world (dt_world_require_state) rather than read a stale state. */
enum {
    DT_STEP_NEEDS_HASH = 1u << 0,   /* the state hash: a trace's row of a hashed step */
    DT_STEP_NEEDS_STATE = 1u << 1,  /* particles and contacts: snapshots, KPIs, validity checks */
};

/* An output: every callback may be NULL. Each returns 0 or -1 with err set,
** which stops the run. */
typedef struct dt_output {
    void *self;
    /* the output hashes the state at the steps that are multiples of this
    ** (0: never); the run asks the engine to keep the contacts' records for
    ** them (dt_world_keep_contact_records) */
    uint64_t hash_stride;
    int (*begin)(void *self, const dt_run_identity *id, const dt_world *world, dt_error *err);
    /* after every step, including step 0 (the initial state) before the first */
    int (*step)(void *self, const dt_world *world, dt_error *err);
    /* whether the step callback reads the world's state after `step`
    ** beyond its hash at the multiples of hash_stride (a snapshot), asked
    ** before the step; NULL: it reads the state after every step. The
    ** other callbacks read the state only where the run loop has it: kpi
    ** at the KPI samples, final_kpi at the draw-down's settled and last
    ** steps, end after the last step of a completed run (the state of a
    ** failed MPI run's last step may have stayed on the ranks); event
    ** reads a world's step and time. */
    bool (*reads_state)(void *self, uint64_t step);
    /* the KPI sample of this step: names[k] = values[k] */
    int (*kpi)(void *self, const dt_world *world, const char *const *names,
               const double *values, int count, dt_error *err);
    /* a KPI of the run as a whole (the draw-down's angles, voidage, mass);
    ** details: JSON with the procedure's parameters and intermediate image */
    int (*final_kpi)(void *self, const dt_world *world, const char *name, double value,
                     const char *details_json, dt_error *err);
    /* something worth auditing: kind is a short tag ("time_step_warning") */
    int (*event)(void *self, const dt_world *world, const char *kind,
                 const char *message, dt_error *err);
    /* status: "completed", "failed: <message>" or "interrupted" */
    int (*end)(void *self, const dt_world *world, const char *status, dt_error *err);
    /* a restartable snapshot of this state, out of the output's schedule: the
    ** last good state of a run the validity checks stopped
    ** (docs/robustness.md); NULL for an output that keeps no snapshots */
    int (*snapshot)(void *self, const dt_world *world, dt_error *err);
} dt_output;

typedef struct dt_run_control {
    uint64_t stop_after_step;  /* 0: the scene's duration decides */
    bool quiet;                /* no progress line */
    /* Steps the world one step instead of dt_world_step, when set: an MPI
    ** run's rank 0 steps its own part of the bed and brings into `world`
    ** what `needs` (DT_STEP_NEEDS_*) says the outputs read after this step
    ** (src/parallel/parallel.h). */
    int (*step)(void *context, dt_world *world, unsigned needs, dt_error *err);
    void *step_context;
} dt_run_control;

/* Step the world until its scene's duration (or control->stop_after_step),
** sampling the scene's KPIs every output.kpi_every steps. Calls begin only
** when the world is at step 0 or `resumed` is false. */
int dt_run_world(dt_world *world, const dt_run_identity *id, dt_output *out,
                 const dt_run_control *control, dt_error *err);

/* The final KPIs the run loop measures after the world's current step when
** it continues from there, as the "<when>" of their names "<kpi>.<when>"
** ("before_opening", "end"): a resumed run deletes these and measures them
** again, and keeps the others, measured before its snapshot. Returns how
** many were written to `when`. */
#define DT_RUN_FINAL_STAGES 2
int dt_run_final_kpis_ahead(const dt_world *world, const char *when[DT_RUN_FINAL_STAGES]);

/* Total steps of a scene: round(duration / time_step). */
uint64_t dt_scene_step_count(const dt_scene *scene);

/* Several outputs behind one (the run writes the trace and a CSV at once). */
typedef struct dt_output_fan {
    dt_output *outputs[4];
    int count;
} dt_output_fan;
dt_output dt_output_fan_make(dt_output_fan *fan);

/* The CSV writer: one row per KPI sample, "step,time,<kpi names...>". */
typedef struct dt_csv_output dt_csv_output;
dt_csv_output *dt_csv_output_open(const char *path, dt_error *err);
dt_output dt_csv_output_make(dt_csv_output *csv);
void dt_csv_output_close(dt_csv_output *csv);

typedef struct dt_resume_options {
    const dt_scene *scene;     /* NULL: the run's recorded scene text */
    uint64_t stop_after_step;  /* 0: the scene's end (tests stop early) */
    bool quiet;                /* no progress line */
    int (*step)(void *context, dt_world *world, unsigned needs, dt_error *err);  /* as dt_run_control's */
    void *step_context;
} dt_resume_options;

/* Continue a killed run (0: the trace's last run) from its last snapshot:
** the rows after that snapshot (and the final KPIs the run loop measures
** after it) are deleted, the rest kept, and the run loop
** (dt_run_world, KPIs included) goes on to the scene's end, appending.
** *resumed_from gets the snapshot's step. A completed run is refused, and
** so is a rebuilt state whose hash is not the one recorded at its step. */
int dt_run_resume(const char *path, int64_t run, const dt_resume_options *options,
                  uint64_t *resumed_from, dt_error *err);

#endif
