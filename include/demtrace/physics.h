/*
** demtrace physics: the choices a scene makes among the engine's contact
** models, conventions and integrators, and the formulas of a material that
** the scene loader and the engine share (docs/models.md). Below the scene
** format: the models and integrators need these and nothing of a scene.
*/
#ifndef DEMTRACE_PHYSICS_H
#define DEMTRACE_PHYSICS_H

typedef enum dt_model_kind {
    DT_MODEL_HERTZ_MINDLIN = 0,
    DT_MODEL_EEPA = 1
} dt_model_kind;

/* How the "same" model is implemented by a given code (docs/models.md,
** Conventions). */
typedef enum dt_convention {
    DT_CONVENTION_EDEM = 0,
    DT_CONVENTION_PFC = 1,
    DT_CONVENTION_LIGGGHTS = 2,
    DT_CONVENTION_COUNT
} dt_convention;

typedef enum dt_integrator_kind {
    DT_INTEGRATOR_EXPLICIT_EULER = 0,
    DT_INTEGRATOR_SYMPLECTIC_EULER = 1,
    DT_INTEGRATOR_VELOCITY_VERLET = 2,
    DT_INTEGRATOR_COUNT
} dt_integrator_kind;

/* beta(e) = -ln e / sqrt(ln^2 e + pi^2); beta(1) = 0. */
double dt_damping_ratio(double restitution);

/* Rayleigh time step of a sphere: pi R sqrt(rho/G) / (0.1631 nu + 0.8766). */
double dt_rayleigh_time_step(double radius, double density,
                             double shear_modulus, double poisson);

/* A solid sphere's mass rho 4/3 pi R^3 (kg) and moment of inertia
** 0.4 m R^2 (kg m^2): the world's values, which the loader refuses when
** they or their inverses are not finite. */
double dt_sphere_mass(double density, double radius);
double dt_sphere_inertia(double mass, double radius);

#endif
