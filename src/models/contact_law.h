/*
** The contact law: from the geometry of one live contact and its history to
** the normal, tangential and rolling forces (docs/models.md).
**
** One inline function serves particle-particle and particle-wall contacts
** and every model; the `eepa` and `rolling` flags and the convention's rules
** are compile-time constants at each call site (engine/contact_batch.c
** compiles one kernel per combination), so a scene without adhesion or
** rolling runs none of that code.
*/
#ifndef DT_MODELS_CONTACT_LAW_H
#define DT_MODELS_CONTACT_LAW_H

#include <stdbool.h>

#include "models/convention_rules.h"
#include "models/pair_params.h"
#include "models/eepa.h"
#include "models/hertz_mindlin.h"
#include "models/rolling_c.h"
#include "models/tangential.h"
#include "models/vec3.h"

/* The tangential stiffness k_t = s 8 G* sqrt(R* delta) of a pair, from
** root = sqrt(R* delta); s is EEPA's k_sf, else 1. Shared with the
** tangential spring probe (run/probe_sampling.c), which turns a liggghts
** displacement history into its force. Always inlined, like every helper
** of the law: a plain inline function reaches the law's AVX2 and AVX-512
** clones (common/vector_clones.h, another target) only in the late
** inliner, after the passes the vectoriser depends on, and the law's loop
** stayed scalar. */
__attribute__((always_inline)) static inline double dt_tangential_stiffness(const dt_pair_params *pp, double root, bool is_eepa)
{
    return (is_eepa ? pp->eepa_ksf : 1.0) * 8.0 * pp->g_star * root;
}

typedef struct dt_contact_geometry {
    double n[3];        /* unit normal from i towards j */
    double overlap;     /* delta > 0, m */
    double r_eff;       /* R*, m */
    double m_eff;       /* m*, kg */
    double v_rel[3];    /* velocity of i relative to j at the contact point */
    double w_rel[3];    /* omega_i - omega_j (a wall: omega_i, or scaled_wall_rolling's rate) */
} dt_contact_geometry;

typedef struct dt_contact_result {
    double fn_elastic;  /* N, repulsive > 0 */
    double fn_total;    /* N, elastic + viscous (held at >= 0 where the pair clamps) */
    double f_t[3];      /* tangential force on i, N */
    double moment[3];   /* rolling moment on i, N m (0 without rolling) */
    double slides;      /* 1 on the Coulomb limit, else 0 */
    double clamped;     /* 1 when the normal force was clamped at 0, else 0 */
} dt_contact_result;

typedef struct dt_contact_memory {
    double *spring;         /* [3] */
    double *rolling;        /* [3] or NULL */
    dt_eepa_state *eepa;    /* or NULL */
} dt_contact_memory;

/* `eepa`, `rolling` and the rules are compile-time constants at the call
** site (engine/contact_batch.c compiles a kernel per combination of the
** rules); the
** per-pair options are selects, not branches (see vec3.h), so that the law
** vectorises over a batch of contacts without EEPA. */
__attribute__((always_inline)) static inline void dt_contact_law(const dt_pair_params *pp,
                                  const dt_convention_rules *rules,
                                  const dt_contact_geometry *g,
                                  dt_contact_memory mem, double dt,
                                  const bool eepa, const bool rolling,
                                  dt_contact_result *out)
{
    double k_n, f_min = 0.0;
    double root = sqrt(g->r_eff * g->overlap);  /* sqrt(R* delta), shared by k_n and k_t */
    bool is_eepa = eepa && pp->model == DT_MODEL_EEPA;
    if (is_eepa) {
        out->fn_elastic = dt_eepa_normal(pp, g->r_eff, g->overlap, mem.eepa, &k_n, &f_min);
    } else {
        out->fn_elastic = dt_hertz_normal(pp, root, g->overlap, &k_n);
    }
    double k_t = dt_tangential_stiffness(pp, root, is_eepa);
    /* sqrt(m* k) of the viscous terms: for Hertz-Mindlin k_t / k_n is the
    ** constant 4 G* / E*, so one square root serves both */
    double root_mk_n = sqrt(g->m_eff * k_n);
    double root_mk_t = is_eepa ? sqrt(g->m_eff * k_t) : root_mk_n * pp->root_kt_over_kn;
    double rate = dt_dot3(g->v_rel, g->n);  /* overlap growth, > 0 approaching */
    double fn_total = out->fn_elastic + pp->damp_normal * root_mk_n * rate;
    /* only Hertz-Mindlin pairs carry the flag (engine/world.c) */
    bool clamp = pp->clamp_normal && fn_total < 0.0;
    out->fn_total = clamp ? 0.0 : fn_total;
    out->clamped = clamp ? 1.0 : 0.0;

    double v_t[3];
    dt_tangential_part(g->v_rel, g->n, v_t);
    double coulomb = pp->friction * (out->fn_elastic - f_min);
    double coulomb_total = pp->friction * fabs(out->fn_total);
    out->slides = dt_tangential_force(rules, mem.spring, g->n, v_t, k_t,
                                      pp->damp_tangential * root_mk_t,
                                      coulomb, coulomb_total, dt, out->f_t);

    out->moment[0] = out->moment[1] = out->moment[2] = 0.0;
    if (rolling) {
        /* computed for every contact, kept where the pair has rolling
        ** resistance (its history stays untouched elsewhere) */
        double basis = rules->limit_includes_damping ? fabs(out->fn_total)
                                                     : out->fn_elastic - f_min;
        double limit = pp->rolling_friction * g->r_eff * basis;
        double moment[3] = {mem.rolling[0], mem.rolling[1], mem.rolling[2]};
        dt_rolling_moment(rules, moment, g->n, g->w_rel, k_t, g->r_eff, limit, dt);
        bool on = pp->has_rolling;
        for (int c = 0; c < 3; c++) {
            mem.rolling[c] = on ? moment[c] : mem.rolling[c];
            out->moment[c] = on ? moment[c] : 0.0;
        }
    }
}

#endif
