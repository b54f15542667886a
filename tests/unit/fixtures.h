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
    dt_integrator_kind integrator;
    dt_convention convention;
    dt_eepa_params eepa;
} collision_setup;

/* Scene A (and B with an offset): two spheres R = 0.5 m, rho = 1000, nu = 0.3,
** approaching at 1 m/s each along x, rotation restricted, dt = 5e-5 s. */
collision_setup collision_defaults(void);
void collision_scene(dt_scene *scene, const collision_setup *setup);

/* The cohesive ore's EEPA parameters (scene D) with the given F_0. */
dt_eepa_params ore_eepa(double pull_off_force);

#endif
