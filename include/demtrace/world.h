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

/* ---- reading the state ---------------------------------------------------
** A read-only view of the state at the world's current step, for outputs,
** measurements and exports: what they may read without the world's layout.
** The pointers stay valid until the world steps, is restored or destroyed. */

typedef struct dt_particles_view {
    int count;
    const double *px, *py, *pz;     /* position, m */
    const double *vx, *vy, *vz;     /* velocity, m/s */
    const double *wx, *wy, *wz;     /* angular velocity, rad/s */
    const double *fx, *fy, *fz;     /* total force (m g included) of the last force evaluation, N */
    const double *tx, *ty, *tz;     /* contact torque of the last force evaluation, N m */
    const double *radius;           /* m */
    const double *mass;             /* kg */
    const int32_t *material;        /* index into the scene's materials */
} dt_particles_view;

dt_particles_view dt_world_particles(const dt_world *world);

/* A wall at the world's current time. */
typedef struct dt_wall_view {
    dt_wall_kind kind;
    double point[3];        /* plane point / rectangle centre, m */
    double normal[3];
    double axis_u[3], axis_v[3];   /* a rectangle's unit axes in its plane */
    double half_u, half_v;  /* a rectangle's half extents, m */
    double velocity[3];     /* prescribed velocity, m/s */
} dt_wall_view;

int dt_world_wall_count(const dt_world *world);
dt_wall_view dt_world_wall(const dt_world *world, int wall);

/* Live contacts of each particle at the last force evaluation into
** counts[particle count]: a particle pair counts for both, a wall contact
** for its particle. */
void dt_world_contact_counts(const dt_world *world, int *counts);

/* The time step, s. */
double dt_world_time_step(const dt_world *world);

/* ---- the contacts of a force evaluation ----------------------------------
** Every contact live at one force evaluation, with what the contact law
** gave it: the per-contact forces the step sums, which the world keeps
** nowhere (a particle pair's force goes from the kernel's lanes into the
** particles' totals). They are evaluated by a pass of their own over the
** same gathering and the same law as the kernels', from a copy of each
** contact's history (engine/contact_forces.c), so each is the bits the
** kernel added: particle i's force is m g, then its particle contacts by
** increasing partner id (a pair (i, j) adds `force` to i and its negation
** to j), then its wall contacts by wall index (docs/figures.md, "The
** contact network", and tests/cli/test_vtk.py, which adds them up). */

typedef struct dt_contact_force {
    int32_t i;              /* particle */
    int32_t j;              /* partner particle (i < j), or the wall's index */
    bool wall;              /* j is a wall */
    double overlap;         /* delta > 0, m */
    double normal[3];       /* unit normal from i towards j, or into the wall */
    double fn_elastic;      /* elastic normal force, N (repulsive > 0) */
    double fn_total;        /* normal force with damping, N: the normal part of `force` is -fn_total normal */
    double force[3];        /* force on i, N: normal and tangential (j takes its negation) */
} dt_contact_force;

typedef struct dt_contact_forces {
    int count;              /* contacts: the first pair_count particle pairs by (i, j), then wall contacts by (i, wall) */
    int pair_count;
    int capacity;
    dt_contact_force *contact;
} dt_contact_forces;

void dt_contact_forces_free(dt_contact_forces *contacts);

/* dt_world_step, keeping in *contacts (emptied first) every contact live
** at the step's force evaluation: the contacts whose sums the particles'
** force arrays hold after the step. -1 with err as dt_world_step, or when
** out of memory for the list (the step is then incomplete: the world must
** not be stepped on). */
int dt_world_step_with_contacts(dt_world *world, dt_contact_forces *contacts, dt_error *err);

/* For a world at step 0: the contacts of the force evaluation at t = 0 that
** an integrator evaluating after the drift makes when the world is built
** (velocity Verlet; every contact is new then, its history empty); none
** for one whose first step makes the first evaluation (the Euler
** integrators). -1 with err when the world is not at step 0
** (DT_ERR_INPUT) or out of memory. */
int dt_world_initial_contacts(const dt_world *world, dt_contact_forces *contacts, dt_error *err);

/* Smallest Rayleigh time step over the scene's particles, s. */
double dt_world_rayleigh_time_step(const dt_world *world);

#endif
