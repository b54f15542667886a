/*
** Time integrators: where in the step the forces are evaluated and how
** positions and velocities advance around that evaluation.
**
** Each integrator is a table entry with two per-particle-range stages: one
** before the force evaluation and one after it. A stage returns the largest
** squared displacement since the last neighbour build among the particles
** it moved (0 when it moved none), which decides the next rebuild.
**
** Forces (and velocity-dependent damping) are evaluated once per step:
**   explicit_euler    at (x_n, v_n), t_n;   x_n+1 = x_n + v_n dt, v_n+1 = v_n + a_n dt
**   symplectic_euler  at (x_n, v_n), t_n;   v_n+1 = v_n + a_n dt, x_n+1 = x_n + v_n+1 dt
**   velocity_verlet   at (x_n+1, v_n+1/2), t_n+1: v_n+1/2 = v_n + a_n dt/2,
**                     x_n+1 = x_n + v_n+1/2 dt, then v_n+1 = v_n+1/2 + a_n+1 dt/2
**                     (damping sees the half-step velocity, as in LIGGGHTS)
*/
#ifndef DT_INTEGRATORS_INTEGRATOR_H
#define DT_INTEGRATORS_INTEGRATOR_H

#include <stdbool.h>
#include <stddef.h>

#include "demtrace/physics.h"
#include "state/state.h"

/* A stage sees the particles only: it advances particles [begin, end) over
** one time step dt (s). */
typedef double (*dt_integrator_stage)(dt_particles *p, double dt, int begin, int end);

typedef struct dt_integrator {
    dt_integrator_kind kind;
    const char *name;
    const char *force_evaluation;  /* where damping is evaluated, for reports */
    bool forces_after_drift;       /* forces at t_n+1 (and once at t = 0) */
    dt_integrator_stage before_forces;  /* NULL: nothing */
    dt_integrator_stage after_forces;
} dt_integrator;

extern const dt_integrator dt_explicit_euler;
extern const dt_integrator dt_symplectic_euler;
extern const dt_integrator dt_velocity_verlet;

const dt_integrator *dt_integrator_for(dt_integrator_kind kind);

/* v += a h and omega += alpha h for particles [begin, end). */
void dt_kick(dt_particles *p, int begin, int end, double h);

/* x += v h; returns the largest squared displacement since the last build. */
double dt_drift(dt_particles *p, int begin, int end, double h);

#endif
