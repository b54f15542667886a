/*
** Rolling resistance type C: an elastic-perfectly-plastic spring on the
** bending rotation, no damping (docs/models.md).
**
**   k_r = k_t R*^2,  M = rotate(M_prev) - k_r dtheta_b,  |M| <= limit
**   dtheta_b = (w_rel - (w_rel . n) n) dt
*/
#ifndef DT_MODELS_ROLLING_C_H
#define DT_MODELS_ROLLING_C_H

#include "models/convention_rules.h"
#include "models/vec3.h"

/* moment: the stored M on i, updated in place. Selects, not branches (see
** vec3.h), so that the law vectorises. */
__attribute__((always_inline)) static inline void dt_rolling_moment(const dt_convention_rules *rules,
                                     double moment[3], const double n[3],
                                     const double w_rel[3], double k_t,
                                     double r_eff, double limit, double dt)
{
    double rotated[3] = {moment[0], moment[1], moment[2]};
    dt_rotate_into_plane(rotated, n);
    for (int c = 0; c < 3; c++) moment[c] = rules->rotate_rolling ? rotated[c] : moment[c];
    double bend[3];
    dt_tangential_part(w_rel, n, bend);
    double k_r = k_t * r_eff * r_eff;
    for (int c = 0; c < 3; c++) moment[c] -= k_r * bend[c] * dt;
    dt_limit_length(moment, limit > 0.0 ? limit : 0.0);
}

#endif
