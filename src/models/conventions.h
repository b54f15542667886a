/*
** The conventions table (docs/conventions.md): the implementation
** details in which codes differ for the "same" model, one row per code.
** Where a code's behaviour is not documented publicly the row follows edem;
** docs/conventions.md says which entries those are. No row clamps the total
** normal force: that is a per-interaction option of the scene
** (clamp_normal_force), off by default in every code.
**
** A header, not a source file, so that engine/world.c (the damping factor
** into the pair parameters, the row's rules with the scene's
** convention_rules into the world) and demtrace convert read one table.
** The force kernels are compiled once per combination of the rules the law
** reads (engine/contact_batch.c), not per row.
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
        .scaled_wall_rolling = false,
    },
    [DT_CONVENTION_PFC] = {
        .damping_factor = 1.0,
        .displacement_history = false,
        .limit_includes_damping = false,
        .rotate_rolling = true,
        .scaled_wall_rolling = false,
    },
    [DT_CONVENTION_LIGGGHTS] = {
        .damping_factor = SQRT_5_6,
        .displacement_history = true,
        .limit_includes_damping = true,
        .rotate_rolling = false,
        .scaled_wall_rolling = true,
    },
};

#endif
