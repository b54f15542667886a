/* Symplectic Euler (the central-difference / leapfrog scheme of most DEM
** codes): kick with the forces at t_n, then drift with the new velocity. */
#include "integrators/integrator.h"

static double symplectic_euler_after(dt_particles *p, double dt, int begin, int end)
{
    dt_kick(p, begin, end, dt);
    return dt_drift(p, begin, end, dt);
}

const dt_integrator dt_symplectic_euler = {
    .kind = DT_INTEGRATOR_SYMPLECTIC_EULER,
    .name = "symplectic_euler",
    .force_evaluation = "forces and damping at (x_n, v_n), t_n",
    .forces_after_drift = false,
    .before_forces = NULL,
    .after_forces = symplectic_euler_after,
};
