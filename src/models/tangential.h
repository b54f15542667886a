/*
** Tangential force with history: the incremental Mindlin spring and its
** Coulomb limit, in the two ways codes implement it (docs/models.md).
**
** Force history (edem, pfc): the stored spring S is carried into the new
** tangent plane keeping its length, then S -= k_t v_t dt; |S| <= limit with
** limit = mu_s (F_n^elastic - F_min); damping is added on top.
**
** Displacement history (liggghts): xi += v_t dt, projected into the tangent
** plane without rescaling; S = -k_t xi with the current k_t; the limit is
** mu_s |F_n| with F_n including damping, and a sliding contact carries the
** limited spring alone, with xi rescaled to match.
*/
#ifndef DT_MODELS_TANGENTIAL_H
#define DT_MODELS_TANGENTIAL_H

#include "models/convention_rules.h"
#include "models/pair_params.h"
#include "models/vec3.h"

/* history: S (force) or xi (displacement); v_t: tangential relative velocity
** of i at the contact; limit_elastic = mu_s (F_n^elastic - F_min) and
** limit_total = mu_s |F_n| (damping included): the Coulomb limits of the two
** conventions; returns 1 when the contact slides, else 0. The rules are
** compile-time constants in the kernels (engine/contact_batch.c), and the
** rest is written as selects (see vec3.h) so that the law vectorises. */
__attribute__((always_inline)) static inline double dt_tangential_force(const dt_convention_rules *rules,
                                      double history[3], const double n[3],
                                      const double v_t[3], double k_t,
                                      double damping, double limit_elastic,
                                      double limit_total, double dt,
                                      double f_t[3])
{
    double viscous[3] = {-damping * v_t[0], -damping * v_t[1], -damping * v_t[2]};
    if (!rules->displacement_history) {
        dt_rotate_into_plane(history, n);
        for (int c = 0; c < 3; c++) history[c] -= k_t * v_t[c] * dt;
        double slides = dt_limit_length(history, limit_elastic > 0.0 ? limit_elastic : 0.0);
        for (int c = 0; c < 3; c++) f_t[c] = history[c] + viscous[c];
        return slides;
    }
    for (int c = 0; c < 3; c++) history[c] += v_t[c] * dt;
    double projected[3];
    dt_tangential_part(history, n, projected);
    for (int c = 0; c < 3; c++) history[c] = projected[c];
    double spring[3] = {-k_t * history[0], -k_t * history[1], -k_t * history[2]};
    /* limit_elastic can be a rounding below 0 under EEPA (F_el - F_min) */
    double limit = rules->limit_includes_damping ? limit_total : (limit_elastic > 0.0 ? limit_elastic : 0.0);
    double spring2 = dt_dot3(spring, spring);
    bool slides = spring2 > limit * limit;
    double ratio = limit / sqrt(spring2);
    for (int c = 0; c < 3; c++) {
        f_t[c] = slides ? spring[c] * ratio : spring[c] + viscous[c];
        history[c] = slides ? history[c] * ratio : history[c];
    }
    return slides ? 1.0 : 0.0;
}

#endif
