/*
** EEPA normal force with its history (docs/models.md, EEPA).
**
**   F = F_0 + min(k_1 d^m, max(k_2 (d^m - d_p^m), -k_a d^chi))
**
** Each evaluation: (1) reloading from the adhesion branch starts a new k_2
** branch through the previous point; (2) the force and its branch; (3) on
** the virgin loading branch the envelope d_e = lambda_p^(1/m) d moves and
** fixes the adhesion branch (F_min, k_a). The force stays continuous at
** every switch because the adhesion branch only changes while loading.
*/
#ifndef DT_MODELS_EEPA_H
#define DT_MODELS_EEPA_H

#include <math.h>

#include "common/portable_math.h"
#include "models/pair_params.h"

/* delta^exponent with the Hertz-like exponent 1.5 computed exactly as the
** Hertz model does, so that EEPA with m = 1.5 and no plasticity reproduces
** Hertz-Mindlin bit for bit; any other exponent by the engine's own pow,
** whose bits do not depend on the CPU or the libm (common/portable_math.h). */
static inline double dt_eepa_power(double delta, double exponent)
{
    if (exponent == 1.5) return sqrt(delta) * delta;
    return dt_pow(delta, exponent);
}

/* The adhesion branch fixed by the envelope overlap d_e. */
static inline void dt_eepa_adhesion_branch(const dt_pair_params *pp, double k2,
                                           double r_eff, dt_eepa_state *s)
{
    double f0 = pp->eepa_f0;
    double de_m = s->delta_p_m;  /* d_e^m: on the loading branch d_p = d_e */
    double f_lim = f0 - k2 * de_m;
    double contact_radius = sqrt(2.0 * s->delta_e * r_eff);
    double f_surface = f0 - 1.5 * M_PI * pp->eepa_gamma * contact_radius;
    s->f_min = f_surface > f_lim ? f_surface : 0.5 * (f0 + f_lim);
    double pull = f0 - s->f_min;
    if (pull > 0.0) {
        double delta_min = dt_pow(de_m - pull / k2, 1.0 / pp->eepa_m);
        s->k_a = pull / dt_eepa_power(delta_min, pp->eepa_chi);
    } else {
        s->k_a = 0.0;
    }
}

/* The elastic EEPA force at overlap > 0; sets the branch's tangent stiffness
** and F_min, and advances the history. A fresh state (all zero) is a new
** contact: its first evaluation is on the loading branch (k_2 > k_1), which
** sets F_min and k_a. */
__attribute__((always_inline)) static inline double dt_eepa_normal(const dt_pair_params *pp, double r_eff,
                                    double overlap, dt_eepa_state *s,
                                    double *k_n, double *f_min)
{
    double k1 = (4.0 / 3.0) * pp->e_star * sqrt(r_eff);
    double k2 = k1 / (1.0 - pp->eepa_lambda);
    double m = pp->eepa_m, chi = pp->eepa_chi;

    if (s->branch == DT_EEPA_ADHESION && overlap > s->delta_prev)
        s->delta_p_m = dt_eepa_power(s->delta_prev, m) +
                       s->k_a * dt_eepa_power(s->delta_prev, chi) / k2;

    double d_m = dt_eepa_power(overlap, m);
    double loading = k1 * d_m;
    double unloading = k2 * (d_m - s->delta_p_m);
    double adhesion = -s->k_a * dt_eepa_power(overlap, chi);
    double inner = unloading >= adhesion ? unloading : adhesion;
    double force;
    if (loading <= inner) {
        s->branch = DT_EEPA_LOADING;
        force = loading;
        *k_n = m * loading / overlap;
    } else if (unloading >= adhesion) {
        s->branch = DT_EEPA_UNLOADING;
        force = unloading;
        *k_n = m * k2 * d_m / overlap;
    } else {
        s->branch = DT_EEPA_ADHESION;
        force = adhesion;
        *k_n = chi * -adhesion / overlap;
    }
    if (s->branch == DT_EEPA_LOADING) {
        s->delta_e = pp->eepa_lambda_pow * overlap;
        s->delta_p_m = pp->eepa_lambda * d_m;
        dt_eepa_adhesion_branch(pp, k2, r_eff, s);
    }
    s->delta_prev = overlap;
    *f_min = s->f_min;
    return pp->eepa_f0 + force;
}

#endif
