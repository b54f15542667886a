/*
** The scene's top-level settings: name, time stepping, integrator,
** convention, seed, skin, gravity (constant or a schedule) and the output
** (KPI names and sampling).
*/
#include <limits.h>
#include <stdio.h>
#include <string.h>

#include "demtrace/probes.h"
#include "scene/scene_internal.h"
#include "scene/scene_load.h"

static const char *const gravity_segment_keys[] = {"from", "g", NULL};
static const char *const output_keys[] = {"kpi_every", "kpis", NULL};

/* "convention_rules": {"displacement_history": true, ...}, each key
** optional: one rule of the convention's row set otherwise, so that a run
** can take one difference between two codes at a time. */
static int read_convention_rules(dt_load *l)
{
    const dt_jctx *c = &l->c;
    char path[DT_JPATH_MAX];
    const json_t *rules;
    if (dt_jmember(c, l->root, "", "convention_rules", DT_OPTIONAL, "", &rules, path) <= 0) return 0;
    char names[128], what[192];
    dt_jlist(names, sizeof names, dt_rule_names, DT_RULE_COUNT);
    snprintf(what, sizeof what, "an object of rules and true or false (%s)", names);
    if (dt_jv_type(c, rules, path, JSON_OBJECT, what) < 0 ||
        dt_jcheck_keys(c, rules, path, dt_rule_names) < 0)
        return -1;
    for (int k = 0; k < DT_RULE_COUNT; k++) {
        bool on;
        int present = dt_jbool(c, rules, path, dt_rule_names[k], DT_OPTIONAL, &on);
        if (present < 0) return -1;
        if (present > 0) *dt_rule_choice_of(&l->scene->convention_rules, k) = on ? DT_RULE_ON : DT_RULE_OFF;
    }
    return 0;
}

/* "gravity": [gx, gy, gz], or a schedule [{"from": t, "g": [..]}, ...] whose
** "from" starts at 0 and strictly increases. Absent: no gravity at all
** (gravity_count 0), so the engine can skip it. */
static int read_gravity(dt_load *l)
{
    const dt_jctx *c = &l->c;
    dt_scene *scene = l->scene;
    char path[DT_JPATH_MAX];
    const json_t *value;
    if (dt_jmember(c, l->root, "", "gravity", DT_OPTIONAL, "", &value, path) <= 0)
        return 0;
    const json_t *first = json_array_get(value, 0);
    if (json_is_array(value) && !json_is_object(first)) {
        if (dt_jv_vec3(c, value, path, scene->gravity[0].g) < 0) return -1;
        scene->gravity[0].t_start = 0;
        scene->gravity_count = 1;
        return 0;
    }
    char what[128];
    snprintf(what, sizeof what,
             "an array of 3 numbers or a schedule of at most %d "
             "{\"from\": t, \"g\": [x, y, z]}",
             DT_MAX_GRAVITY_SEGMENTS);
    if (!json_is_array(value) || json_array_size(value) > DT_MAX_GRAVITY_SEGMENTS)
        return dt_jexpected(c, path, what, value);
    for (size_t k = 0; k < json_array_size(value); k++) {
        char segment_path[DT_JPATH_MAX];
        const json_t *segment = json_array_get(value, k);
        dt_gravity_segment *g = &scene->gravity[k];
        dt_jpath_index(segment_path, path, k);
        dt_range from = k == 0 ? (dt_range){0, 0, false, false}
                               : dt_range_above(scene->gravity[k - 1].t_start);
        if (dt_jv_type(c, segment, segment_path, JSON_OBJECT,
                       "an object {\"from\": t, \"g\": [x, y, z]}") < 0 ||
            dt_jcheck_keys(c, segment, segment_path, gravity_segment_keys) < 0 ||
            dt_jnumber(c, segment, segment_path, "from", DT_REQUIRED, from,
                       &g->t_start) < 0 ||
            dt_jvec3(c, segment, segment_path, "g", DT_REQUIRED, g->g) < 0)
            return -1;
    }
    scene->gravity_count = (int)json_array_size(value);
    return 0;
}

int dt_load_settings(dt_load *l)
{
    const dt_jctx *c = &l->c;
    const json_t *root = l->root;
    dt_scene *scene = l->scene;
    char path[DT_JPATH_MAX];
    const json_t *value;
    int integrator = (int)scene->integrator, convention = (int)scene->convention;
    long long seed = (long long)scene->seed;
    if (dt_jstring(c, root, "", "name", DT_REQUIRED, scene->name, DT_NAME_MAX) < 0)
        return -1;
    if (dt_jmember(c, root, "", "description", DT_OPTIONAL, "a string", &value,
                   path) > 0 &&
        dt_jv_type(c, value, path, JSON_STRING, "a string") < 0)
        return -1;
    if (dt_jstring(c, root, "", "case", DT_OPTIONAL, scene->case_name,
                   DT_NAME_MAX) < 0 ||
        dt_jnumber(c, root, "", "time_step", DT_REQUIRED, dt_range_above(0),
                   &scene->time_step) < 0 ||
        dt_jnumber(c, root, "", "duration", DT_REQUIRED, dt_range_above(0),
                   &scene->duration) < 0 ||
        dt_jchoice(c, root, "", "integrator", DT_OPTIONAL, "integrator",
                   dt_integrator_names, DT_INTEGRATOR_COUNT, &integrator) < 0 ||
        dt_jchoice(c, root, "", "convention", DT_OPTIONAL, "convention",
                   dt_convention_names, DT_CONVENTION_COUNT, &convention) < 0 ||
        dt_jint(c, root, "", "seed", DT_OPTIONAL, 0, LLONG_MAX, &seed) < 0 ||
        dt_jbool(c, root, "", "allow_large_time_step", DT_OPTIONAL,
                 &scene->allow_large_time_step) < 0)
        return -1;
    int skin = dt_jnumber(c, root, "", "skin", DT_OPTIONAL, dt_range_above(0),
                          &scene->skin);
    if (skin < 0) return -1;
    l->has_skin = skin > 0;
    scene->integrator = (dt_integrator_kind)integrator;
    scene->convention = (dt_convention)convention;
    scene->seed = (uint64_t)seed;
    if (read_convention_rules(l)) return -1;
    return read_gravity(l);
}

int dt_load_output(dt_load *l)
{
    const dt_jctx *c = &l->c;
    dt_output_def *out = &l->scene->output;
    char path[DT_JPATH_MAX], kpis_path[DT_JPATH_MAX];
    const json_t *output, *kpis;
    if (dt_jmember(c, l->root, "", "output", DT_OPTIONAL, "", &output, path) <= 0)
        return 0;
    long long every = out->kpi_every;
    if (dt_jv_type(c, output, path, JSON_OBJECT,
                   "an object {\"kpi_every\": n, \"kpis\": [...]}") < 0 ||
        dt_jcheck_keys(c, output, path, output_keys) < 0 ||
        dt_jint(c, output, path, "kpi_every", DT_OPTIONAL, 1, INT_MAX, &every) < 0)
        return -1;
    out->kpi_every = (int)every;
    if (dt_jmember(c, output, path, "kpis", DT_OPTIONAL, "", &kpis, kpis_path) <= 0)
        return 0;
    char what[64];
    snprintf(what, sizeof what, "an array of at most %d KPI names", DT_MAX_KPIS);
    if (!json_is_array(kpis) || json_array_size(kpis) > DT_MAX_KPIS)
        return dt_jexpected(c, kpis_path, what, kpis);
    for (size_t k = 0; k < json_array_size(kpis); k++) {
        char item[DT_JPATH_MAX];
        char *name = out->kpis[k];
        dt_jpath_index(item, kpis_path, k);
        if (dt_jv_string(c, json_array_get(kpis, k), item, name, DT_NAME_MAX) < 0)
            return -1;
        if (!dt_probe_name_valid(name))
            return dt_jfail(c, item,
                            "unknown KPI \"%s\"; expected a probe name such as "
                            "contact.overlap_ratio or particle[0].vx (the list "
                            "is in docs/scene-format.md)", name);
        for (size_t j = 0; j < k; j++)
            if (strcmp(out->kpis[j], name) == 0)
                return dt_jfail(c, item, "\"%s\" is already listed as kpis[%zu]",
                                name, j);
    }
    out->kpi_count = (int)json_array_size(kpis);
    return 0;
}

/* A KPI of one particle must name a particle the scene has; known only
** once the generators have run. */
int dt_check_output(dt_load *l)
{
    const dt_output_def *out = &l->scene->output;
    for (int k = 0; k < out->kpi_count; k++) {
        unsigned index;
        if (sscanf(out->kpis[k], "particle[%u]", &index) != 1) continue;
        if (index < (unsigned)l->scene->particle_count) continue;
        char path[DT_JPATH_MAX];
        dt_jpath_index(path, "output.kpis", (size_t)k);
        return dt_jfail(&l->c, path, "\"%s\" names particle %u; the scene has %d "
                        "particles", out->kpis[k], index, l->scene->particle_count);
    }
    return 0;
}
