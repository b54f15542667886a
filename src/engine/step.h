/* The step pipeline's entry points used when a world is created or
** restored (see step.c). */
#ifndef DT_ENGINE_STEP_H
#define DT_ENGINE_STEP_H

#include "engine/world_impl.h"

/* Walls and gravity to the time of step eval_step (eval_step x dt), the
** state the next force evaluation sees; neighbour lists rebuilt when
** outdated. -1 with err ("step N (t = ...): ...") when they cannot be. */
int dt_world_prepare_forces(dt_world *world, uint64_t eval_step, dt_error *err);

/* One force evaluation into the particles' force arrays without moving
** anything: velocity Verlet needs the forces at t = 0 before its first
** half kick. Returns 0, or -1 with err set when out of memory. */
int dt_world_evaluate_initial_forces(dt_world *world, dt_error *err);

#endif
