/* Scenes built in code for the engine's unit tests (no JSON involved), and
** small readers of a world's state. */
#ifndef DT_TEST_FIXTURES_H
#define DT_TEST_FIXTURES_H

#include "demtrace/scene.h"
#include "demtrace/world.h"

typedef struct collision_setup {
    dt_model_kind model;
    double restitution;
    double shear_modulus;     /* Pa */
    double friction;
    double offset;            /* lateral offset of sphere 2 (scene B), m */
    double time_step;         /* s */
    dt_integrator_kind integrator;
    dt_convention convention;
    double beta_factor;       /* beta = beta_factor beta(e) (pfc typed as edem: sqrt(5/6)) */
    bool clamp_normal_force;
    dt_eepa_params eepa;
} collision_setup;

/* Scene A (and B with an offset): two spheres R = 0.5 m, rho = 1000, nu = 0.3,
** approaching at 1 m/s each along x, rotation restricted, dt = 5e-5 s unless set. */
collision_setup collision_defaults(void);
void collision_scene(dt_scene *scene, const collision_setup *setup);

/* The cohesive ore's EEPA parameters (scene D) with the given F_0. */
dt_eepa_params ore_eepa(double pull_off_force);

/* The scene's only wall (the scene had none): a `kind` named `name` in z = 0
** facing +z, its u axis along x, of the particle's material; the caller
** sets a rectangle's extents. */
dt_wall_def *single_wall_at_z0(dt_scene *scene, const char *name, dt_wall_kind kind);

#endif

/* Scene C: a sphere R = 5 mm (G 100 MPa, nu 0.25, rho 3900, mu_s 0.2, e 0.1)
** dropped from 17.5 mm onto the plane z = 0 under g cos(theta); at t_tilt
** gravity gains its component g sin(theta) along +x. dt = 1e-5 s. */
void rolling_scene(dt_scene *scene, double rolling_friction, double theta_deg,
                   double t_tilt, dt_integrator_kind integrator);

/* A bed of `count` spheres (R 1 mm +- 10 %) on a jittered lattice with random
** velocities, falling under gravity into a box of five planes; model and
** rolling as asked. For determinism and performance tests. */
void falling_bed(dt_scene *scene, int count, dt_model_kind model, bool rolling, uint64_t seed);
