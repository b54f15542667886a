/*
** The implementation details in which codes differ for the "same" model
** (docs/conventions.md): one row of models/conventions.h's table. The
** damping factor goes into the pair parameters (engine/world.c); the
** contact law reads the three rules after it at compile time
** (engine/contact_batch.c); the wall contacts' gather
** (engine/contact_gather.h) reads scaled_wall_rolling.
*/
#ifndef DT_MODELS_CONVENTION_RULES_H
#define DT_MODELS_CONVENTION_RULES_H

#include <stdbool.h>

typedef struct dt_convention_rules {
    double damping_factor;       /* c_conv */
    bool displacement_history;   /* liggghts: xi += v_t dt, S = -k_t xi */
    bool limit_includes_damping; /* liggghts: |F_t| <= mu |F_n| with damping */
    bool rotate_rolling;         /* re-project M into the new tangent plane */
    bool scaled_wall_rolling;    /* liggghts: a wall contact bends at w (R - delta/2) / (R - delta) */
} dt_convention_rules;

#endif
