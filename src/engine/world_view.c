/*
** The world's read-only view (include/demtrace/world.h, "reading the
** state"): what outputs, measurements and exports may read of the state,
** so that they never see the world's layout.
*/
#include "engine/world_impl.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The view has no error to return: a read of a state that stayed on an MPI
** run's ranks (world_impl.h, state_elsewhere) is a bug in the needs the
** run loop declared, and stops the process rather than measure a stale
** state. */
static void require_state(const dt_world *world, const char *reader)
{
    dt_error err;
    if (dt_world_require_state(world, reader, &err) == 0) return;
    fprintf(stderr, "demtrace: internal error: %s\n", err.message);
    abort();
}

dt_particles_view dt_world_particles(const dt_world *world)
{
    require_state(world, "a reader of the particles");
    const dt_particles *p = &world->particles;
    return (dt_particles_view){
        .count = p->count,
        .px = p->px, .py = p->py, .pz = p->pz,
        .vx = p->vx, .vy = p->vy, .vz = p->vz,
        .wx = p->wx, .wy = p->wy, .wz = p->wz,
        .fx = p->fx, .fy = p->fy, .fz = p->fz,
        .tx = p->tx, .ty = p->ty, .tz = p->tz,
        .radius = p->radius, .mass = p->mass, .material = p->material,
    };
}

int dt_world_wall_count(const dt_world *world)
{
    return world->wall_count;
}

dt_wall_view dt_world_wall(const dt_world *world, int wall)
{
    const dt_wall *w = &world->walls[wall];
    dt_wall_view v = {.kind = w->kind, .half_u = w->half_u, .half_v = w->half_v};
    memcpy(v.point, w->point, sizeof v.point);
    memcpy(v.normal, w->normal, sizeof v.normal);
    memcpy(v.axis_u, w->axis_u, sizeof v.axis_u);
    memcpy(v.axis_v, w->axis_v, sizeof v.axis_v);
    memcpy(v.velocity, w->velocity, sizeof v.velocity);
    return v;
}

void dt_world_contact_counts(const dt_world *world, int *counts)
{
    require_state(world, "a reader of the contacts");
    memset(counts, 0, sizeof(int) * (size_t)world->particles.count);
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    for (int k = 0; k < pp->count; k++)
        if (pp->touching[k]) counts[pp->i[k]]++, counts[pp->j[k]]++;
    for (int k = 0; k < pw->count; k++)
        if (pw->touching[k]) counts[pw->i[k]]++;
}

double dt_world_time_step(const dt_world *world)
{
    return world->dt;
}
