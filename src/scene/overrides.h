/*
** Overrides: "path = value" edits of a parsed scene tree, from --set on the
** command line or from a case's "set" (internal to the scene loader).
**
** Path syntax: keys joined by "." with [index] for array elements,
** "interactions[0].restitution", "materials.ore.density". Every step must
** exist, except that the last one may be a missing key of an existing object
** (it is then created); arrays never grow.
*/
#ifndef DT_SCENE_OVERRIDES_H
#define DT_SCENE_OVERRIDES_H

#include <jansson.h>

#include "demtrace/errors.h"

/* The value of a --set: the text as JSON when it parses as any JSON value
** ("0.5", "true", "[0,0,-9.81]"), otherwise the text itself as a string, so
** that --set integrator=symplectic_euler needs no quotes. New reference, or
** NULL when out of memory. */
json_t *dt_override_value(const char *text);

/* root[path] = value, taking the reference to `value` in every case.
** Messages start with `where` ("command line: --set") followed by the path. */
int dt_override_apply(json_t *root, const char *path, json_t *value,
                      const char *where, dt_error *err);

#endif
