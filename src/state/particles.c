/*
** Particle arrays (see state.h): one allocation per field, zeroed, so that
** unused fields of a fresh state are well-defined bits for the trace.
*/
#include "state/state.h"

#include <stdlib.h>

/* Every double array of dt_particles, in declaration order. */
#define DT_PARTICLE_DOUBLE_FIELDS(X) \
    X(px) X(py) X(pz) X(vx) X(vy) X(vz) X(wx) X(wy) X(wz) \
    X(fx) X(fy) X(fz) X(tx) X(ty) X(tz) \
    X(radius) X(mass) X(inv_mass) X(inv_inertia) \
    X(ref_x) X(ref_y) X(ref_z)

int dt_particles_alloc(dt_particles *p, int count)
{
    size_t n = count > 0 ? (size_t)count : 1;
    p->count = count;
    bool ok = true;
#define ALLOC(field) ok = ok && (p->field = calloc(n, sizeof(double))) != NULL;
    DT_PARTICLE_DOUBLE_FIELDS(ALLOC)
#undef ALLOC
    ok = ok && (p->material = calloc(n, sizeof(int32_t))) != NULL;
    if (!ok) {
        dt_particles_free(p);
        return -1;
    }
    return 0;
}

void dt_particles_free(dt_particles *p)
{
#define FREE(field) free(p->field); p->field = NULL;
    DT_PARTICLE_DOUBLE_FIELDS(FREE)
#undef FREE
    free(p->material);
    p->material = NULL;
    p->count = 0;
}
