/* The integrator table, indexed by dt_integrator_kind, and the kick and
** drift every integrator is made of, as vector loops over the particle
** arrays (common/vector_clones.h). */
#include "integrators/integrator.h"

#include "common/vector_clones.h"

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

/* One component of a kick, x += a (m h) per particle: restrict parameters
** tell the vectoriser the arrays are separate allocations. The same
** operations as one loop over all six components, so the same bits. */
DT_VECTOR_CLONES(static, kick_component, (double *restrict v, const double *restrict f,
                                           const double *restrict inverse, double h, int begin, int end),
                 (v, f, inverse, h, begin, end))
{
    for (int k = begin; k < end; k++) v[k] += f[k] * (inverse[k] * h);
}

void dt_kick(dt_particles *p, int begin, int end, double h)
{
    kick_component(p->vx, p->fx, p->inv_mass, h, begin, end);
    kick_component(p->vy, p->fy, p->inv_mass, h, begin, end);
    kick_component(p->vz, p->fz, p->inv_mass, h, begin, end);
    kick_component(p->wx, p->tx, p->inv_inertia, h, begin, end);
    kick_component(p->wy, p->ty, p->inv_inertia, h, begin, end);
    kick_component(p->wz, p->tz, p->inv_inertia, h, begin, end);
}

DT_VECTOR_CLONES(static, drift_component, (double *restrict x, const double *restrict v, double h,
                                            int begin, int end), (x, v, h, begin, end))
{
    for (int k = begin; k < end; k++) x[k] += v[k] * h;
}

double dt_drift(dt_particles *p, int begin, int end, double h)
{
    drift_component(p->px, p->vx, h, begin, end);
    drift_component(p->py, p->vy, h, begin, end);
    drift_component(p->pz, p->vz, h, begin, end);
    /* the largest displacement in a scalar pass: `d2 > max2` (which skips a
    ** NaN) is not a reduction the compiler may vectorise */
    double max2 = 0.0;
    for (int k = begin; k < end; k++) {
        double dx = p->px[k] - p->ref_x[k], dy = p->py[k] - p->ref_y[k], dz = p->pz[k] - p->ref_z[k];
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > max2) max2 = d2;
    }
    return max2;
}
