/*
** demtrace world: a running simulation built from a dt_scene.
**
** The world owns the state arrays (structure of arrays, double precision),
** the neighbour lists with their per-contact history, the interaction table
** and the worker threads. dt_world_step() advances it by one time step; the
** result is bit-identical for any thread count in deterministic mode.
*/
#ifndef DEMTRACE_WORLD_H
#define DEMTRACE_WORLD_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

typedef struct dt_world dt_world;

/* The most worker threads a world starts: above the core count of any
** machine the engine is meant for (more workers than cores only wait: the
** split of work is fixed), and few enough that their stacks' address space
** (8 MB each by default) fits where threads can be started at all. */
#define DT_MAX_THREADS 1024

typedef struct dt_run_options {
    int threads;            /* worker threads, 1 to DT_MAX_THREADS */
    bool nondeterministic;  /* accumulate forces in schedule order */
} dt_run_options;

dt_run_options dt_default_run_options(void);

/* Build a world at t = 0 from the scene (which must outlive the world).
** Refuses a time step above the Rayleigh limit unless the scene allows it,
** and more than DT_MAX_THREADS threads (DT_ERR_INPUT); when the system
** refuses to start the threads, DT_ERR_INTERNAL. */
dt_world *dt_world_create(const dt_scene *scene, const dt_run_options *options,
                          dt_error *err);
void dt_world_destroy(dt_world *world);

/* Advance one time step. Returns 0, or -1 with err set when the state has
** stopped meaning anything (non-finite values). */
int dt_world_step(dt_world *world, dt_error *err);

uint64_t dt_world_step_index(const dt_world *world);
double dt_world_time(const dt_world *world);
int dt_world_particle_count(const dt_world *world);
const dt_scene *dt_world_scene(const dt_world *world);

/* The caller will hash the state at the steps that are multiples of
** `stride` (0: none): the force kernels then keep the live contacts'
** canonical records on those steps, so that hashing them is cheap. The
** records change no value; the hash is the same with or without them. */
void dt_world_keep_contact_records(dt_world *world, uint64_t stride);

/* Smallest Rayleigh time step over the scene's particles, s. */
double dt_world_rayleigh_time_step(const dt_world *world);

#endif
