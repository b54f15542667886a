/* The integrator table, indexed by dt_integrator_kind. */
#include "integrators/integrator.h"

#include <stddef.h>

const dt_integrator *dt_integrator_for(dt_integrator_kind kind)
{
    static const dt_integrator *const table[DT_INTEGRATOR_COUNT] = {
        [DT_INTEGRATOR_EXPLICIT_EULER] = &dt_explicit_euler,
        [DT_INTEGRATOR_SYMPLECTIC_EULER] = &dt_symplectic_euler,
        [DT_INTEGRATOR_VELOCITY_VERLET] = &dt_velocity_verlet,
    };
    if ((unsigned)kind >= DT_INTEGRATOR_COUNT) return NULL;
    return table[kind];
}
