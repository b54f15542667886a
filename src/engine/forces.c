/*
** Contact forces: every listed pair's force into its own slot.
**
** Workers own contiguous ranges of the particle-particle list (by pair
** index) and of the particles (for their wall contacts); a slot is written
** by exactly one worker, so the slots, and everything gathered from them,
** are the same bits for any number of workers. In the non-deterministic
** mode the kernels also add their forces straight into the particles'
** accumulators with atomics, in whatever order the schedule produces.
**
** With one worker the kernels add straight into the particles too, without
** atomics and without the gather: pairs come sorted by (i, j), so particle
** k receives m g, then its pairs (i, k) by increasing i, then its pairs
** (k, j) by increasing j, then its walls - the canonical gather's order,
** and x + (-y) is exactly x - y. The bits are those of any thread count.
**
** One kernel per (eepa, rolling) combination is instantiated from the
** inline contact law with constant flags and chosen once per world.
*/
#include "engine/atomic_add.h"
#include "engine/pool.h"
#include "engine/world_impl.h"
#include "models/contact_law.h"

#include <math.h>
#include <stddef.h>

typedef struct force_counts {
    uint64_t slides, clamps;
} force_counts;

/* Accumulation straight into the particle: atomic when several workers
** may add to the same particle, plain with one. */
static inline void add_to_particle(dt_particles *p, int k, const double f[3], const double t[3], bool atomic)
{
    if (atomic) {
        dt_atomic_add(&p->fx[k], f[0]);
        dt_atomic_add(&p->fy[k], f[1]);
        dt_atomic_add(&p->fz[k], f[2]);
        dt_atomic_add(&p->tx[k], t[0]);
        dt_atomic_add(&p->ty[k], t[1]);
        dt_atomic_add(&p->tz[k], t[2]);
        return;
    }
    p->fx[k] += f[0]; p->fy[k] += f[1]; p->fz[k] += f[2];
    p->tx[k] += t[0]; p->ty[k] += t[1]; p->tz[k] += t[2];
}

/* The contact law for live contact k of `list`, its results into the
** contact's slots: the force on i, the torques on i (and on j when the
** list has them: arm_j is then j's lever arm), the scalars the probes read. */
__attribute__((always_inline)) static inline void evaluate_contact(
    dt_world *world, dt_contact_list *list, int k, const dt_pair_params *params,
    const dt_contact_geometry *g, dt_contact_memory mem, double arm_i, double arm_j,
    const bool eepa, const bool rolling, force_counts *counts)
{
    dt_contact_result r;
    dt_contact_law(params, &world->rules, g, mem, world->dt, eepa, rolling, &r);
    counts->slides += (uint64_t)r.slides;
    counts->clamps += (uint64_t)r.clamped;
    double n_ft[3];
    dt_cross3(g->n, r.f_t, n_ft);
    double *f = &list->force[3 * k], *ti = &list->torque_i[3 * k];
    for (int c = 0; c < 3; c++) {
        f[c] = -r.fn_total * g->n[c] + r.f_t[c];
        ti[c] = arm_i * n_ft[c] + r.moment[c];
    }
    if (list->torque_j) {
        double *tj = &list->torque_j[3 * k];
        for (int c = 0; c < 3; c++) tj[c] = arm_j * n_ft[c] - r.moment[c];
    }
    list->touching[k] = 1;
    list->overlap[k] = g->overlap;
    list->fn_elastic[k] = r.fn_elastic;
    list->fn_total[k] = r.fn_total;
}

static inline void particle_pairs(dt_world *world, int begin, int end,
                                  const bool eepa, const bool rolling,
                                  force_counts *counts)
{
    dt_particles *p = &world->particles;
    dt_contact_list *pp = &world->pp;
    const bool direct = world->accumulate_directly, atomic = world->options.nondeterministic;
    const int materials = world->material_count;
    for (int k = begin; k < end; k++) {
        int i = pp->i[k], j = pp->j[k];
        double d[3] = {p->px[j] - p->px[i], p->py[j] - p->py[i], p->pz[j] - p->pz[i]};
        double ri = p->radius[i], rj = p->radius[j], sum = ri + rj;
        double d2 = dt_dot3(d, d);
        if (d2 >= sum * sum) {
            if (pp->touching[k]) dt_contact_clear(pp, k);
            continue;
        }
        double dist = sqrt(d2), inv_dist = 1.0 / dist;
        dt_contact_geometry g;
        for (int c = 0; c < 3; c++) g.n[c] = d[c] * inv_dist;
        g.overlap = sum - dist;
        g.r_eff = ri * rj / sum;
        double mi = p->mass[i], mj = p->mass[j];
        g.m_eff = mi * mj / (mi + mj);
        double arm_i = ri - 0.5 * g.overlap, arm_j = rj - 0.5 * g.overlap;
        double wi[3] = {p->wx[i], p->wy[i], p->wz[i]}, wj[3] = {p->wx[j], p->wy[j], p->wz[j]};
        double wi_n[3], wj_n[3];
        dt_cross3(wi, g.n, wi_n);
        dt_cross3(wj, g.n, wj_n);
        g.v_rel[0] = (p->vx[i] - p->vx[j]) + arm_i * wi_n[0] + arm_j * wj_n[0];
        g.v_rel[1] = (p->vy[i] - p->vy[j]) + arm_i * wi_n[1] + arm_j * wj_n[1];
        g.v_rel[2] = (p->vz[i] - p->vz[j]) + arm_i * wi_n[2] + arm_j * wj_n[2];
        for (int c = 0; c < 3; c++) g.w_rel[c] = wi[c] - wj[c];

        const dt_pair_params *params = &world->params[p->material[i] * materials + p->material[j]];
        dt_contact_memory mem = {&pp->spring[3 * k], rolling ? &pp->rolling[3 * k] : NULL,
                                 eepa ? &pp->eepa[k] : NULL};
        evaluate_contact(world, pp, k, params, &g, mem, arm_i, arm_j, eepa, rolling, counts);
        const double *f = &pp->force[3 * k];
        if (direct) {
            double minus_f[3] = {-f[0], -f[1], -f[2]};
            add_to_particle(p, i, f, &pp->torque_i[3 * k], atomic);
            add_to_particle(p, j, minus_f, &pp->torque_j[3 * k], atomic);
        }
    }
}

static inline void wall_contacts(dt_world *world, int begin, int end,
                                 const bool eepa, const bool rolling,
                                 force_counts *counts)
{
    dt_particles *p = &world->particles;
    dt_contact_list *pw = &world->pw;
    const bool direct = world->accumulate_directly, atomic = world->options.nondeterministic;
    const int materials = world->material_count;
    for (int i = begin; i < end; i++) {
        for (int k = pw->start[i]; k < pw->start[i + 1]; k++) {
            const dt_wall *wall = &world->walls[pw->j[k]];
            double x[3] = {p->px[i], p->py[i], p->pz[i]}, nearest[3];
            double distance = dt_wall_nearest_point(wall, x, nearest);
            double ri = p->radius[i];
            if (distance >= ri) {
                if (pw->touching[k]) dt_contact_clear(pw, k);
                continue;
            }
            dt_contact_geometry g;
            if (wall->kind == DT_WALL_PLANE || distance == 0.0) {
                for (int c = 0; c < 3; c++) g.n[c] = -wall->normal[c];
            } else {
                double inv = 1.0 / distance;
                for (int c = 0; c < 3; c++) g.n[c] = (nearest[c] - x[c]) * inv;
            }
            g.overlap = ri - distance;
            g.r_eff = ri;
            g.m_eff = p->mass[i];
            double arm = ri - 0.5 * g.overlap;
            double wi[3] = {p->wx[i], p->wy[i], p->wz[i]}, wi_n[3];
            dt_cross3(wi, g.n, wi_n);
            g.v_rel[0] = p->vx[i] + arm * wi_n[0] - wall->velocity[0];
            g.v_rel[1] = p->vy[i] + arm * wi_n[1] - wall->velocity[1];
            g.v_rel[2] = p->vz[i] + arm * wi_n[2] - wall->velocity[2];
            for (int c = 0; c < 3; c++) g.w_rel[c] = wi[c];

            int wall_material = wall->material >= 0 ? wall->material : p->material[i];
            const dt_pair_params *params = &world->params[p->material[i] * materials + wall_material];
            dt_contact_memory mem = {&pw->spring[3 * k], rolling ? &pw->rolling[3 * k] : NULL,
                                     eepa ? &pw->eepa[k] : NULL};
            evaluate_contact(world, pw, k, params, &g, mem, arm, 0.0, eepa, rolling, counts);
            if (direct) add_to_particle(p, i, &pw->force[3 * k], &pw->torque_i[3 * k], atomic);
        }
    }
}

typedef void (*force_kernel)(dt_world *world, int worker, int workers, force_counts *counts);

#define DT_FORCE_KERNEL(name, eepa, rolling)                                        \
    static void name(dt_world *world, int worker, int workers, force_counts *counts) \
    {                                                                              \
        int begin, end;                                                            \
        dt_pool_range(world->pp.count, worker, workers, &begin, &end);             \
        particle_pairs(world, begin, end, eepa, rolling, counts);                  \
        dt_pool_range(world->particles.count, worker, workers, &begin, &end);      \
        wall_contacts(world, begin, end, eepa, rolling, counts);                   \
    }
DT_FORCE_KERNEL(kernel_hertz, false, false)
DT_FORCE_KERNEL(kernel_hertz_rolling, false, true)
DT_FORCE_KERNEL(kernel_eepa, true, false)
DT_FORCE_KERNEL(kernel_eepa_rolling, true, true)

/* Indexed by [has_eepa][has_rolling]. */
static const force_kernel kernels[2][2] = {
    {kernel_hertz, kernel_hertz_rolling},
    {kernel_eepa, kernel_eepa_rolling},
};

typedef struct force_task {
    dt_world *world;
    force_kernel kernel;
} force_task;

static void run_forces(void *context, int worker, int workers)
{
    force_task *task = context;
    force_counts counts = {0, 0};
    task->kernel(task->world, worker, workers, &counts);
    task->world->worker[worker].slides += counts.slides;
    task->world->worker[worker].clamps += counts.clamps;
}

void dt_forces_evaluate(dt_world *world)
{
    force_task task = {world, kernels[world->has_eepa][world->has_rolling]};
    dt_pool_run(world->pool, run_forces, &task);
}
