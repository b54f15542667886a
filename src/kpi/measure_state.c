/*
** The state view: checks, and the per-particle quantities every measurement
** uses (mass, kinetic energy), so that they are defined in one place.
*/
#include "measure_internal.h"

#include <math.h>

int dt_kpi_check_state(const dt_state_view *state, bool needs_mass, const char *what,
                       dt_error *err)
{
    if (!state) return dt_fail(err, DT_ERR_INPUT, "%s: no state; expected a state view", what);
    if (state->count < 0)
        return dt_fail(err, DT_ERR_INPUT, "%s: particle count %d; expected >= 0", what,
                       state->count);
    if (state->count == 0) return 0;
    if (!state->px || !state->py || !state->pz || !state->radius)
        return dt_fail(err, DT_ERR_INPUT,
                       "%s: state without positions or radii; expected px, py, pz and radius",
                       what);
    if (needs_mass && !state->mass && !(state->density > 0.0))
        return dt_fail(err, DT_ERR_INPUT,
                       "%s: state without masses and density %g kg/m^3; expected masses "
                       "or a density > 0", what, state->density);
    for (int k = 0; k < state->count; k++)
        if (!(state->radius[k] > 0.0) || !isfinite(state->radius[k]))
            return dt_fail(err, DT_ERR_INPUT, "%s: particle %d has radius %g m; expected > 0",
                           what, k, state->radius[k]);
    for (int k = 0; k < state->count; k++)
        if (!isfinite(state->px[k]) || !isfinite(state->py[k]) || !isfinite(state->pz[k]))
            return dt_fail(err, DT_ERR_INPUT,
                           "%s: particle %d at (%g, %g, %g) m; expected a finite position",
                           what, k, state->px[k], state->py[k], state->pz[k]);
    return 0;
}

int dt_kpi_check_grid(const dt_bin_grid *grid, const char *what, dt_error *err)
{
    if (grid->counts[0] < 1 || grid->counts[1] < 1 || grid->counts[2] < 1)
        return dt_fail(err, DT_ERR_INPUT,
                       "%s: grid of %d x %d x %d bins; expected at least 1 in each direction",
                       what, grid->counts[0], grid->counts[1], grid->counts[2]);
    static const char axis_names[3] = {'x', 'y', 'z'};
    for (int a = 0; a < 3; a++)
        if (!(grid->box.max[a] > grid->box.min[a]))
            return dt_fail(err, DT_ERR_INPUT,
                           "%s: box %c from %g to %g m; expected min < max", what,
                           axis_names[a], grid->box.min[a], grid->box.max[a]);
    return 0;
}

bool dt_kpi_bin_span(double lo, double hi, int n, double a, double b, int *first, int *last)
{
    if (b <= lo || a >= hi) return false;
    double scale = (double)n / (hi - lo);
    double f = floor((a - lo) * scale) - 1.0, l = floor((b - lo) * scale) + 1.0;
    *first = f < 0.0 ? 0 : (int)f;
    *last = l > (double)(n - 1) ? n - 1 : (int)l;
    return *first <= *last;
}

double dt_state_mass(const dt_state_view *state, int k)
{
    if (state->mass) return state->mass[k];
    double r = state->radius[k];
    return state->density * 4.0 / 3.0 * M_PI * r * r * r;
}

/* A missing velocity array reads as zeros. */
static double component(const double *v, int k)
{
    return v ? v[k] : 0.0;
}

double dt_state_kinetic_energy(const dt_state_view *state, int k)
{
    double m = dt_state_mass(state, k), r = state->radius[k];
    double vx = component(state->vx, k), vy = component(state->vy, k),
           vz = component(state->vz, k);
    double wx = component(state->wx, k), wy = component(state->wy, k),
           wz = component(state->wz, k);
    double inertia = 0.4 * m * r * r;   /* solid sphere, kg m^2 */
    return 0.5 * m * (vx * vx + vy * vy + vz * vz) +
           0.5 * inertia * (wx * wx + wy * wy + wz * wz);
}
