/*
** The canonical gather: each particle's total force and torque, summed in an
** order fixed by the data.
**
** For particle k the sum is: gravity m g first, then its particle contacts
** by increasing partner id (the pairs where k is j, whose partners i < k,
** then the pairs where k is i, partners j > k), then its wall contacts by
** increasing wall index. Every particle is summed by one worker from slots
** that no one writes during the gather, so the bits do not depend on the
** number of workers.
*/
#include "engine/gather.h"

void dt_gather_range(dt_world *world, int begin, int end)
{
    dt_particles *p = &world->particles;
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    const double *g = world->gravity;
    for (int k = begin; k < end; k++) {
        double m = p->mass[k];
        double f[3] = {m * g[0], m * g[1], m * g[2]}, t[3] = {0, 0, 0};
        for (int r = world->pp_rev_start[k]; r < world->pp_rev_start[k + 1]; r++) {
            int s = world->pp_rev_pair[r];
            if (!pp->touching[s]) continue;
            for (int c = 0; c < 3; c++) {
                f[c] -= pp->force[3 * s + c];
                t[c] += pp->torque_j[3 * s + c];
            }
        }
        for (int s = pp->start[k]; s < pp->start[k + 1]; s++) {
            if (!pp->touching[s]) continue;
            for (int c = 0; c < 3; c++) {
                f[c] += pp->force[3 * s + c];
                t[c] += pp->torque_i[3 * s + c];
            }
        }
        for (int s = pw->start[k]; s < pw->start[k + 1]; s++) {
            if (!pw->touching[s]) continue;
            for (int c = 0; c < 3; c++) {
                f[c] += pw->force[3 * s + c];
                t[c] += pw->torque_i[3 * s + c];
            }
        }
        p->fx[k] = f[0]; p->fy[k] = f[1]; p->fz[k] = f[2];
        p->tx[k] = t[0]; p->ty[k] = t[1]; p->tz[k] = t[2];
    }
}

void dt_gravity_only_range(dt_world *world, int begin, int end)
{
    dt_particles *p = &world->particles;
    const double *g = world->gravity;
    for (int k = begin; k < end; k++) {
        double m = p->mass[k];
        p->fx[k] = m * g[0]; p->fy[k] = m * g[1]; p->fz[k] = m * g[2];
        p->tx[k] = 0; p->ty[k] = 0; p->tz[k] = 0;
    }
}
