/*
** The integrated state: particles and walls, as structure of arrays.
**
** Particle index k is also the particle's identifier: storage order never
** changes during a run, so every canonical order (contacts sorted by ids,
** force gathers by partner id, the trace's bytes) is the storage order.
** Arrays of three components are split into x, y, z arrays so that the
** integrator's loops stream through memory and vectorise.
*/
#ifndef DT_STATE_STATE_H
#define DT_STATE_STATE_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/scene.h"

typedef struct dt_particles {
    int count;
    /* integrated */
    double *px, *py, *pz;     /* position, m */
    double *vx, *vy, *vz;     /* velocity, m/s */
    double *wx, *wy, *wz;     /* angular velocity, rad/s */
    /* total force (gravity m g included: every sum starts there) and
    ** contact torque of the last force evaluation; velocity Verlet reads
    ** them at the next step, so they are part of a snapshot */
    double *fx, *fy, *fz;     /* N */
    double *tx, *ty, *tz;     /* N m */
    /* constant per particle */
    double *radius;           /* m */
    double *mass;             /* kg */
    double *inv_mass;         /* 1/kg */
    double *inv_inertia;      /* 1/(kg m^2); 0 for fixed rotation */
    int32_t *material;
    /* position at the last neighbour-list build, for the skin criterion */
    double *ref_x, *ref_y, *ref_z;
} dt_particles;

/* A wall at the current time. Its position is a pure function of time (the
** scene's motion schedule), never an accumulated sum, so a resumed run sees
** the same bits. */
typedef struct dt_wall {
    dt_wall_kind kind;
    double point[3];      /* current plane point / rectangle centre */
    double normal[3];
    double axis_u[3], axis_v[3];
    double half_u, half_v;
    double velocity[3];   /* current prescribed velocity */
    double ref_point[3];  /* point at the last neighbour-list build */
    int material;         /* -1: the particle's material */
    dt_wall_def def;      /* the scene's, copied: its motion schedule */
} dt_wall;

int dt_particles_alloc(dt_particles *p, int count);
void dt_particles_free(dt_particles *p);

/* Where the wall is and how fast it moves at time t (s). */
void dt_wall_kinematics(const dt_wall_def *def, double t, double point[3],
                        double velocity[3]);

/* The nearest point of the wall to x; returns the distance from x to it
** (signed for a plane: negative behind it). */
double dt_wall_nearest_point(const dt_wall *wall, const double x[3],
                             double nearest[3]);

#endif
