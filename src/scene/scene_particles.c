/*
** Particles: an explicit list, the loose generator, or a positions file.
**
** dt_load_particles() validates the section (and fills an explicit list);
** dt_make_particles() runs the generator or reads the file after the whole
** scene has been validated, then sets the default skin, which depends on the
** smallest radius. Imported particles keep the file's order: that order is
** part of what makes two runs start identically.
*/
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "demtrace/positions.h"
#include "scene/scene_internal.h"
#include "scene/scene_load.h"

static const char *const particle_keys[] = {
    "material", "radius", "position", "velocity", "angular_velocity",
    "fixed_rotation", NULL};
static const char *const generate_section_keys[] = {"generate", NULL};
static const char *const generate_keys[] = {
    "count", "material", "radius", "region", "fixed_rotation", NULL};
static const char *const region_keys[] = {"min", "max", NULL};
static const char *const file_keys[] = {"file", "material", "fixed_rotation", NULL};

/* The world divides by each sphere's mass and moment of inertia: a radius
** that makes either (or its inverse) infinite, such as 1e308 m, is refused
** here with the radii that work at the material's density, instead of
** failing at step 1 as a time step too large. `got` describes the value.
** A material without a density is refused later (dt_check_materials_in_use). */
static int check_mass(const dt_load *l, const char *path, int material, double radius, const char *got)
{
    const dt_material *m = &l->scene->materials[material];
    double mass = dt_sphere_mass(m->density, radius), inertia = dt_sphere_inertia(mass, radius);
    if (!(m->density > 0) ||
        (isfinite(mass) && isfinite(1.0 / mass) && isfinite(inertia) && isfinite(1.0 / inertia)))
        return 0;
    /* m = rho 4/3 pi R^3 and I = rho 8/15 pi R^5 each in [1 / DBL_MAX, DBL_MAX],
    ** in logarithms so that a huge density cannot overflow the bounds */
    double big = log(DBL_MAX), log_m = log(m->density) + log(4.0 / 3.0 * M_PI);
    double log_i = log(m->density) + log(8.0 / 15.0 * M_PI);
    double lo = fmax(exp((-big - log_m) / 3), exp((-big - log_i) / 5));
    double hi = fmin(exp((big - log_m) / 3), exp((big - log_i) / 5));
    return dt_jfail(&l->c, path, "expected a radius from about %.2g to %.2g m, where the mass and moment of "
                    "inertia at density %g kg/m^3 are finite and non-zero, got %s", lo, hi, m->density, got);
}

/* check_mass of the number at obj["radius"], described as the file has it. */
static int check_radius_mass(const dt_load *l, const json_t *obj, const char *path, int material, double radius)
{
    char child[DT_JPATH_MAX], got[128];
    dt_jpath_key(child, path, "radius");
    dt_jdescribe(json_object_get(obj, "radius"), got, sizeof got);
    return check_mass(l, child, material, radius, got);
}

/* obj["material"] (required) as an index, marked as used by particles. */
static int particle_material(dt_load *l, const json_t *obj, const char *path,
                             int *index)
{
    char child[DT_JPATH_MAX];
    const json_t *name;
    if (dt_jmember(&l->c, obj, path, "material", DT_REQUIRED, "a material name",
                   &name, child) < 0 ||
        dt_material_ref(l, name, child, index) < 0)
        return -1;
    l->particle_material[*index] = true;
    return 0;
}

static int read_particle(dt_load *l, const json_t *value, const char *path,
                         dt_particle_def *out)
{
    const dt_jctx *c = &l->c;
    dt_particle_def p;
    memset(&p, 0, sizeof p);
    if (dt_jv_type(c, value, path, JSON_OBJECT, "an object") < 0 ||
        dt_jcheck_keys(c, value, path, particle_keys) < 0 ||
        particle_material(l, value, path, &p.material) < 0 ||
        dt_jnumber(c, value, path, "radius", DT_REQUIRED, dt_range_above(0),
                   &p.radius) < 0 ||
        dt_jvec3(c, value, path, "position", DT_REQUIRED, p.position) < 0 ||
        dt_jvec3(c, value, path, "velocity", DT_OPTIONAL, p.velocity) < 0 ||
        dt_jvec3(c, value, path, "angular_velocity", DT_OPTIONAL,
                 p.angular_velocity) < 0 ||
        dt_jbool(c, value, path, "fixed_rotation", DT_OPTIONAL,
                 &p.fixed_rotation) < 0 ||
        check_radius_mass(l, value, path, p.material, p.radius) < 0)
        return -1;
    const double *w = p.angular_velocity;
    if (p.fixed_rotation && (w[0] != 0 || w[1] != 0 || w[2] != 0)) {
        char child[DT_JPATH_MAX];
        dt_jpath_key(child, path, "angular_velocity");
        return dt_jexpected(c, child, "[0, 0, 0] for a particle with fixed_rotation",
                            json_object_get(value, "angular_velocity"));
    }
    *out = p;
    return 0;
}

/* "region" is required unless a draw-down gives its upper compartment. */
static int read_region(dt_load *l, const json_t *generate, const char *path)
{
    const dt_jctx *c = &l->c;
    const dt_drawdown_def *d = &l->scene->drawdown;
    dt_loose_spec *spec = &l->loose;
    char child[DT_JPATH_MAX];
    const json_t *region;
    const char *what = d->present
        ? "{\"min\": [x, y, z], \"max\": [x, y, z]}"
        : "{\"min\": [x, y, z], \"max\": [x, y, z]} (only a scene with a "
          "drawdown may leave it out)";
    int present = dt_jmember(c, generate, path, "region",
                             d->present ? DT_OPTIONAL : DT_REQUIRED, what, &region,
                             child);
    if (present < 0) return -1;
    if (present == 0) {
        const double lo[3] = {0, 0, d->floor_z}, hi[3] = {d->width, d->depth, d->height};
        memcpy(spec->min, lo, sizeof lo);
        memcpy(spec->max, hi, sizeof hi);
        return 0;
    }
    if (dt_jv_type(c, region, child, JSON_OBJECT, what) < 0 ||
        dt_jcheck_keys(c, region, child, region_keys) < 0 ||
        dt_jvec3(c, region, child, "min", DT_REQUIRED, spec->min) < 0 ||
        dt_jvec3(c, region, child, "max", DT_REQUIRED, spec->max) < 0)
        return -1;
    return 0;
}

static int read_generate(dt_load *l, const json_t *section, const char *path)
{
    const dt_jctx *c = &l->c;
    dt_loose_spec *spec = &l->loose;
    char child[DT_JPATH_MAX];
    const json_t *generate;
    long long count = 0;
    if (dt_jcheck_keys(c, section, path, generate_section_keys) < 0 ||
        dt_jmember(c, section, path, "generate", DT_REQUIRED, "an object", &generate,
                   child) < 0 ||
        dt_jv_type(c, generate, child, JSON_OBJECT, "an object") < 0 ||
        dt_jcheck_keys(c, generate, child, generate_keys) < 0 ||
        dt_jint(c, generate, child, "count", DT_REQUIRED, 1, 100000000, &count) < 0 ||
        particle_material(l, generate, child, &spec->material) < 0 ||
        dt_jnumber(c, generate, child, "radius", DT_REQUIRED, dt_range_above(0),
                   &spec->radius) < 0 ||
        check_radius_mass(l, generate, child, spec->material, spec->radius) < 0 ||
        read_region(l, generate, child) < 0 ||
        dt_jbool(c, generate, child, "fixed_rotation", DT_OPTIONAL,
                 &spec->fixed_rotation) < 0)
        return -1;
    spec->count = (int)count;
    spec->seed = l->scene->seed;
    l->source = DT_PARTICLES_GENERATE;
    if (dt_loose_check(spec, c->err) < 0)
        return dt_error_prefix(c->err, "%s: %s: ", c->file, child);
    return 0;
}

static int read_file_section(dt_load *l, const json_t *section, const char *path)
{
    const dt_jctx *c = &l->c;
    if (dt_jcheck_keys(c, section, path, file_keys) < 0 ||
        dt_jstring(c, section, path, "file", DT_REQUIRED, l->file, sizeof l->file) < 0 ||
        particle_material(l, section, path, &l->file_material) < 0 ||
        dt_jbool(c, section, path, "fixed_rotation", DT_OPTIONAL,
                 &l->file_fixed_rotation) < 0)
        return -1;
    /* Relative to the folder of the scene file, not the working directory. */
    snprintf(l->file_path, sizeof l->file_path, "%s%s",
             l->file[0] == '/' ? "" : l->base_dir, l->file);
    l->source = DT_PARTICLES_FILE;
    return 0;
}

int dt_load_particles(dt_load *l)
{
    const dt_jctx *c = &l->c;
    char path[DT_JPATH_MAX];
    const json_t *section;
    const char *what = "an array of particles, {\"generate\": {...}} or "
                       "{\"file\": \"positions.csv\", \"material\": ...}";
    if (dt_jmember(c, l->root, "", "particles", DT_REQUIRED, what, &section, path) < 0)
        return -1;
    if (json_is_object(section) && json_object_get(section, "generate"))
        return read_generate(l, section, path);
    if (json_is_object(section) && json_object_get(section, "file"))
        return read_file_section(l, section, path);
    if (!json_is_array(section) || json_array_size(section) == 0)
        return dt_jexpected(c, path, what, section);
    l->source = DT_PARTICLES_LIST;
    size_t n = json_array_size(section);
    if (n > INT_MAX) return dt_jfail(c, path, "too many particles");
    dt_particle_def *list = malloc(n * sizeof *list);
    if (!list) return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    int status = 0;
    for (size_t k = 0; k < n && status == 0; k++) {
        char child[DT_JPATH_MAX];
        dt_jpath_index(child, path, k);
        status = read_particle(l, json_array_get(section, k), child, &list[k]);
    }
    if (status == 0 && dt_scene_append_particles(l->scene, list, (int)n) < 0)
        status = dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    free(list);
    return status;
}

static int import_file(dt_load *l)
{
    dt_error *err = l->c.err;
    double *xyzr;
    int count;
    if (dt_positions_read(l->file_path, &xyzr, &count, err) < 0)
        return dt_error_prefix(err, "%s: particles.file: ", l->c.file);
    if (count == 0) {
        free(xyzr);
        return dt_fail(err, DT_ERR_INPUT, "%s: particles.file: expected at least "
                       "one particle in %s, got none", l->c.file, l->file_path);
    }
    int status = 0;
    dt_particle_def *list = calloc((size_t)count, sizeof *list);
    if (!list) status = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    for (int k = 0; k < count && list && status == 0; k++) {
        memcpy(list[k].position, &xyzr[4 * k], sizeof list[k].position);
        list[k].radius = xyzr[4 * k + 3];
        list[k].material = l->file_material;
        list[k].fixed_rotation = l->file_fixed_rotation;
        char got[sizeof l->file + 96];
        snprintf(got, sizeof got, "%g for particle %d of %s", list[k].radius, k, l->file);
        status = check_mass(l, "particles.file", l->file_material, list[k].radius, got);
    }
    if (list && status == 0 && dt_scene_append_particles(l->scene, list, count) < 0)
        status = dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    free(list);
    free(xyzr);
    return status;
}

int dt_make_particles(dt_load *l)
{
    dt_scene *scene = l->scene;
    if (l->source == DT_PARTICLES_GENERATE) {
        if (dt_generate_loose(&l->loose, scene, l->c.err) < 0)
            return dt_error_prefix(l->c.err, "%s: particles.generate: ", l->c.file);
    } else if (l->source == DT_PARTICLES_FILE) {
        if (import_file(l) < 0) return -1;
    }
    if (!l->has_skin) {
        double smallest = scene->particles[0].radius;
        for (int k = 1; k < scene->particle_count; k++)
            if (scene->particles[k].radius < smallest) smallest = scene->particles[k].radius;
        scene->skin = 0.1 * smallest;
    }
    return 0;
}
