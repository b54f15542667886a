/*
** Reading a jansson tree with messages that name the file, the JSON path and
** what was expected (internal to the scene loader).
**
** Every reader takes the object, its path ("" for the top level) and a key;
** it returns 1 when the key was present and valid (the result written), 0
** when it was absent and optional (the result left as the caller preset it,
** which is how defaults are given), and -1 after filling the error. The path
** of a value is its parent's path joined with ".key" or "[index]", the same
** syntax as --set, so a message's path can be pasted into an override.
*/
#ifndef DT_SCENE_JSON_READ_H
#define DT_SCENE_JSON_READ_H

#include <jansson.h>
#include <stdbool.h>
#include <stddef.h>

#include "demtrace/scene.h"

#define DT_JPATH_MAX 512

typedef enum dt_need { DT_OPTIONAL = 0, DT_REQUIRED = 1 } dt_need;

/* A closed, open or half-open interval; infinite ends are unbounded. */
typedef struct dt_range {
    double lo, hi;
    bool lo_open, hi_open;
} dt_range;

dt_range dt_range_any(void);
dt_range dt_range_above(double lo);     /* (lo, inf) */
dt_range dt_range_at_least(double lo);  /* [lo, inf) */
dt_range dt_range_at_most(double hi);   /* (-inf, hi] */

/* What the messages need to know: the file, the error to fill, and the
** overrides that were applied, so that a refused value that came from the
** command line or from a case says so. */
typedef struct dt_jctx {
    const char *file;
    dt_error *err;
    const dt_override *overrides;
    int override_count;
    const json_t *case_set;   /* the selected case's "set", or NULL */
    const char *case_name;
} dt_jctx;

/* "FILE: PATH: message" (or "FILE: message" at the top level), plus where an
** overridden value came from. Always returns -1. */
int dt_jfail(const dt_jctx *c, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* "FILE: PATH: expected WHAT, got <description of got>". Returns -1. */
int dt_jexpected(const dt_jctx *c, const char *path, const char *what,
                 const json_t *got);

void dt_jpath_key(char out[DT_JPATH_MAX], const char *parent, const char *key);
void dt_jpath_index(char out[DT_JPATH_MAX], const char *parent, size_t index);

/* "null", "true", "-0.5", "a string \"abc\"", "an array of 2 elements", ... */
void dt_jdescribe(const json_t *value, char *out, size_t size);
/* "a, b, c" */
void dt_jlist(char *out, size_t size, const char *const *names, int count);

/* Refuse the first key of `object` that is not in `allowed` (NULL-ended). */
int dt_jcheck_keys(const dt_jctx *c, const json_t *object, const char *path,
                   const char *const *allowed);

/* object[key] with its path written to `child`: 1 present, 0 absent and
** optional, -1 absent and required ("missing required key; expected WHAT"). */
int dt_jmember(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, const char *what,
               const json_t **value, char child[DT_JPATH_MAX]);

/* Values that are not under a key of their own (array elements). */
int dt_jv_number(const dt_jctx *c, const json_t *value, const char *path,
                 dt_range range, double *out);
int dt_jv_vec3(const dt_jctx *c, const json_t *value, const char *path,
               double out[3]);
int dt_jv_string(const dt_jctx *c, const json_t *value, const char *path,
                 char *out, size_t capacity);
int dt_jv_type(const dt_jctx *c, const json_t *value, const char *path,
               json_type type, const char *what);

int dt_jnumber(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, dt_range range, double *out);
/* An integer in [lo, hi]; a real with an integral value is accepted too
** ("count": 2e4). */
int dt_jint(const dt_jctx *c, const json_t *object, const char *path,
            const char *key, dt_need need, long long lo, long long hi,
            long long *out);
int dt_jbool(const dt_jctx *c, const json_t *object, const char *path,
             const char *key, dt_need need, bool *out);
/* A non-empty string shorter than `capacity`. */
int dt_jstring(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, char *out, size_t capacity);
int dt_jvec3(const dt_jctx *c, const json_t *object, const char *path,
             const char *key, dt_need need, double out[3]);
/* One of `names`; `what` names the kind in the message ("integrator"). */
int dt_jchoice(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, const char *what,
               const char *const *names, int count, int *out);

#endif
