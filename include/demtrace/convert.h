/*
** demtrace convert: a material/interaction card from one convention to
** another, so that the forces agree where an exact mapping exists, with a
** readable explanation of every change and of every detail that has none
** (docs/conventions.md).
**
** A card is a JSON object with the scene format's "materials" (optional,
** copied through) and "interactions" (required), and optionally
** "convention", which must then be the one converted from:
**
**   {"materials": {"sphere": {...}},
**    "interactions": [{"materials": ["sphere", "sphere"], "model": "hertz_mindlin",
**                      "restitution": 0.1, "friction": 0.1}]}
**
** The damping maps exactly: F^d = 2 c_conv beta sqrt(m* k) v, so
** beta_to = beta_from c_from / c_to keeps the viscous force (the converted
** card states beta_normal and beta_tangential explicitly). The other details
** (the Coulomb and rolling limits, the kind of tangential history) have no
** parameter that reproduces them; the explanation says so. An interaction's
** clamp_normal_force is no convention's rule and is carried across as it is.
*/
#ifndef DEMTRACE_CONVERT_H
#define DEMTRACE_CONVERT_H

#include "demtrace/errors.h"
#include "demtrace/scene.h"

/* Convert the card `text` (named `name` in messages). On success *card is
** the converted card (JSON, 2-space indent, reals with 17 digits, ending in
** a newline) and *explanation the lines explaining it; the caller frees
** both. Messages name the file and the JSON path, as the scene loader's do. */
int dt_convert_card(const char *text, const char *name, dt_convention from, dt_convention to,
                    char **card, char **explanation, dt_error *err);

/* The restitution whose beta(e) is `beta` (the inverse of dt_damping_ratio):
** e = exp(-pi beta / sqrt(1 - beta^2)); 0 for beta >= 1 (no restitution
** gives that damping). */
double dt_restitution_of_beta(double beta);

#endif
