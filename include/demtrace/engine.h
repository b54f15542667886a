/*
** The demtrace engine alone: a scene in, a world stepped bit-identically
** for any thread count, its state read. No trace, no toolkit.
*/
#ifndef DEMTRACE_ENGINE_H
#define DEMTRACE_ENGINE_H

#include "demtrace/errors.h"
#include "demtrace/physics.h"
#include "demtrace/positions.h"
#include "demtrace/scene.h"
#include "demtrace/version.h"
#include "demtrace/world.h"

#endif
