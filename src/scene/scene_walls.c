/*
** Walls: planes and rectangles, their materials and motion schedules.
**
** Normals and in-plane axes are normalised here, once, so the engine can rely
** on unit vectors; an axis_u that is perpendicular to the normal only up to
** the digits the user typed is made exactly perpendicular (to rounding).
*/
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scene/scene_internal.h"
#include "scene/scene_load.h"

/* |cos| of the angle between axis_u and the normal that still counts as
** perpendicular: about 6 typed digits. */
#define PERPENDICULAR_TOLERANCE 1e-6

static const char *const wall_kind_names[] = {
    [DT_WALL_PLANE] = "plane",
    [DT_WALL_RECTANGLE] = "rectangle",
};

static const char *const plane_keys[] = {
    "name", "type", "point", "normal", "material", "motion", NULL};
static const char *const rectangle_keys[] = {
    "name", "type", "center", "normal", "axis_u", "half_u", "half_v",
    "material", "motion", NULL};
static const char *const motion_keys[] = {"from", "to", "velocity", NULL};

static double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* A unit vector from obj[key]; refuses the zero vector. */
static int read_direction(const dt_jctx *c, const json_t *obj, const char *path,
                          const char *key, double out[3])
{
    if (dt_jvec3(c, obj, path, key, DT_REQUIRED, out) < 0) return -1;
    double length = sqrt(dot(out, out));
    if (!(length > 0) || !isfinite(length)) {
        char child[DT_JPATH_MAX];
        dt_jpath_key(child, path, key);
        return dt_jexpected(c, child, "a non-zero vector of finite length",
                            json_object_get(obj, key));
    }
    for (int k = 0; k < 3; k++) out[k] /= length;
    return 0;
}

static int read_motion(const dt_jctx *c, const json_t *wall, const char *path,
                       dt_wall_def *def)
{
    char child[DT_JPATH_MAX], what[96];
    const json_t *motion;
    if (dt_jmember(c, wall, path, "motion", DT_OPTIONAL, "", &motion, child) <= 0)
        return 0;
    snprintf(what, sizeof what,
             "an array of at most %d {\"from\": t, \"to\": t, \"velocity\": [..]}",
             DT_MAX_MOTION_SEGMENTS);
    if (!json_is_array(motion) || json_array_size(motion) > DT_MAX_MOTION_SEGMENTS)
        return dt_jexpected(c, child, what, motion);
    double earliest = 0;
    for (size_t k = 0; k < json_array_size(motion); k++) {
        char segment_path[DT_JPATH_MAX];
        const json_t *segment = json_array_get(motion, k);
        dt_motion_segment *s = &def->motion[k];
        dt_jpath_index(segment_path, child, k);
        /* Segments in time order and not overlapping: the engine adds up
        ** their displacements. */
        if (dt_jv_type(c, segment, segment_path, JSON_OBJECT,
                       "an object {\"from\": t, \"to\": t, \"velocity\": [..]}") < 0 ||
            dt_jcheck_keys(c, segment, segment_path, motion_keys) < 0 ||
            dt_jnumber(c, segment, segment_path, "from", DT_REQUIRED,
                       dt_range_at_least(earliest), &s->t_start) < 0 ||
            dt_jnumber(c, segment, segment_path, "to", DT_REQUIRED,
                       dt_range_above(s->t_start), &s->t_end) < 0 ||
            dt_jvec3(c, segment, segment_path, "velocity", DT_REQUIRED,
                     s->velocity) < 0)
            return -1;
        earliest = s->t_end;
    }
    def->motion_count = (int)json_array_size(motion);
    return 0;
}

static int read_rectangle(const dt_jctx *c, const json_t *wall, const char *path,
                          dt_wall_def *def)
{
    if (dt_jvec3(c, wall, path, "center", DT_REQUIRED, def->point) < 0 ||
        read_direction(c, wall, path, "normal", def->normal) < 0 ||
        read_direction(c, wall, path, "axis_u", def->axis_u) < 0 ||
        dt_jnumber(c, wall, path, "half_u", DT_REQUIRED, dt_range_above(0),
                   &def->half_u) < 0 ||
        dt_jnumber(c, wall, path, "half_v", DT_REQUIRED, dt_range_above(0),
                   &def->half_v) < 0)
        return -1;
    double cosine = dot(def->axis_u, def->normal);
    if (fabs(cosine) > PERPENDICULAR_TOLERANCE) {
        char child[DT_JPATH_MAX];
        dt_jpath_key(child, path, "axis_u");
        return dt_jfail(c, child, "expected a vector perpendicular to normal, got "
                        "one at %.6g degrees to it", acos(cosine) * 180 / M_PI);
    }
    double *u = def->axis_u;
    for (int k = 0; k < 3; k++) u[k] -= cosine * def->normal[k];
    double length = sqrt(dot(u, u));
    for (int k = 0; k < 3; k++) u[k] /= length;
    return 0;
}

/* Wall names are how traces and messages refer to walls: unique. */
static int check_name(const dt_load *l, const dt_wall_def *def, const char *path)
{
    for (int w = 0; w < l->scene->wall_count; w++) {
        if (strcmp(l->scene->walls[w].name, def->name) != 0) continue;
        char child[DT_JPATH_MAX];
        dt_jpath_key(child, path, "name");
        return dt_jfail(&l->c, child, "the name \"%s\" is already taken by "
                        "walls[%d]; expected unique wall names", def->name, w);
    }
    return 0;
}

static int read_wall(dt_load *l, const json_t *wall, const char *path)
{
    const dt_jctx *c = &l->c;
    dt_wall_def def;
    memset(&def, 0, sizeof def);
    def.material = -1;
    int kind = 0;
    if (dt_jv_type(c, wall, path, JSON_OBJECT, "an object") < 0 ||
        dt_jchoice(c, wall, path, "type", DT_REQUIRED, "wall type", wall_kind_names,
                   2, &kind) < 0)
        return -1;
    def.kind = (dt_wall_kind)kind;
    bool plane = def.kind == DT_WALL_PLANE;
    if (dt_jcheck_keys(c, wall, path, plane ? plane_keys : rectangle_keys) < 0 ||
        dt_jstring(c, wall, path, "name", DT_REQUIRED, def.name, DT_NAME_MAX) < 0 ||
        check_name(l, &def, path) < 0)
        return -1;
    if (plane) {
        if (dt_jvec3(c, wall, path, "point", DT_REQUIRED, def.point) < 0 ||
            read_direction(c, wall, path, "normal", def.normal) < 0)
            return -1;
    } else if (read_rectangle(c, wall, path, &def) < 0) {
        return -1;
    }
    char child[DT_JPATH_MAX];
    const json_t *material;
    if (dt_jmember(c, wall, path, "material", DT_OPTIONAL, "", &material, child) > 0 &&
        dt_material_ref(l, material, child, &def.material) < 0)
        return -1;
    if (read_motion(c, wall, path, &def) < 0) return -1;
    if (dt_scene_add_wall(l->scene, &def) < 0)
        return dt_fail(c->err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_load_walls(dt_load *l)
{
    const dt_jctx *c = &l->c;
    char path[DT_JPATH_MAX];
    const json_t *walls;
    if (dt_jmember(c, l->root, "", "walls", DT_OPTIONAL, "", &walls, path) <= 0)
        return 0;
    if (!json_is_array(walls))
        return dt_jexpected(c, path, "an array of walls", walls);
    for (size_t k = 0; k < json_array_size(walls); k++) {
        char child[DT_JPATH_MAX];
        dt_jpath_index(child, path, k);
        if (read_wall(l, json_array_get(walls, k), child) < 0) return -1;
    }
    return 0;
}
