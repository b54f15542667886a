/*
** Validity checks: has the run stopped meaning anything? (docs/robustness.md)
**
** After a step whose index is a multiple of validity.every (default 20), and
** after the run's last step whatever its index, the run loop asks
** dt_validity_check() for four ratios, each compared with the scene's warn
** and stop levels (dt_validity_def):
**
**   energy_growth  kinetic energy gained beyond what the window's start
**                  state could give back plus the work of gravity and of
**                  moving walls, over that energy
**   overlap        the deepest contact's overlap over the smaller radius
**   step_motion    the fastest particle's speed x dt over the skin
**   domain         the farthest particle's distance outside the scene's
**                  box over the box margin
**
** (Non-finite values are caught inside the step itself: step.c.)
**
** Every sum runs serially in particle (or contact-list) order, and ties go to
** the lowest id, so a finding is the same for any thread count. The cost is
** one pass over the particles' positions and velocities and one over the
** contact slots the force kernel wrote, every `every` steps (measured:
** docs/robustness.md).
*/
#ifndef DT_ENGINE_VALIDITY_H
#define DT_ENGINE_VALIDITY_H

#include <stdbool.h>
#include <stdint.h>

#include "engine/world_impl.h"

typedef struct dt_validity_finding {
    dt_check_kind check;
    bool stop;            /* false: a warning */
    double value, limit;  /* the ratio and the level it is above */
    int particle;         /* -1 for the energy check */
    int other;            /* the partner particle, or -1 */
    int wall;             /* the wall, or -1 */
    char message[640];    /* one line: step, time, particle(s), values */
} dt_validity_finding;

/* The energy check's reference and the work done since it. */
typedef struct dt_energy_window {
    uint64_t ref_step;
    double ref_kinetic;  /* J */
    double ref_stored;   /* J: bound of what the contacts can give back */
    double work;         /* J: gravity and moving walls since ref_step */
} dt_energy_window;

typedef struct dt_validity {
    dt_validity_def def;
    uint64_t last_step;           /* the run's last step, checked whatever `every` says */
    double box_lo[3], box_hi[3];  /* the scene's box, m */
    double margin;                /* m */
    bool warned[DT_CHECK_COUNT];  /* a warning is recorded once per run */
    dt_energy_window window;      /* the current one */
    dt_energy_window measured;    /* the one the last step was measured in */
    double kinetic;               /* J, at the last step */
    uint64_t checked_step;        /* the step of the last energy measurement */
    double moment[3];             /* sum of m x at that step, kg m */
} dt_validity;

/* The box and the energy reference from the world's current state (at step
** 0, or at the step a resumed run starts from); the run ends after
** last_step. */
void dt_validity_init(dt_validity *v, const dt_world *world, uint64_t last_step);

/* Whether the checks run after this step: a multiple of `every`, or the
** last (a run shorter than `every`, or one whose last interval is short,
** is checked at its end). */
bool dt_validity_due(const dt_validity *v, uint64_t step);

/* Checks the world after a step (nothing when the step is not due). Writes the new findings (warnings not
** given before, and stops) into found[] in check order and returns their
** count; the run must stop when one has stop set. */
int dt_validity_check(dt_validity *v, const dt_world *world,
                      dt_validity_finding found[DT_CHECK_COUNT]);

/* The initial state's overlap check (the other checks measure change, or
** a speed the first check will see): a sphere set up inside a wall or
** another sphere is reported at step 0, as a warning or a stop by the
** overlap levels, rather than after the contact has thrown it out. Writes
** at most one finding; returns the count. */
int dt_validity_check_start(dt_validity *v, const dt_world *world,
                            dt_validity_finding found[DT_CHECK_COUNT]);

/* The event kind of a finding: the check's name, with "_warning" appended
** for a warning ("overlap", "overlap_warning"). */
void dt_validity_event_kind(const dt_validity_finding *f, char *out, int size);

#endif
