/*
** What the contact law needs to know about one material pair, precomputed
** once from the scene (engine/world.c fills a table of them), and the
** history an EEPA contact carries from step to step. The models own these
** types; the engine stores them, and the law never looks at the scene.
*/
#ifndef DT_MODELS_PAIR_PARAMS_H
#define DT_MODELS_PAIR_PARAMS_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/physics.h"

typedef struct dt_pair_params {
    bool defined;
    dt_model_kind model;
    int32_t has_rolling;    /* 0 or 1; not a bool, which the vectorised law cannot gather */
    int32_t clamp_normal;   /* 0 or 1: Hertz-Mindlin total normal force held at >= 0 */
    double e_star;          /* E*, Pa */
    double g_star;          /* G*, Pa */
    double damp_normal;     /* 2 c_conv beta_n: F_n^d = damp_normal sqrt(m* k_n) rate */
    double damp_tangential; /* 2 c_conv beta_t */
    double root_kt_over_kn; /* sqrt(k_t / k_n) = sqrt(4 G* / E*) for Hertz-Mindlin */
    double friction;        /* mu_s */
    double rolling_friction;/* mu_r (0 without rolling) */
    /* EEPA (model == DT_MODEL_EEPA) */
    double eepa_f0, eepa_lambda, eepa_m, eepa_chi, eepa_gamma, eepa_ksf;
    double eepa_lambda_pow;  /* lambda_p^(1/m) */
} dt_pair_params;

/* EEPA history of one contact (docs/models.md, EEPA). Its bytes are part of
** the canonical contact record (engine/contact_record.h), hence no holes. */
typedef struct dt_eepa_state {
    double delta_e;      /* plastic overlap of the envelope, fixes the adhesion branch */
    double delta_p_m;    /* delta_p^m: offset of the current k_2 branch */
    double delta_prev;   /* overlap at the previous evaluation */
    double f_min;        /* adhesion branch: minimum force, N (from delta_e) */
    double k_a;          /* adhesion branch stiffness (from delta_e) */
    int32_t branch;      /* dt_eepa_branch of the previous evaluation */
    int32_t pad;         /* keeps the canonical bytes free of holes */
} dt_eepa_state;

_Static_assert(sizeof(dt_eepa_state) == 5 * sizeof(double) + 2 * sizeof(int32_t),
               "dt_eepa_state has padding: its bytes are hashed and snapshotted as they are");

enum dt_eepa_branch { DT_EEPA_LOADING = 0, DT_EEPA_UNLOADING = 1, DT_EEPA_ADHESION = 2 };

#endif
