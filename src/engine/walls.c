/*
** Walls: prescribed kinematics and the nearest point to a sphere centre.
**
** A rectangle is a finite, two-sided plate: the nearest point is the centre
** projected into its plane and clamped to its extent, so a sphere touches
** its face, its edges or its corners with the normal that geometry gives.
** A plane is one-sided: the solid is behind the normal, so a sphere that
** went deeper than its radius is still pushed back out rather than lost.
*/
#include "state/state.h"
#include "engine/world_impl.h"

#include <math.h>

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* The displacement is summed segment by segment from the schedule, so the
** position at time t does not depend on how many steps led there. */
void dt_wall_kinematics(const dt_wall_def *def, double t, double point[3],
                        double velocity[3])
{
    double shift[3] = {0, 0, 0};
    velocity[0] = velocity[1] = velocity[2] = 0;
    for (int s = 0; s < def->motion_count; s++) {
        const dt_motion_segment *seg = &def->motion[s];
        if (t <= seg->t_start) continue;
        double end = t < seg->t_end ? t : seg->t_end;
        double moved = end - seg->t_start;
        for (int c = 0; c < 3; c++) shift[c] += seg->velocity[c] * moved;
        if (t < seg->t_end)
            for (int c = 0; c < 3; c++) velocity[c] = seg->velocity[c];
    }
    for (int c = 0; c < 3; c++) point[c] = def->point[c] + shift[c];
}

double dt_wall_nearest_point(const dt_wall *wall, const double x[3],
                             double nearest[3])
{
    double rel[3] = {x[0] - wall->point[0], x[1] - wall->point[1], x[2] - wall->point[2]};
    double h = dot3(rel, wall->normal);
    if (wall->kind == DT_WALL_PLANE) {
        for (int c = 0; c < 3; c++) nearest[c] = x[c] - h * wall->normal[c];
        return h;
    }
    double u = dot3(rel, wall->axis_u);
    double v = dot3(rel, wall->axis_v);
    u = u > wall->half_u ? wall->half_u : (u < -wall->half_u ? -wall->half_u : u);
    v = v > wall->half_v ? wall->half_v : (v < -wall->half_v ? -wall->half_v : v);
    double d2 = 0;
    for (int c = 0; c < 3; c++) {
        nearest[c] = wall->point[c] + u * wall->axis_u[c] + v * wall->axis_v[c];
        double d = x[c] - nearest[c];
        d2 += d * d;
    }
    return sqrt(d2);
}

void dt_walls_update(dt_world *world, double t)
{
    for (int w = 0; w < world->wall_count; w++) {
        dt_wall *wall = &world->walls[w];
        dt_wall_kinematics(&wall->def, t, wall->point, wall->velocity);
    }
}

void dt_gravity_at(const dt_world *world, double t, double g[3])
{
    g[0] = g[1] = g[2] = 0;
    for (int s = 0; s < world->gravity_count; s++) {
        if (t < world->gravity_schedule[s].t_start) break;
        for (int c = 0; c < 3; c++) g[c] = world->gravity_schedule[s].g[c];
    }
}
