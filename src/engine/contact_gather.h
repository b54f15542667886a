/*
** Gathering one live contact into a lane of a contact batch
** (engine/contact_batch.h): the test whether a listed pair touches, a
** particle pair's raw inputs, a wall contact's finished geometry, and the
** history the law starts from.
**
** Two passes gather contacts, and they must see the same inputs: the force
** kernels (forces.c), which evaluate every contact once per step and sum
** the results, and the per-contact evaluation of the export
** (contact_forces.c), which keeps each contact's force instead. Both take
** these functions, so a contact's lane is the same bits in either, and
** the same law over it gives the same force. Nothing here writes the
** contact lists: clearing a contact that stopped touching is the kernels'
** business.
*/
#ifndef DT_ENGINE_CONTACT_GATHER_H
#define DT_ENGINE_CONTACT_GATHER_H

#include <stdbool.h>
#include <stdint.h>

#include "engine/contact_batch.h"
#include "engine/world_impl.h"
#include "models/vec3.h"

/* Lane `l` takes contact k's history. */
__attribute__((always_inline)) static inline void dt_gather_history(dt_contact_batch *b, int l,
                                                                    const dt_contact_list *list, int k,
                                                                    const bool rolling)
{
    const double *s = &list->spring[3 * k];
    b->sx[l] = s[0]; b->sy[l] = s[1]; b->sz[l] = s[2];
    if (rolling) {
        const double *m = &list->rolling[3 * k];
        b->rx[l] = m[0]; b->ry[l] = m[1]; b->rz[l] = m[2];
    }
}

/* What every pair of row i reads of particle i, loaded once per row (the
** compiler cannot keep it in registers itself: the batch's stores might,
** as far as it knows, overwrite the particle arrays). A packed copy of all
** particles for the partners' loads too was measured 4 % slower: the
** settled bed's partners are already near in memory, and the copy costs a
** pass per step. */
typedef struct dt_row_particle {
    double x[3], v[3], w[3];
    double radius, mass;
    int32_t material, pad;
} dt_row_particle;

__attribute__((always_inline)) static inline dt_row_particle dt_load_row_particle(const dt_world *world, int i)
{
    const dt_particles *p = &world->particles;
    dt_row_particle r = {{p->px[i], p->py[i], p->pz[i]}, {p->vx[i], p->vy[i], p->vz[i]},
                         {p->wx[i], p->wy[i], p->wz[i]}, p->radius[i], p->mass[i], p->material[i], 0};
    return r;
}

/* Whether the partner j of row `a` touches it. Written so that a NaN
** distance counts as apart: a non-finite particle must not spread into its
** partners before the check names it. */
__attribute__((always_inline)) static inline bool dt_touches(const double *px, const double *py, const double *pz,
                                                             const double *radius, const dt_row_particle *a, int j)
{
    double d[3] = {px[j] - a->x[0], py[j] - a->x[1], pz[j] - a->x[2]};
    double sum = a->radius + radius[j];
    return dt_dot3(d, d) < sum * sum;
}

/* Touching particle pair k of row `a` into the next lane of the pairs'
** batch, which has room; dt_batch_pair_geometry finishes its geometry. */
__attribute__((always_inline)) static inline void dt_gather_pair(const dt_world *world, const dt_row_particle *a,
                                                                 int k, const bool rolling, dt_contact_batch *b)
{
    const dt_contact_list *pp = &world->pp;
    const dt_particles *p = &world->particles;
    int j = pp->j[k];
    int l = b->count++;
    b->contact[l] = k;
    b->params[l] = a->material * world->material_count + p->material[j];
    b->nx[l] = p->px[j] - a->x[0]; b->ny[l] = p->py[j] - a->x[1]; b->nz[l] = p->pz[j] - a->x[2];
    b->ri[l] = a->radius; b->rj[l] = p->radius[j];
    b->mi[l] = a->mass; b->mj[l] = p->mass[j];
    b->vx[l] = a->v[0] - p->vx[j]; b->vy[l] = a->v[1] - p->vy[j]; b->vz[l] = a->v[2] - p->vz[j];
    b->wx[l] = a->w[0]; b->wy[l] = a->w[1]; b->wz[l] = a->w[2];
    b->wjx[l] = p->wx[j]; b->wjy[l] = p->wy[j]; b->wjz[l] = p->wz[j];
    dt_gather_history(b, l, pp, k, rolling);
}

/* Wall contact k of row `a`: when it touches, its geometry into the next
** lane of the walls' batch (which has room), and true; else false. Wall
** contacts are few (4 % of the listed contacts on the bench bed), so this
** one branches. */
__attribute__((always_inline)) static inline bool dt_gather_wall(const dt_world *world, const dt_row_particle *a,
                                                                 int k, const bool rolling, dt_contact_batch *b)
{
    const dt_contact_list *pw = &world->pw;
    const dt_wall *wall = &world->walls[pw->j[k]];
    const double *x = a->x;
    double nearest[3];
    double distance = dt_wall_nearest_point(wall, x, nearest);
    double ri = a->radius;
    if (!(distance < ri)) return false;
    double n[3];
    if (wall->kind == DT_WALL_PLANE || distance == 0.0) {
        for (int c = 0; c < 3; c++) n[c] = -wall->normal[c];
    } else {
        double inv = 1.0 / distance;
        for (int c = 0; c < 3; c++) n[c] = (nearest[c] - x[c]) * inv;
    }
    double overlap = ri - distance, arm = ri - 0.5 * overlap;
    const double *wi = a->w;
    double wi_n[3];
    dt_cross3(wi, n, wi_n);
    int wall_material = wall->material >= 0 ? wall->material : a->material;
    int l = b->count++;
    b->contact[l] = k;
    b->params[l] = a->material * world->material_count + wall_material;
    b->nx[l] = n[0]; b->ny[l] = n[1]; b->nz[l] = n[2];
    b->overlap[l] = overlap;
    b->r_eff[l] = ri;
    b->m_eff[l] = a->mass;
    b->arm_i[l] = arm;
    b->arm_j[l] = 0.0;
    b->vx[l] = a->v[0] + arm * wi_n[0] - wall->velocity[0];
    b->vy[l] = a->v[1] + arm * wi_n[1] - wall->velocity[1];
    b->vz[l] = a->v[2] + arm * wi_n[2] - wall->velocity[2];
    /* The bending rate the rolling law reads. LIGGGHTS' surface model hands
    ** its rolling model the wall contact's rate scaled to the contact point,
    ** w (R - delta/2) / (R - delta), in that order of operations; a pair's
    ** is w_i - w_j unscaled there too (docs/conventions.md). */
    if (world->rules.scaled_wall_rolling) {
        double inv_distance = 1.0 / (ri - overlap);
        b->wx[l] = arm * wi[0] * inv_distance; b->wy[l] = arm * wi[1] * inv_distance;
        b->wz[l] = arm * wi[2] * inv_distance;
    } else {
        b->wx[l] = wi[0]; b->wy[l] = wi[1]; b->wz[l] = wi[2];
    }
    dt_gather_history(b, l, pw, k, rolling);
    return true;
}

#endif
