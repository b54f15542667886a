/*
** Reading a calibration study file (see calibration_study.h).
**
** The messages are the scene loader's (scene/json_read.h): the file, the
** key's path in --set syntax and what was expected, so a study file is
** judged as strictly as a scene file. What the file's values mean for the
** scene (a path that names nothing, a value out of its range) is the scene
** loader's to say when the first run loads it.
*/
#include "studies/calibration_study.h"

#include "scene/json_read.h"
#include "scene/text.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const top_keys[] = {"description", "scene", "set", "parameters", "targets",
                                       "coarse", "fine", NULL};
static const char *const parameter_keys[] = {"name", "set", "min", "max", NULL};
static const char *const target_keys[] = {"kpi", "value", "tolerance", "weight", "noise",
                                          "of_total_mass", NULL};
static const char *const coarse_keys[] = {"set", "points", NULL};
static const char *const fine_keys[] = {"set", "runs", "spacing", NULL};

/* A "set" object: each key a scene path, each value any JSON value. */
static int read_sets(const dt_jctx *c, const json_t *object, const char *path, dt_study_sets *out)
{
    out->count = 0;
    char child[DT_JPATH_MAX];
    const json_t *sets;
    int present = dt_jmember(c, object, path, "set", DT_OPTIONAL, "", &sets, child);
    if (present <= 0) return present;
    if (dt_jv_type(c, sets, child, JSON_OBJECT, "an object of scene paths and their values") < 0) return -1;
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)sets, key, value) {
        if (out->count == DT_STUDY_MAX_SETS)
            return dt_jfail(c, child, "more than %d values; expected at most %d", DT_STUDY_MAX_SETS,
                            DT_STUDY_MAX_SETS);
        char *text = json_dumps(value, JSON_ENCODE_ANY | JSON_COMPACT | JSON_REAL_PRECISION(17));
        size_t length = text ? strlen(text) : 0;
        if (!text || length >= DT_STUDY_TEXT || strlen(key) >= DT_STUDY_TEXT) {
            free(text);
            char where[DT_JPATH_MAX];
            dt_jpath_key(where, child, key);
            return dt_jfail(c, where, "expected a path and a value shorter than %d characters", DT_STUDY_TEXT);
        }
        snprintf(out->path[out->count], DT_STUDY_TEXT, "%s", key);
        memcpy(out->value[out->count], text, length + 1);
        free(text);
        out->count++;
    }
    return 1;
}

static int read_parameter(const dt_jctx *c, const json_t *p, const char *path, dt_study_parameter *out)
{
    if (dt_jv_type(c, p, path, JSON_OBJECT, "a parameter object") < 0 || dt_jcheck_keys(c, p, path, parameter_keys) ||
        dt_jstring(c, p, path, "name", DT_REQUIRED, out->name, sizeof out->name) < 0 ||
        dt_jnumber(c, p, path, "min", DT_REQUIRED, dt_range_any(), &out->min) < 0 ||
        dt_jnumber(c, p, path, "max", DT_REQUIRED, dt_range_any(), &out->max) < 0)
        return -1;
    char child[DT_JPATH_MAX];
    if (!(out->max > out->min)) {
        dt_jpath_key(child, path, "max");
        return dt_jfail(c, child, "expected a number above min (%.17g), got %.17g", out->min, out->max);
    }
    /* the grid and the normalized parameters divide by the width */
    if (!isfinite(out->max - out->min)) {
        dt_jpath_key(child, path, "max");
        return dt_jfail(c, child, "expected a range of finite width; max - min = %.17g - %.17g overflows",
                        out->max, out->min);
    }
    const json_t *paths;
    if (dt_jmember(c, p, path, "set", DT_REQUIRED, "an array of scene paths", &paths, child) < 0) return -1;
    size_t n = json_is_array(paths) ? json_array_size(paths) : 0;
    if (n < 1 || n > DT_STUDY_MAX_PATHS) {
        char what[96];
        snprintf(what, sizeof what, "an array of 1 to %d scene paths", DT_STUDY_MAX_PATHS);
        return dt_jexpected(c, child, what, paths);
    }
    out->path_count = (int)n;
    for (size_t k = 0; k < n; k++) {
        char element[DT_JPATH_MAX];
        dt_jpath_index(element, child, k);
        if (dt_jv_string(c, json_array_get(paths, k), element, out->paths[k], DT_STUDY_TEXT) < 0) return -1;
    }
    return 0;
}

static int read_target(const dt_jctx *c, const json_t *t, const char *path, dt_study_target *out)
{
    out->weight = 1.0;
    out->noise = out->of_total_mass = 0.0;
    if (dt_jv_type(c, t, path, JSON_OBJECT, "a target object") < 0 || dt_jcheck_keys(c, t, path, target_keys) ||
        dt_jstring(c, t, path, "kpi", DT_REQUIRED, out->kpi, sizeof out->kpi) < 0 ||
        dt_jnumber(c, t, path, "value", DT_REQUIRED, dt_range_any(), &out->value) < 0 ||
        dt_jnumber(c, t, path, "tolerance", DT_REQUIRED, dt_range_above(0), &out->tolerance) < 0 ||
        dt_jnumber(c, t, path, "weight", DT_OPTIONAL, dt_range_at_least(0), &out->weight) < 0 ||
        dt_jnumber(c, t, path, "noise", DT_OPTIONAL, dt_range_at_least(0), &out->noise) < 0 ||
        dt_jnumber(c, t, path, "of_total_mass", DT_OPTIONAL, dt_range_above(0), &out->of_total_mass) < 0)
        return -1;
    return 0;
}

/* A non-empty array of objects under `key`, each read by `read`. */
static int read_list(const dt_jctx *c, const json_t *root, const char *key, int max, const char *what,
                     int (*read)(const dt_jctx *, const json_t *, const char *, void *), void *items,
                     size_t item_size, int *count)
{
    char child[DT_JPATH_MAX], expected[128];
    snprintf(expected, sizeof expected, "an array of 1 to %d %s", max, what);
    const json_t *list;
    if (dt_jmember(c, root, "", key, DT_REQUIRED, expected, &list, child) < 0) return -1;
    size_t n = json_is_array(list) ? json_array_size(list) : 0;
    if (n < 1 || n > (size_t)max) return dt_jexpected(c, child, expected, list);
    for (size_t k = 0; k < n; k++) {
        char element[DT_JPATH_MAX];
        dt_jpath_index(element, child, k);
        if (read(c, json_array_get(list, k), element, (char *)items + k * item_size)) return -1;
    }
    *count = (int)n;
    return 0;
}

static int read_parameter_item(const dt_jctx *c, const json_t *v, const char *path, void *out)
{
    return read_parameter(c, v, path, out);
}

static int read_target_item(const dt_jctx *c, const json_t *v, const char *path, void *out)
{
    return read_target(c, v, path, out);
}

/* "coarse" or "fine": an object with its overrides and a count; `child`
** receives its path and `stage` the object, for the keys of its own. */
static int read_stage(const dt_jctx *c, const json_t *root, const char *key, const char *const *keys,
                      const char *count_key, long long lo, long long hi, dt_study_sets *sets, int *count,
                      const json_t **stage, char child[DT_JPATH_MAX])
{
    if (dt_jmember(c, root, "", key, DT_REQUIRED, "an object", stage, child) < 0 ||
        dt_jv_type(c, *stage, child, JSON_OBJECT, "an object") < 0 || dt_jcheck_keys(c, *stage, child, keys) ||
        read_sets(c, *stage, child, sets) < 0)
        return -1;
    long long n;
    if (dt_jint(c, *stage, child, count_key, DT_REQUIRED, lo, hi, &n) < 0) return -1;
    *count = (int)n;
    return 0;
}

static int read_study(const dt_jctx *c, const json_t *root, const char *path, dt_study *s)
{
    char scene[512], fine_path[DT_JPATH_MAX], coarse_path[DT_JPATH_MAX];
    const json_t *fine, *coarse;
    /* from a first fine run at the box's centre no point lies half the
    ** range or more away */
    const dt_range spacing = {.lo = 0, .hi = 0.5, .lo_open = true, .hi_open = true};
    if (dt_jcheck_keys(c, root, "", top_keys) ||
        dt_jstring(c, root, "", "scene", DT_REQUIRED, scene, sizeof scene) < 0 ||
        read_sets(c, root, "", &s->common) < 0 ||
        read_list(c, root, "parameters", DT_SURFACE_MAX_DIMS, "parameter objects", read_parameter_item,
                  s->parameters, sizeof s->parameters[0], &s->parameter_count) ||
        read_list(c, root, "targets", DT_STUDY_MAX_TARGETS, "target objects", read_target_item, s->targets,
                  sizeof s->targets[0], &s->target_count) ||
        read_stage(c, root, "fine", fine_keys, "runs", 1, DT_STUDY_MAX_FINE, &s->fine_sets, &s->fine_runs, &fine,
                   fine_path) ||
        dt_jnumber(c, fine, fine_path, "spacing", DT_OPTIONAL, spacing, &s->fine_spacing) < 0)
        return -1;
    /* the grid must determine a quadratic and stay a few hours of runs */
    int most = 3;
    while (pow(most + 1, s->parameter_count) <= DT_STUDY_MAX_COARSE) most++;
    if (read_stage(c, root, "coarse", coarse_keys, "points", 3, most, &s->coarse_sets, &s->coarse_points, &coarse,
                   coarse_path))
        return -1;
    const char *slash = strrchr(path, '/');
    snprintf(s->file_name, sizeof s->file_name, "%s", slash ? slash + 1 : path);
    if (scene[0] == '/' || !slash) snprintf(s->scene_path, sizeof s->scene_path, "%s", scene);
    else snprintf(s->scene_path, sizeof s->scene_path, "%.*s/%s", (int)(slash - path), path, scene);
    return 0;
}

/* A message quotes the file's own text (a key, jansson's "near '...'"),
** which may hold "\n" or other control characters: as the scene loader's,
** it must stay one printable line. */
static int one_line(dt_error *err)
{
    if (err)
        for (char *p = err->message; *p; p++)
            if ((unsigned char)*p < 0x20 || *p == 0x7f) *p = '?';
    return -1;
}

int dt_study_parse(const char *text, size_t length, const char *name, dt_study *study, dt_error *err)
{
    memset(study, 0, sizeof *study);
    json_error_t e;
    json_t *root = json_loadb(text, length, JSON_REJECT_DUPLICATES, &e);
    if (!root) {
        dt_fail(err, DT_ERR_INPUT, "%s:%d:%d: invalid JSON: %s", name, e.line, e.column, e.text);
        return one_line(err);
    }
    dt_jctx c = {.file = name, .err = err};
    int rc = json_is_object(root) ? read_study(&c, root, name, study)
                                  : dt_jexpected(&c, "", "an object at the top level", root);
    json_decref(root);
    return rc ? one_line(err) : 0;
}

int dt_study_load(const char *path, dt_study *study, dt_error *err)
{
    memset(study, 0, sizeof *study);
    char *text;
    size_t length;
    if (dt_read_file(path, &text, &length, err)) return -1;
    int rc = dt_study_parse(text, length, path, study, err);
    free(text);
    return rc;
}
