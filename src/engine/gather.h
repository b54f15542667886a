/* Force accumulation into the particles: the canonical gather of the
** deterministic mode, and the gravity-only start of the non-deterministic
** mode's atomic accumulation (see gather.c). */
#ifndef DT_ENGINE_GATHER_H
#define DT_ENGINE_GATHER_H

#include "engine/world_impl.h"

void dt_gather_range(dt_world *world, int begin, int end);
void dt_gravity_only_range(dt_world *world, int begin, int end);

#endif
