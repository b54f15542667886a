/*
** Hertz normal force (docs/models.md, Hertz-Mindlin).
**
**   F_n^H = (4/3) E* sqrt(R*) delta^(3/2),  k_n = 2 E* sqrt(R* delta)
**
** computed from root = sqrt(R* delta), which the contact law computes once
** and shares with the tangential stiffness k_t = 8 G* root; k_n is the
** tangent stiffness that the viscous term uses.
*/
#ifndef DT_MODELS_HERTZ_MINDLIN_H
#define DT_MODELS_HERTZ_MINDLIN_H

#include <math.h>

#include "models/pair_params.h"

__attribute__((always_inline)) static inline double dt_hertz_normal(const dt_pair_params *pp, double root,
                                                                    double overlap, double *k_n)
{
    *k_n = 2.0 * pp->e_star * root;
    return (4.0 / 3.0) * pp->e_star * root * overlap;
}

#endif
