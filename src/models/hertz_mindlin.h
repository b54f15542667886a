/*
** Hertz normal force (spec: models.md, Hertz-Mindlin).
**
**   F_n^H = (4/3) E* sqrt(R*) delta^(3/2),  k_n = 2 E* sqrt(R* delta)
**
** computed through sqrt(R* delta) once; k_n is the tangent stiffness that the
** viscous term uses.
*/
#ifndef DT_MODELS_HERTZ_MINDLIN_H
#define DT_MODELS_HERTZ_MINDLIN_H

#include <math.h>

#include "engine/world_impl.h"

static inline double dt_hertz_normal(const dt_pair_params *pp, double r_eff,
                                     double overlap, double *k_n)
{
    double root = sqrt(r_eff * overlap);
    *k_n = 2.0 * pp->e_star * root;
    return (4.0 / 3.0) * pp->e_star * root * overlap;
}

#endif
