/*
** Mass in a compartment (docs/measurements.md): the sum of the masses of the
** particles whose centres lie below the floor. A particle straddling the
** floor counts whole on the side of its centre.
*/
#include "measure_internal.h"

int dt_measure_mass_below(const dt_state_view *state, double z, double *mass,
                          dt_error *err)
{
    *mass = 0.0;
    if (dt_kpi_check_state(state, true, "mass below", err)) return -1;
    double sum = 0.0;   /* kg, summed in index order */
    for (int k = 0; k < state->count; k++)
        if (state->pz[k] < z) sum += dt_state_mass(state, k);
    *mass = sum;
    return 0;
}
