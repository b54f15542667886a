/* Explicit (forward) Euler: both updates from the state at t_n. First order
** and not symplectic: an undamped contact gains energy (see tests). */
#include "integrators/integrator.h"

static double explicit_euler_after(dt_particles *p, double dt, int begin, int end)
{
    double max2 = dt_drift(p, begin, end, dt);
    dt_kick(p, begin, end, dt);
    return max2;
}

const dt_integrator dt_explicit_euler = {
    .kind = DT_INTEGRATOR_EXPLICIT_EULER,
    .name = "explicit_euler",
    .force_evaluation = "forces and damping at (x_n, v_n), t_n",
    .forces_after_drift = false,
    .before_forces = NULL,
    .after_forces = explicit_euler_after,
};
