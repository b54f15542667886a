/* Velocity Verlet: half kick, drift, forces at the new positions, half kick.
** The forces of the previous evaluation are part of the state (and of a
** snapshot) because the first half kick of the next step needs them. */
#include "integrators/integrator.h"

static double velocity_verlet_before(dt_particles *p, double dt, int begin, int end)
{
    dt_kick(p, begin, end, 0.5 * dt);
    return dt_drift(p, begin, end, dt);
}

static double velocity_verlet_after(dt_particles *p, double dt, int begin, int end)
{
    dt_kick(p, begin, end, 0.5 * dt);
    return 0.0;
}

const dt_integrator dt_velocity_verlet = {
    .kind = DT_INTEGRATOR_VELOCITY_VERLET,
    .name = "velocity_verlet",
    .force_evaluation = "forces at x_n+1, damping at the half-step velocity v_n+1/2, t_n+1",
    .forces_after_drift = true,
    .before_forces = velocity_verlet_before,
    .after_forces = velocity_verlet_after,
};
