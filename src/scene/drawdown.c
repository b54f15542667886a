/*
** The draw-down test geometry (docs/scenes.md, "The draw-down"): the "drawdown" section of
** a scene and its expansion into walls.
**
** Coordinates: x across the width (0 .. W), y through the depth (0 .. D),
** z up (0 .. H). The outer box is five planes with normals into the box (the
** top is open); the divider at z = floor_z is two rectangles, the left one
** over x in [0, W/2], the right one over [W/2, W], which move apart (left in
** -x, right in +x) by opening/2 each over open_duration from t_open. With
** scale S the width and the opening are stretched by S, nothing else.
** Every value has the reference geometry's value as its default, so
** "drawdown": {} is the test as specified.
*/
#include <stdio.h>
#include <string.h>

#include "scene/scene_internal.h"
#include "scene/scene_load.h"

static const char *const drawdown_keys[] = {
    "scale", "width", "depth", "height", "floor_z", "opening", "t_open",
    "open_duration", "wall_material", NULL};

/* The names the generated walls get, in the order they are appended. */
enum { BOX_LEFT, BOX_RIGHT, BOX_FRONT, BOX_BACK, BOX_FLOOR, SLIDE_LEFT,
       SLIDE_RIGHT, DRAWDOWN_WALLS };
static const char *const drawdown_wall_names[DRAWDOWN_WALLS] = {
    "box_left", "box_right", "box_front", "box_back", "box_floor",
    "slide_left", "slide_right"};

static void plane(dt_wall_def *w, double px, double py, double pz, double nx,
                  double ny, double nz)
{
    w->kind = DT_WALL_PLANE;
    w->point[0] = px, w->point[1] = py, w->point[2] = pz;
    w->normal[0] = nx, w->normal[1] = ny, w->normal[2] = nz;
}

static void slide(dt_wall_def *w, const dt_drawdown_def *d, double center_x,
                  double direction)
{
    w->kind = DT_WALL_RECTANGLE;
    w->point[0] = center_x, w->point[1] = d->depth / 2, w->point[2] = d->floor_z;
    w->normal[2] = 1;
    w->axis_u[0] = 1;
    w->half_u = d->width / 4;
    w->half_v = d->depth / 2;
    w->motion_count = 1;
    w->motion[0].t_start = d->t_open;
    w->motion[0].t_end = d->t_open + d->open_duration;
    w->motion[0].velocity[0] = direction * (d->opening / 2) / d->open_duration;
}

int dt_drawdown_expand(dt_scene *scene, int material, dt_error *err)
{
    const dt_drawdown_def *d = &scene->drawdown;
    dt_wall_def walls[DRAWDOWN_WALLS];
    memset(walls, 0, sizeof walls);
    plane(&walls[BOX_LEFT], 0, 0, 0, 1, 0, 0);
    plane(&walls[BOX_RIGHT], d->width, 0, 0, -1, 0, 0);
    plane(&walls[BOX_FRONT], 0, 0, 0, 0, 1, 0);
    plane(&walls[BOX_BACK], 0, d->depth, 0, 0, -1, 0);
    plane(&walls[BOX_FLOOR], 0, 0, 0, 0, 0, 1);
    slide(&walls[SLIDE_LEFT], d, d->width / 4, -1);
    slide(&walls[SLIDE_RIGHT], d, 3 * d->width / 4, +1);
    for (int k = 0; k < DRAWDOWN_WALLS; k++) {
        snprintf(walls[k].name, sizeof walls[k].name, "%s", drawdown_wall_names[k]);
        walls[k].material = material;
        for (int w = 0; w < scene->wall_count; w++)
            if (strcmp(scene->walls[w].name, walls[k].name) == 0)
                return dt_fail(err, DT_ERR_INPUT,
                               "the wall name \"%s\" is taken by walls[%d]; "
                               "expected the draw-down walls' names to be free",
                               walls[k].name, w);
    }
    for (int k = 0; k < DRAWDOWN_WALLS; k++)
        if (dt_scene_add_wall(scene, &walls[k]) < 0)
            return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    return 0;
}

int dt_load_drawdown(dt_load *l)
{
    const dt_jctx *c = &l->c;
    dt_drawdown_def *d = &l->scene->drawdown;
    char path[DT_JPATH_MAX], child[DT_JPATH_MAX];
    const json_t *section, *material_name;
    if (dt_jmember(c, l->root, "", "drawdown", DT_OPTIONAL, "", &section, path) <= 0)
        return 0;
    /* The reference geometry (docs/scenes.md, "The draw-down"). */
    *d = (dt_drawdown_def){.present = true, .scale = 1, .width = 0.5, .depth = 0.2,
                           .height = 1.0, .floor_z = 0.5, .opening = 0.1,
                           .t_open = 2.0, .open_duration = 0.5};
    if (dt_jv_type(c, section, path, JSON_OBJECT, "an object") < 0 ||
        dt_jcheck_keys(c, section, path, drawdown_keys) < 0 ||
        dt_jnumber(c, section, path, "scale", DT_OPTIONAL, dt_range_above(0),
                   &d->scale) < 0 ||
        dt_jnumber(c, section, path, "width", DT_OPTIONAL, dt_range_above(0),
                   &d->width) < 0 ||
        dt_jnumber(c, section, path, "depth", DT_OPTIONAL, dt_range_above(0),
                   &d->depth) < 0 ||
        dt_jnumber(c, section, path, "height", DT_OPTIONAL, dt_range_above(0),
                   &d->height) < 0 ||
        dt_jnumber(c, section, path, "floor_z", DT_OPTIONAL,
                   (dt_range){0, d->height, true, true}, &d->floor_z) < 0 ||
        dt_jnumber(c, section, path, "opening", DT_OPTIONAL,
                   (dt_range){0, d->width, true, false}, &d->opening) < 0 ||
        dt_jnumber(c, section, path, "t_open", DT_OPTIONAL, dt_range_at_least(0),
                   &d->t_open) < 0 ||
        dt_jnumber(c, section, path, "open_duration", DT_OPTIONAL,
                   dt_range_above(0), &d->open_duration) < 0)
        return -1;
    int material = -1;
    if (dt_jmember(c, section, path, "wall_material", DT_OPTIONAL, "",
                   &material_name, child) > 0 &&
        dt_material_ref(l, material_name, child, &material) < 0)
        return -1;
    /* Stored as the box is: width and opening already scaled. */
    d->width *= d->scale;
    d->opening *= d->scale;
    d->settle_time = d->t_open;
    if (dt_drawdown_expand(l->scene, material, c->err) < 0)
        return dt_error_prefix(c->err, "%s: %s: ", c->file, path);
    return 0;
}
