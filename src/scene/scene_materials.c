/*
** Materials and interactions, and the cross-checks between them and what
** uses them: every material a particle uses needs a density and must not be
** rigid, and every pair of materials that can touch (particle-particle and
** particle-wall) needs exactly one interaction.
*/
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene_internal.h"
#include "scene/scene_load.h"
#include "scene/text.h"

static const char *const material_keys[] = {
    "shear_modulus", "youngs_modulus", "poisson", "density", "rigid", NULL};

static const char *const interaction_keys[] = {
    "materials", "model", "restitution", "friction", "rolling_friction",
    "beta_normal", "beta_tangential", "clamp_normal_force", "eepa", NULL};

/* The EEPA parameters: all required, each with its admissible range
** (docs/models.md, EEPA). */
typedef struct eepa_field {
    const char *key;
    dt_range range;
    size_t offset;
} eepa_field;

static const eepa_field eepa_fields[] = {
    {"pull_off_force", {-INFINITY, 0, true, false},
     offsetof(dt_eepa_params, pull_off_force)},
    {"plasticity_ratio", {0, 1, false, true},
     offsetof(dt_eepa_params, plasticity_ratio)},
    {"loading_exponent", {1, INFINITY, true, true},
     offsetof(dt_eepa_params, loading_exponent)},
    {"adhesion_exponent", {0, INFINITY, true, true},
     offsetof(dt_eepa_params, adhesion_exponent)},
    {"surface_energy", {0, INFINITY, false, true},
     offsetof(dt_eepa_params, surface_energy)},
    {"tangential_stiffness_factor", {0, INFINITY, true, true},
     offsetof(dt_eepa_params, tangential_stiffness_factor)},
};
#define EEPA_FIELD_COUNT (sizeof eepa_fields / sizeof eepa_fields[0])

/* Material names appear in JSON paths ("materials.ore.density"), so they
** are restricted to characters that cannot be mistaken for path syntax. */
static bool valid_material_name(const char *name)
{
    size_t n = strlen(name);
    if (n == 0 || n >= DT_NAME_MAX) return false;
    for (size_t k = 0; k < n; k++) {
        char ch = name[k];
        bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                  (ch >= '0' && ch <= '9') || ch == '_' || ch == '-';
        if (!ok) return false;
    }
    return true;
}

static int read_material(dt_load *l, const char *name, const json_t *value,
                         const char *path)
{
    const dt_jctx *c = &l->c;
    dt_material m;
    memset(&m, 0, sizeof m);
    snprintf(m.name, sizeof m.name, "%s", name);
    if (dt_jv_type(c, value, path, JSON_OBJECT, "an object of material properties") < 0 ||
        dt_jcheck_keys(c, value, path, material_keys) < 0)
        return -1;
    int has_g = dt_jnumber(c, value, path, "shear_modulus", DT_OPTIONAL,
                           dt_range_above(0), &m.shear_modulus);
    int has_e = has_g < 0 ? -1 : dt_jnumber(c, value, path, "youngs_modulus",
                                            DT_OPTIONAL, dt_range_above(0),
                                            &m.youngs_modulus);
    if (has_e < 0 ||
        dt_jnumber(c, value, path, "poisson", DT_REQUIRED,
                   (dt_range){0, 0.5, false, false}, &m.poisson) < 0 ||
        dt_jnumber(c, value, path, "density", DT_OPTIONAL, dt_range_above(0),
                   &m.density) < 0 ||
        dt_jbool(c, value, path, "rigid", DT_OPTIONAL, &m.rigid) < 0)
        return -1;
    if (!has_g && !has_e)
        return dt_jfail(c, path, "expected shear_modulus or youngs_modulus (or "
                                 "both), got neither");
    /* Both given: both are kept as written, consistent or not. */
    if (!has_g) m.shear_modulus = m.youngs_modulus / (2 * (1 + m.poisson));
    if (!has_e) m.youngs_modulus = 2 * m.shear_modulus * (1 + m.poisson);
    if (dt_scene_add_material(l->scene, &m) < 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_load_materials(dt_load *l)
{
    const dt_jctx *c = &l->c;
    char path[DT_JPATH_MAX];
    const json_t *materials;
    const char *what = "an object of named materials, {\"glass\": {...}}";
    if (dt_jmember(c, l->root, "", "materials", DT_REQUIRED, what, &materials,
                   path) < 0)
        return -1;
    if (!json_is_object(materials) || json_object_size(materials) == 0)
        return dt_jexpected(c, path, what, materials);
    const char *name;
    json_t *value;
    json_object_foreach((json_t *)materials, name, value) {
        char child[DT_JPATH_MAX], quoted[80];
        dt_jpath_key(child, path, name);
        if (!valid_material_name(name)) {
            dt_quote(name, strlen(name), quoted, sizeof quoted);
            return dt_jfail(c, child, "expected a material name of at most %d "
                            "letters, digits, '_' or '-', got %s",
                            DT_NAME_MAX - 1, quoted);
        }
        if (read_material(l, name, value, child) < 0) return -1;
    }
    l->particle_material = calloc((size_t)l->scene->material_count, sizeof(bool));
    if (!l->particle_material)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_material_ref(const dt_load *l, const json_t *value, const char *path,
                    int *index)
{
    const dt_scene *scene = l->scene;
    char defined[512];
    const char *names[64];
    int listed = scene->material_count < 64 ? scene->material_count : 64;
    for (int k = 0; k < listed; k++) names[k] = scene->materials[k].name;
    dt_jlist(defined, sizeof defined, names, listed);
    if (!json_is_string(value)) {
        char what[600];
        snprintf(what, sizeof what, "a material name (defined: %s)", defined);
        return dt_jexpected(&l->c, path, what, value);
    }
    for (int k = 0; k < scene->material_count; k++) {
        if (strcmp(scene->materials[k].name, json_string_value(value)) == 0) {
            *index = k;
            return 1;
        }
    }
    char quoted[80];
    dt_quote(json_string_value(value), json_string_length(value), quoted, sizeof quoted);
    return dt_jfail(&l->c, path, "unknown material %s; defined: %s", quoted, defined);
}

static int find_interaction(const dt_scene *scene, int a, int b)
{
    for (int k = 0; k < scene->interaction_count; k++) {
        const dt_interaction *in = &scene->interactions[k];
        if ((in->material_a == a && in->material_b == b) ||
            (in->material_a == b && in->material_b == a))
            return k;
    }
    return -1;
}

static int read_eepa(dt_load *l, const json_t *interaction, const char *path,
                     dt_interaction *in)
{
    const dt_jctx *c = &l->c;
    char child[DT_JPATH_MAX];
    const json_t *eepa;
    int present = dt_jmember(c, interaction, path, "eepa",
                             in->model == DT_MODEL_EEPA ? DT_REQUIRED : DT_OPTIONAL,
                             "an object of the six EEPA parameters", &eepa, child);
    if (present <= 0) return present;
    if (in->model != DT_MODEL_EEPA)
        return dt_jfail(c, child, "expected no EEPA parameters with model %s "
                        "(they need \"model\": \"eepa\")", dt_model_name(in->model));
    const char *keys[EEPA_FIELD_COUNT + 1];
    for (size_t k = 0; k < EEPA_FIELD_COUNT; k++) keys[k] = eepa_fields[k].key;
    keys[EEPA_FIELD_COUNT] = NULL;
    if (dt_jv_type(c, eepa, child, JSON_OBJECT,
                   "an object of the six EEPA parameters") < 0 ||
        dt_jcheck_keys(c, eepa, child, keys) < 0)
        return -1;
    for (size_t k = 0; k < EEPA_FIELD_COUNT; k++) {
        double *field = (double *)((char *)&in->eepa + eepa_fields[k].offset);
        if (dt_jnumber(c, eepa, child, eepa_fields[k].key, DT_REQUIRED,
                       eepa_fields[k].range, field) < 0)
            return -1;
    }
    return 1;
}

/* The clamp holds the total Hertz-Mindlin normal force at >= 0 where the
** damping would turn it attractive at the end of a contact (docs/models.md,
** "Hertz–Mindlin"). EEPA's attraction is its law, not an artefact of
** the damping, so an EEPA interaction refuses the clamp. */
static int read_clamp(dt_load *l, const json_t *interaction, const char *path,
                      dt_interaction *in)
{
    const dt_jctx *c = &l->c;
    int present = dt_jbool(c, interaction, path, "clamp_normal_force", DT_OPTIONAL,
                           &in->clamp_normal_force);
    if (present < 0) return -1;
    if (in->clamp_normal_force && in->model != DT_MODEL_HERTZ_MINDLIN) {
        char child[DT_JPATH_MAX];
        dt_jpath_key(child, path, "clamp_normal_force");
        return dt_jfail(c, child, "expected false with model %s (the clamp acts on "
                        "the Hertz-Mindlin total normal force), got true",
                        dt_model_name(in->model));
    }
    return 0;
}

static int read_interaction(dt_load *l, const json_t *value, const char *path)
{
    const dt_jctx *c = &l->c;
    dt_interaction in;
    memset(&in, 0, sizeof in);
    char child[DT_JPATH_MAX];
    const json_t *pair;
    const char *pair_what = "an array of 2 material names";
    if (dt_jv_type(c, value, path, JSON_OBJECT, "an object") < 0 ||
        dt_jcheck_keys(c, value, path, interaction_keys) < 0 ||
        dt_jmember(c, value, path, "materials", DT_REQUIRED, pair_what, &pair,
                   child) < 0)
        return -1;
    if (!json_is_array(pair) || json_array_size(pair) != 2)
        return dt_jexpected(c, child, pair_what, pair);
    int ends[2];
    for (size_t k = 0; k < 2; k++) {
        char end_path[DT_JPATH_MAX];
        dt_jpath_index(end_path, child, k);
        if (dt_material_ref(l, json_array_get(pair, k), end_path, &ends[k]) < 0)
            return -1;
    }
    in.material_a = ends[0];
    in.material_b = ends[1];
    int other = find_interaction(l->scene, ends[0], ends[1]);
    if (other >= 0)
        return dt_jfail(c, child, "a second interaction for %s and %s; expected "
                        "one per pair (interactions[%d] has them already)",
                        l->scene->materials[ends[0]].name,
                        l->scene->materials[ends[1]].name, other);
    int model = 0;
    if (dt_jchoice(c, value, path, "model", DT_REQUIRED, "model", dt_model_names,
                   DT_MODEL_COUNT, &model) < 0)
        return -1;
    in.model = (dt_model_kind)model;
    if (dt_jnumber(c, value, path, "restitution", DT_REQUIRED,
                   (dt_range){0, 1, true, false}, &in.restitution) < 0 ||
        dt_jnumber(c, value, path, "friction", DT_REQUIRED, dt_range_at_least(0),
                   &in.friction) < 0)
        return -1;
    int rolling = dt_jnumber(c, value, path, "rolling_friction", DT_OPTIONAL,
                             dt_range_at_least(0), &in.rolling_friction);
    if (rolling < 0) return -1;
    in.has_rolling = rolling > 0;
    in.beta_normal = in.beta_tangential = dt_damping_ratio(in.restitution);
    if (dt_jnumber(c, value, path, "beta_normal", DT_OPTIONAL,
                   dt_range_at_least(0), &in.beta_normal) < 0 ||
        dt_jnumber(c, value, path, "beta_tangential", DT_OPTIONAL,
                   dt_range_at_least(0), &in.beta_tangential) < 0 ||
        read_clamp(l, value, path, &in) < 0 ||
        read_eepa(l, value, path, &in) < 0)
        return -1;
    if (dt_scene_add_interaction(l->scene, &in) < 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_load_interactions(dt_load *l)
{
    const dt_jctx *c = &l->c;
    char path[DT_JPATH_MAX];
    const json_t *list;
    const char *what = "an array of interactions";
    if (dt_jmember(c, l->root, "", "interactions", DT_REQUIRED, what, &list, path) < 0)
        return -1;
    if (!json_is_array(list)) return dt_jexpected(c, path, what, list);
    for (size_t k = 0; k < json_array_size(list); k++) {
        char child[DT_JPATH_MAX];
        dt_jpath_index(child, path, k);
        if (read_interaction(l, json_array_get(list, k), child) < 0) return -1;
    }
    return 0;
}

static int need_interaction(dt_load *l, int a, int b, const char *who)
{
    if (find_interaction(l->scene, a, b) >= 0) return 0;
    return dt_jfail(&l->c, "interactions", "missing an interaction for materials %s "
                    "and %s (%s)", l->scene->materials[a].name,
                    l->scene->materials[b].name, who);
}

int dt_check_materials_in_use(dt_load *l)
{
    const dt_scene *scene = l->scene;
    const bool *used = l->particle_material;
    char material_path[DT_JPATH_MAX], path[DT_JPATH_MAX], who[256];
    for (int m = 0; m < scene->material_count; m++) {
        if (!used[m]) continue;
        const dt_material *mat = &scene->materials[m];
        dt_jpath_key(material_path, "materials", mat->name);
        if (mat->rigid) {
            dt_jpath_key(path, material_path, "rigid");
            return dt_jfail(&l->c, path, "expected false for a material that "
                            "particles use (rigid is for walls), got true");
        }
        if (!(mat->density > 0)) {
            dt_jpath_key(path, material_path, "density");
            return dt_jfail(&l->c, path, "missing required key; expected a number "
                            "> 0 for a material that particles use");
        }
    }
    for (int a = 0; a < scene->material_count; a++) {
        for (int b = a; b < scene->material_count && used[a]; b++) {
            if (!used[b]) continue;
            snprintf(who, sizeof who, "particles of %s meet particles of %s",
                     scene->materials[a].name, scene->materials[b].name);
            if (need_interaction(l, a, b, who) < 0) return -1;
        }
    }
    for (int w = 0; w < scene->wall_count; w++) {
        const dt_wall_def *wall = &scene->walls[w];
        for (int m = 0; m < scene->material_count; m++) {
            if (!used[m]) continue;
            int wm = wall->material >= 0 ? wall->material : m;
            snprintf(who, sizeof who, "particles of %s meet wall \"%s\"",
                     scene->materials[m].name, wall->name);
            if (need_interaction(l, m, wm, who) < 0) return -1;
        }
    }
    return 0;
}
