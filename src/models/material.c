/*
** Material-level formulas shared by the scene loader and the engine
** (docs/models.md, "Damping ratio" and "Time step"; the
** sphere's mass and inertia).
*/
#include <math.h>

#include "common/portable_math.h"
#include "demtrace/physics.h"

double dt_damping_ratio(double restitution)
{
    if (restitution >= 1.0) return 0.0;
    double log_e = dt_log(restitution);  /* not libm's log, whose last bit varies by CPU */
    return -log_e / sqrt(log_e * log_e + M_PI * M_PI);
}

double dt_rayleigh_time_step(double radius, double density,
                             double shear_modulus, double poisson)
{
    return M_PI * radius * sqrt(density / shear_modulus) /
           (0.1631 * poisson + 0.8766);
}

/* The order of the products is the one the golden traces were made with. */
double dt_sphere_mass(double density, double radius)
{
    return density * (4.0 / 3.0) * M_PI * radius * radius * radius;
}

double dt_sphere_inertia(double mass, double radius)
{
    return 0.4 * mass * radius * radius;
}
