/*
** The conventions table (docs/conventions.md): the implementation
** details in which codes differ for the "same" model, one row per code.
** Where a code's behaviour is not documented publicly the row follows edem;
** docs/conventions.md says which entries those are. No row clamps the total
** normal force: that is a per-interaction option of the scene
** (clamp_normal_force), off by default in every code.
**
** A header, not a source file: the force kernels are compiled once per row
** (engine/contact_batch.c), and the compiler must see the row's values to
** drop the code a convention does not use.
*/
#ifndef DT_MODELS_CONVENTIONS_H
#define DT_MODELS_CONVENTIONS_H

#include "demtrace/physics.h"
#include "models/convention_rules.h"

/* sqrt(5/6) rounded to double. */
#define SQRT_5_6 0.9128709291752769

static const dt_convention_rules dt_convention_table[DT_CONVENTION_COUNT] = {
    [DT_CONVENTION_EDEM] = {
        .damping_factor = SQRT_5_6,
        .displacement_history = false,
        .limit_includes_damping = false,
        .rotate_rolling = true,
    },
    [DT_CONVENTION_PFC] = {
        .damping_factor = 1.0,
        .displacement_history = false,
        .limit_includes_damping = false,
        .rotate_rolling = true,
    },
    [DT_CONVENTION_LIGGGHTS] = {
        .damping_factor = SQRT_5_6,
        .displacement_history = true,
        .limit_includes_damping = true,
        .rotate_rolling = false,
    },
};

#endif
