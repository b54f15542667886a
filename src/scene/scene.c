/*
** The dt_scene container: initialisation, release, the dt_scene_add_*()
** helpers and the name<->enum tables.
**
** dt_scene has no capacity fields, so every append reallocates the array to
** its exact new size. That is correct for any malloc'd array, including the
** ones tests build by hand with calloc(); bulk producers (the generator, the
** loader's particle list and positions import) append once per batch, so
** this costs nothing where counts are large.
*/
#include "scene/scene_internal.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const dt_convention_names[DT_CONVENTION_COUNT] = {
    [DT_CONVENTION_EDEM] = "edem",
    [DT_CONVENTION_PFC] = "pfc",
    [DT_CONVENTION_LIGGGHTS] = "liggghts",
};

const char *const dt_integrator_names[DT_INTEGRATOR_COUNT] = {
    [DT_INTEGRATOR_EXPLICIT_EULER] = "explicit_euler",
    [DT_INTEGRATOR_SYMPLECTIC_EULER] = "symplectic_euler",
    [DT_INTEGRATOR_VELOCITY_VERLET] = "velocity_verlet",
};

const char *const dt_model_names[DT_MODEL_COUNT] = {
    [DT_MODEL_HERTZ_MINDLIN] = "hertz_mindlin",
    [DT_MODEL_EEPA] = "eepa",
};

const char *const dt_rule_names[DT_RULE_COUNT + 1] = {"displacement_history", "limit_includes_damping",
                                                     "rotate_rolling", "scaled_wall_rolling", NULL};

dt_rule_choice *dt_rule_choice_of(dt_rule_overrides *o, int k)
{
    dt_rule_choice *fields[DT_RULE_COUNT] = {&o->displacement_history, &o->limit_includes_damping,
                                             &o->rotate_rolling, &o->scaled_wall_rolling};
    return fields[k];
}

const char *dt_scene_convention_text(const dt_scene *scene, char *out, size_t size)
{
    dt_rule_overrides rules = scene->convention_rules;
    int used = snprintf(out, size, "%s convention", dt_convention_name(scene->convention));
    const char *joint = " with ";
    for (int k = 0; k < DT_RULE_COUNT; k++) {
        dt_rule_choice choice = *dt_rule_choice_of(&rules, k);
        if (choice == DT_RULE_OF_CONVENTION || used < 0 || (size_t)used >= size) continue;
        used += snprintf(out + used, size - (size_t)used, "%s%s %s", joint, dt_rule_names[k],
                         choice == DT_RULE_ON ? "on" : "off");
        joint = ", ";
    }
    return out;
}

void dt_scene_init(dt_scene *scene)
{
    memset(scene, 0, sizeof *scene);
    scene->integrator = DT_INTEGRATOR_VELOCITY_VERLET;
    scene->convention = DT_CONVENTION_EDEM;
    scene->seed = 1;
    scene->output.kpi_every = 1;
    scene->validity = dt_default_validity();
}

void dt_scene_free(dt_scene *scene)
{
    free(scene->materials);
    free(scene->interactions);
    free(scene->particles);
    free(scene->walls);
    free(scene->canonical_text);
    dt_scene_init(scene);
}

/* Make room for `add` more elements after `count`. */
static int reserve(void **array, size_t element_size, int count, int add)
{
    if (add < 0 || count < 0 || count > INT32_MAX - add) return -1;
    size_t needed = (size_t)count + (size_t)add;
    if (add == 0) return 0;
    if (needed > SIZE_MAX / element_size) return -1;
    void *grown = realloc(*array, needed * element_size);
    if (!grown) return -1;
    *array = grown;
    return 0;
}

static int append(void **array, int *count, size_t element_size,
                  const void *elements, int add)
{
    if (reserve(array, element_size, *count, add) < 0) return -1;
    int first = *count;
    if (add > 0)
        memcpy((char *)*array + (size_t)first * element_size, elements,
               (size_t)add * element_size);
    *count += add;
    return first;
}

int dt_scene_add_material(dt_scene *scene, const dt_material *material)
{
    return append((void **)&scene->materials, &scene->material_count,
                  sizeof *material, material, 1);
}

int dt_scene_add_interaction(dt_scene *scene, const dt_interaction *interaction)
{
    return append((void **)&scene->interactions, &scene->interaction_count,
                  sizeof *interaction, interaction, 1);
}

int dt_scene_add_particle(dt_scene *scene, const dt_particle_def *particle)
{
    return dt_scene_append_particles(scene, particle, 1);
}

int dt_scene_append_particles(dt_scene *scene, const dt_particle_def *particles,
                              int count)
{
    return append((void **)&scene->particles, &scene->particle_count,
                  sizeof *particles, particles, count);
}

int dt_scene_add_wall(dt_scene *scene, const dt_wall_def *wall)
{
    return append((void **)&scene->walls, &scene->wall_count, sizeof *wall,
                  wall, 1);
}

static const char *name_of(const char *const *names, int count, int value)
{
    if (value < 0 || value >= count) return "unknown";
    return names[value];
}

static int value_of(const char *const *names, int count, const char *name)
{
    if (!name) return -1;
    for (int k = 0; k < count; k++)
        if (strcmp(names[k], name) == 0) return k;
    return -1;
}

const char *dt_convention_name(dt_convention convention)
{
    return name_of(dt_convention_names, DT_CONVENTION_COUNT, (int)convention);
}

const char *dt_integrator_name(dt_integrator_kind integrator)
{
    return name_of(dt_integrator_names, DT_INTEGRATOR_COUNT, (int)integrator);
}

const char *dt_model_name(dt_model_kind model)
{
    return name_of(dt_model_names, DT_MODEL_COUNT, (int)model);
}

int dt_convention_from_name(const char *name)
{
    return value_of(dt_convention_names, DT_CONVENTION_COUNT, name);
}

int dt_integrator_from_name(const char *name)
{
    return value_of(dt_integrator_names, DT_INTEGRATOR_COUNT, name);
}

int dt_model_from_name(const char *name)
{
    return value_of(dt_model_names, DT_MODEL_COUNT, name);
}
