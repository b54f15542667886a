/*
** Internals of the scene module shared by its files (not a public API).
**
** The name tables are the one source of the accepted names: the name<->enum
** functions of scene.h and the loader's "expected one of ..." messages both
** read them, so the two can never disagree.
*/
#ifndef DT_SCENE_INTERNAL_H
#define DT_SCENE_INTERNAL_H

#include "demtrace/scene.h"

#define DT_MODEL_COUNT 2

extern const char *const dt_convention_names[DT_CONVENTION_COUNT];
/* The keys of "convention_rules", in the order of dt_rule_overrides. */
#define DT_RULE_COUNT 4
extern const char *const dt_rule_names[DT_RULE_COUNT + 1];
/* The field of rule k (dt_rule_names[k]) in o. */
dt_rule_choice *dt_rule_choice_of(dt_rule_overrides *o, int k);
extern const char *const dt_integrator_names[DT_INTEGRATOR_COUNT];
extern const char *const dt_model_names[DT_MODEL_COUNT];

/* Append `count` particles with one reallocation (generators add hundreds of
** thousands). Returns the index of the first, or -1 when out of memory. */
int dt_scene_append_particles(dt_scene *scene, const dt_particle_def *particles,
                              int count);

#endif
