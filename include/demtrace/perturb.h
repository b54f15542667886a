/*
** demtrace perturbations: a debug aid that flips the last bit of one
** particle's state after one step, so that bisect can be tested end to end
** (docs/bisect.md, "A perturbation the record does not show").
**
** "STEP:PARTICLE:FIELD" (FIELD one of x y z vx vy vz wx wy wz) flips the
** least significant bit of the field's double in the state after step STEP,
** before any output sees that state: the state recorded at STEP (its hash,
** and its snapshot when STEP is a snapshot step) is the first that differs
** from the unperturbed run.
**
** The flip is recorded as an event of kind "perturbation" whose message
** starts with the spec ("120:3:vx: flipped ..."), so that a tool that
** re-executes the run from its snapshots (bisect, diff) can flip the same
** bit again and reproduce the recorded run. A plain replay does not: it
** reports step STEP as the first that differs, which is the truth about a
** perturbed run.
*/
#ifndef DEMTRACE_PERTURB_H
#define DEMTRACE_PERTURB_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"

typedef enum dt_particle_field {
    DT_FIELD_X = 0, DT_FIELD_Y, DT_FIELD_Z,
    DT_FIELD_VX, DT_FIELD_VY, DT_FIELD_VZ,
    DT_FIELD_WX, DT_FIELD_WY, DT_FIELD_WZ,
    DT_FIELD_COUNT
} dt_particle_field;

/* "x", "vy", ...; and back (-1 when unknown). */
const char *dt_particle_field_name(dt_particle_field field);
int dt_particle_field_from_name(const char *name);

typedef struct dt_perturbation {
    uint64_t step;
    int particle;
    dt_particle_field field;
} dt_perturbation;

#define DT_PERTURBATION_EVENT "perturbation"

/* "STEP:PARTICLE:FIELD" into *out; `what` names the text in messages
** ("--perturb"). */
int dt_perturbation_parse(const char *text, const char *what, dt_perturbation *out,
                          dt_error *err);

/* Flip the field's last bit in `world` (which must be at p->step); the
** event message (spec first) goes into `message` when it is not NULL. */
int dt_perturbation_apply(dt_world *world, const dt_perturbation *p, char *message,
                          size_t size, dt_error *err);

/* An output in front of another: after step p.step it flips the bit, tells
** the inner output's event callback, then hands the step on. */
typedef struct dt_perturb_output {
    dt_output inner;
    dt_world *world;        /* the world the run loop steps (not const: it is changed) */
    dt_perturbation p;
    dt_error parse_error;   /* a bad spec surfaces from begin(), before any step */
    bool bad_spec;
    const char *what;       /* the option in messages, "demtrace run: --perturb" */
} dt_perturb_output;

/* With spec NULL, *out is left alone. Otherwise *out becomes a wrapper of
** the old *out (copied into po, which must outlive the run). A bad spec or
** a particle outside the world fails the run at begin() with a message
** starting with `what` (the command and its option, a string that outlives
** the run), so the caller needs no error path of its own. */
void dt_perturb_wrap(dt_perturb_output *po, const char *what, const char *spec, dt_world *world,
                     dt_output *out);

/* The perturbations recorded in run `run` of a trace, by step (malloc'd). */
int dt_trace_read_perturbations(dt_trace *trace, int64_t run, dt_perturbation **out,
                                size_t *count, dt_error *err);

#endif
