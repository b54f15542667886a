/*
** Loading a JSON scene: the pipeline (format: docs/scene-format.md).
**
**   parse -> select the case (apply its "set") -> apply --set overrides
**   -> canonical text -> validate and fill the dt_scene -> generators
**
** Cases and overrides edit the parsed tree, not the dt_scene, so that every
** value goes through the same validation whatever its origin, and so that
** the canonical text is exactly the scene that ran. In the canonical text
** "cases" is replaced by "case": the selected case's name; loading that text
** again gives the same scene.
*/
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/overrides.h"
#include "scene/scene_internal.h"
#include "scene/scene_load.h"
#include "scene/text.h"

static const char *const top_level_keys[] = {
    "name", "description", "time_step", "duration", "integrator", "convention",
    "convention_rules", "seed", "skin", "allow_large_time_step", "gravity", "materials",
    "interactions", "particles", "walls", "drawdown", "output", "validity", "cases",
    "case", NULL};

static const char *const case_keys[] = {"name", "description", "set", NULL};

/* The top level must be an object; duplicate keys are refused, since the
** one that would silently win is a guess. */
static json_t *parse(const char *text, size_t length, const char *name,
                     dt_error *err)
{
    json_error_t e;
    json_t *root = json_loadb(text, length, JSON_REJECT_DUPLICATES, &e);
    if (!root) {
        if (e.line > 0)
            dt_fail(err, DT_ERR_INPUT, "%s:%d:%d: invalid JSON: %s", name, e.line,
                    e.column, e.text);
        else
            dt_fail(err, DT_ERR_INPUT, "%s: invalid JSON: %s", name, e.text);
        return NULL;
    }
    if (!json_is_object(root)) {
        char got[128];
        dt_jdescribe(root, got, sizeof got);
        dt_fail(err, DT_ERR_INPUT,
                "%s: expected an object at the top level, got %s", name, got);
        json_decref(root);
        return NULL;
    }
    return root;
}

/* True when the override path starts with the key `key`. */
static bool path_starts_with(const char *path, const char *key)
{
    size_t n = strlen(key);
    return strncmp(path, key, n) == 0 &&
           (path[n] == '\0' || path[n] == '.' || path[n] == '[');
}

/* Check the structure of every case (not only the selected one, so that a
** typo in any case is found at once) and collect their names. */
static int read_cases(const dt_jctx *c, const json_t *root,
                      char names[][DT_NAME_MAX], int capacity, int *count)
{
    *count = 0;
    const json_t *cases = json_object_get(root, "cases");
    if (!cases) return 0;
    char what[64];
    snprintf(what, sizeof what, "an array of 1 to %d cases", DT_MAX_CASES);
    if (!json_is_array(cases) || json_array_size(cases) == 0 ||
        json_array_size(cases) > DT_MAX_CASES)
        return dt_jexpected(c, "cases", what, cases);
    if (json_object_get(root, "case"))
        return dt_jfail(c, "case", "expected no \"case\" beside \"cases\" (a case "
                                   "is selected when the scene is loaded)");
    int n = (int)json_array_size(cases);
    if (n > capacity)
        return dt_jfail(c, "cases", "expected at most %d cases, got %d", capacity, n);
    for (int k = 0; k < n; k++) {
        char path[DT_JPATH_MAX], child[DT_JPATH_MAX];
        const json_t *one = json_array_get(cases, (size_t)k);
        dt_jpath_index(path, "cases", (size_t)k);
        if (dt_jv_type(c, one, path, JSON_OBJECT, "an object {\"name\": ..., \"set\": {...}}") < 0 ||
            dt_jcheck_keys(c, one, path, case_keys) < 0 ||
            dt_jstring(c, one, path, "name", DT_REQUIRED, names[k], DT_NAME_MAX) < 0)
            return -1;
        for (int j = 0; j < k; j++) {
            if (strcmp(names[j], names[k]) == 0) {
                dt_jpath_key(child, path, "name");
                return dt_jfail(c, child, "the name \"%s\" is already taken by cases[%d]; "
                                "expected unique case names", names[k], j);
            }
        }
        const json_t *value;
        if (dt_jmember(c, one, path, "description", DT_OPTIONAL, "a string", &value,
                       child) > 0 &&
            dt_jv_type(c, value, child, JSON_STRING, "a string") < 0)
            return -1;
        const json_t *set;
        if (dt_jmember(c, one, path, "set", DT_OPTIONAL, "", &set, child) > 0) {
            if (dt_jv_type(c, set, child, JSON_OBJECT,
                           "an object of \"path\": value overrides") < 0)
                return -1;
            const char *key;
            json_object_foreach((json_t *)set, key, value) {
                (void)value;
                if (path_starts_with(key, "cases") || path_starts_with(key, "case"))
                    return dt_jfail(c, child, "%s: a case cannot change the cases", key);
            }
        }
    }
    *count = n;
    return 0;
}

/* Replace "cases" by "case" and apply the selected case's "set". */
static int select_case(dt_jctx *c, json_t *root, const char *wanted)
{
    char names[DT_MAX_CASES][DT_NAME_MAX];
    int count;
    if (read_cases(c, root, names, DT_MAX_CASES, &count) < 0) return -1;
    bool named = wanted && wanted[0];
    if (count == 0) {
        const json_t *recorded = json_object_get(root, "case");
        if (named && !(json_is_string(recorded) &&
                       strcmp(json_string_value(recorded), wanted) == 0))
            return dt_jfail(c, "cases", "unknown case \"%s\"; the scene has no cases",
                            wanted);
        return 0;
    }
    int chosen = 0;
    if (named) {
        while (chosen < count && strcmp(names[chosen], wanted) != 0) chosen++;
        if (chosen == count) {
            const char *list[DT_MAX_CASES];
            char defined[DT_MAX_CASES * (DT_NAME_MAX + 2)];
            for (int k = 0; k < count; k++) list[k] = names[k];
            dt_jlist(defined, sizeof defined, list, count);
            return dt_jfail(c, "cases", "unknown case \"%s\"; defined: %s", wanted,
                            defined);
        }
    }
    json_t *one = json_array_get(json_object_get(root, "cases"), (size_t)chosen);
    json_t *set = json_object_get(one, "set");
    if (set) {
        char where[DT_JPATH_MAX + 64];
        snprintf(where, sizeof where, "%s: cases[%d].set:", c->file, chosen);
        const char *key;
        json_t *value;
        json_object_foreach(set, key, value) {
            if (dt_override_apply(root, key, json_deep_copy(value), where, c->err) < 0)
                return -1;
        }
        /* Kept alive past the removal of "cases", for dt_jfail's "set by case". */
        c->case_set = json_incref(set);
    }
    if (json_object_set_new(root, "case", json_string(names[chosen])) < 0 ||
        json_object_del(root, "cases") < 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "%s: out of memory", c->file);
    return 0;
}

static int apply_command_line(const dt_jctx *c, json_t *root,
                              const dt_override *overrides, int count)
{
    for (int k = 0; k < count; k++) {
        const char *path = overrides[k].path ? overrides[k].path : "";
        char where[300];
        if (overrides[k].origin) snprintf(where, sizeof where, "%s: set", overrides[k].origin);
        else snprintf(where, sizeof where, "command line: --set");
        if (path_starts_with(path, "cases") || path_starts_with(path, "case"))
            return dt_fail(c->err, DT_ERR_INPUT,
                           "%s %s: the cases cannot be "
                           "overridden; select a case instead", where, path);
        json_t *value = dt_override_value(overrides[k].value ? overrides[k].value : "");
        if (!value) return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
        if (dt_override_apply(root, path, value, where, c->err) < 0)
            return -1;
    }
    return 0;
}

/* "dir/scene.json" -> "dir/": where the scene's relative file names start. */
static void base_dir_of(const char *name, char *out, size_t size)
{
    const char *slash = strrchr(name, '/');
    size_t n = slash ? (size_t)(slash - name) + 1 : 0;
    if (n >= size) n = 0;
    memcpy(out, name, n);
    out[n] = '\0';
}

/* Keys and names from the file appear in messages as they are; a JSON
** string may hold "\n" or other control characters, and a message must stay
** one printable line. */
static int one_line(dt_error *err)
{
    if (err)
        for (char *p = err->message; *p; p++)
            if ((unsigned char)*p < 0x20 || *p == 0x7f) *p = '?';
    return -1;
}

typedef int (*load_step)(dt_load *l);

/* Each step may rely on what the steps before it filled in. */
static const load_step steps[] = {
    dt_load_settings,     dt_load_materials, dt_load_interactions,
    dt_load_walls,        dt_load_drawdown,  dt_load_particles,
    dt_load_output,       dt_load_validity,  dt_check_materials_in_use,
    dt_make_particles,    dt_check_output,
};

const char *dt_scene_text_convention_text(const char *canonical_text, dt_convention convention, char *out,
                                          size_t size)
{
    dt_scene scene;
    dt_scene_init(&scene);
    scene.convention = convention;
    json_t *root = canonical_text ? json_loads(canonical_text, 0, NULL) : NULL;
    const json_t *rules = json_object_get(root, "convention_rules");
    for (int k = 0; k < DT_RULE_COUNT; k++) {
        const json_t *rule = json_object_get(rules, dt_rule_names[k]);
        if (json_is_boolean(rule))
            *dt_rule_choice_of(&scene.convention_rules, k) = json_is_true(rule) ? DT_RULE_ON : DT_RULE_OFF;
    }
    json_decref(root);
    return dt_scene_convention_text(&scene, out, size);
}

bool dt_scene_texts_same_run(const char *a, const char *b)
{
    json_t *ta = a ? json_loads(a, 0, NULL) : NULL;
    json_t *tb = b ? json_loads(b, 0, NULL) : NULL;
    bool same = json_is_object(ta) && json_is_object(tb);
    if (same) {
        json_object_del(ta, "description");
        json_object_del(tb, "description");
        same = json_equal(ta, tb);
    }
    json_decref(ta);
    json_decref(tb);
    return same;
}

static int load(const char *text, size_t length, const char *name,
                const dt_override *overrides, int override_count,
                const char *case_name, dt_scene *scene, dt_error *err)
{
    if (!overrides || override_count < 0) override_count = 0;
    dt_scene_init(scene);
    snprintf(scene->source_path, sizeof scene->source_path, "%s", name);
    json_t *root = parse(text, length, name, err);
    if (!root) return one_line(err);
    dt_load l;
    memset(&l, 0, sizeof l);
    l.c.file = name;
    l.c.err = err;
    l.root = root;
    l.scene = scene;
    base_dir_of(name, l.base_dir, sizeof l.base_dir);
    int status = select_case(&l.c, root, case_name);
    if (status == 0) status = apply_command_line(&l.c, root, overrides, override_count);
    /* From here on a refused value that an override set says so. */
    l.c.overrides = overrides;
    l.c.override_count = override_count;
    if (status == 0) {
        const json_t *recorded = json_object_get(root, "case");
        l.c.case_name = json_is_string(recorded) ? json_string_value(recorded) : "";
        scene->canonical_text = json_dumps(root, JSON_SORT_KEYS | JSON_COMPACT);
        if (!scene->canonical_text)
            status = dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", name);
    }
    if (status == 0) status = dt_jcheck_keys(&l.c, root, "", top_level_keys);
    for (size_t k = 0; status == 0 && k < sizeof steps / sizeof steps[0]; k++)
        status = steps[k](&l);
    free(l.particle_material);
    json_decref((json_t *)l.c.case_set);
    json_decref(root);
    if (status < 0) {
        dt_scene_free(scene);
        return one_line(err);
    }
    return 0;
}

int dt_scene_load_text(const char *text, const char *name_for_messages,
                       const dt_override *overrides, int override_count,
                       const char *case_name, dt_scene *scene, dt_error *err)
{
    return load(text, strlen(text), name_for_messages, overrides, override_count,
                case_name, scene, err);
}

int dt_scene_load(const char *path, const dt_override *overrides,
                  int override_count, const char *case_name, dt_scene *scene,
                  dt_error *err)
{
    char *text;
    size_t length;
    if (dt_read_file(path, &text, &length, err) < 0) {
        dt_scene_init(scene);
        return -1;
    }
    int status = load(text, length, path, overrides, override_count, case_name,
                      scene, err);
    free(text);
    return status;
}

int dt_scene_list_cases(const char *path, char names[][DT_NAME_MAX],
                        int capacity, dt_error *err)
{
    char *text;
    size_t length;
    if (dt_read_file(path, &text, &length, err) < 0) return -1;
    json_t *root = parse(text, length, path, err);
    free(text);
    if (!root) return one_line(err);
    dt_jctx c = {.file = path, .err = err};
    int count;
    int status = read_cases(&c, root, names, capacity, &count);
    json_decref(root);
    return status < 0 ? one_line(err) : count;
}
