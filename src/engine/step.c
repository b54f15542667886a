/*
** The step pipeline, the one description of it (docs/engine.md explains
** the canonical order and the work split):
**
**   before  (parallel over particles)  integrator's first stage; in the
**                                      non-deterministic mode the force
**                                      accumulators restart at m g
**   exchange (an MPI run only: ghosts refreshed, particles moved between
**            ranks; src/parallel/)
**   walls, gravity at the evaluation time; neighbour lists if needed
**   (dt_world_step_with_contacts: the contacts and their forces kept,
**   contact_forces.c, from the state the kernels read next)
**   forces  (parallel over rows)       every contact evaluated once, each
**                                      particle's total in canonical order
**   after   (parallel over particles)  integrator's second stage,
**                                      non-finite check
*/
#include "common/pool.h"
#include "engine/step.h"
#include "integrators/integrator.h"

#include <math.h>
#include <stdio.h>

static void record_displacement(dt_world *world, int worker, double max2)
{
    world->worker[worker].max_displacement2 = max2;
}

static void phase_before(void *context, int worker, int workers)
{
    dt_world *world = context;
    int begin, end;
    dt_pool_range(world->particles.count, worker, workers, &begin, &end);
    if (world->integrator->before_forces)
        record_displacement(world, worker, world->integrator->before_forces(&world->particles, world->dt, begin, end));
    if (world->options.nondeterministic) dt_gravity_only_range(world, begin, end);
}

static int first_nonfinite(const dt_particles *p, int begin, int end)
{
    for (int k = begin; k < end; k++) {
        double s = p->px[k] + p->py[k] + p->pz[k] + p->vx[k] + p->vy[k] + p->vz[k] +
                   p->wx[k] + p->wy[k] + p->wz[k];
        if (!isfinite(s)) return k;
    }
    return -1;
}

static void phase_after(void *context, int worker, int workers)
{
    dt_world *world = context;
    int begin, end;
    dt_pool_range(world->particles.count, worker, workers, &begin, &end);
    if (world->integrator->after_forces) {
        double max2 = world->integrator->after_forces(&world->particles, world->dt, begin, end);
        if (!world->integrator->forces_after_drift) record_displacement(world, worker, max2);
    }
    world->worker[worker].first_nonfinite = first_nonfinite(&world->particles, begin, end);
}

bool dt_world_lists_outdated(const dt_world *world)
{
    double max2 = 0.0;
    for (int w = 0; w < dt_pool_size(world->pool); w++)
        if (world->worker[w].max_displacement2 > max2) max2 = world->worker[w].max_displacement2;
    double max_wall = 0.0;
    for (int w = 0; w < world->wall_count; w++) {
        const dt_wall *wall = &world->walls[w];
        double d2 = 0.0;
        for (int c = 0; c < 3; c++) {
            double d = wall->point[c] - wall->ref_point[c];
            d2 += d * d;
        }
        if (sqrt(d2) > max_wall) max_wall = sqrt(d2);
    }
    double max_particle = sqrt(max2);
    return 2.0 * max_particle >= world->skin || max_particle + max_wall >= world->skin;
}

int dt_world_prepare_forces(dt_world *world, uint64_t eval_step, dt_error *err)
{
    double t = (double)eval_step * world->dt;
    dt_walls_update(world, t);
    dt_gravity_at(world, t, world->gravity);
    if (world->needs_rebuild || dt_world_lists_outdated(world)) {
        if (dt_neighbour_rebuild(world, err))
            return dt_error_prefix(err, "step %llu (t = %.9g s): ", (unsigned long long)eval_step, t);
        for (int w = 0; w < dt_pool_size(world->pool); w++) world->worker[w].max_displacement2 = 0.0;
    }
    return 0;
}

/* One step; contacts: also keep the contacts of its force evaluation,
** collected where the kernels are about to evaluate them. */
static int step(dt_world *world, dt_contact_forces *contacts, dt_error *err)
{
    const dt_integrator *integrator = world->integrator;
    uint64_t eval_step = integrator->forces_after_drift ? world->step + 1 : world->step;
    double t_eval = (double)eval_step * world->dt;
    dt_gravity_at(world, t_eval, world->gravity);
    if (integrator->before_forces || world->options.nondeterministic)
        dt_pool_run(world->pool, phase_before, world);
    if (world->exchange && world->exchange(world->exchange_context, world, eval_step, err)) {
        world->step = eval_step;
        return -1;
    }
    if (dt_world_prepare_forces(world, eval_step, err)) {
        /* the state that failed is the one the drift made: the run reports
        ** the failure at its step, as it does for the non-finite check */
        world->step = eval_step;
        return -1;
    }
    if (contacts && dt_contact_forces_collect(world, false, contacts, err))
        return dt_error_prefix(err, "step %llu: ", (unsigned long long)world->step);
    /* The history this evaluation leaves is the state's at the end of the
    ** step, whatever the integrator: records kept now describe step + 1. */
    int recorded = dt_forces_evaluate(world, world->record_stride &&
                                                 (world->step + 1) % world->record_stride == 0);
    if (recorded < 0)
        return dt_fail(err, DT_ERR_INTERNAL, "contact forces: out of memory at step %llu",
                       (unsigned long long)world->step);
    dt_pool_run(world->pool, phase_after, world);
    world->step++;
    world->recorded_step = recorded > 0 ? world->step : DT_NO_RECORDS;

    int bad = -1;
    for (int w = 0; w < dt_pool_size(world->pool); w++)
        if (world->worker[w].first_nonfinite >= 0 && bad < 0) bad = world->worker[w].first_nonfinite;
    if (bad >= 0)
        return dt_fail(err, DT_ERR_NUMERIC,
                       "step %llu (t = %.9g s): particle %d has a non-finite position or velocity; "
                       "the time step %.3g s may be too large for these contacts",
                       (unsigned long long)world->step, dt_world_time(world), bad, world->dt);
    return 0;
}

int dt_world_step(dt_world *world, dt_error *err)
{
    return step(world, NULL, err);
}

int dt_world_step_with_contacts(dt_world *world, dt_contact_forces *contacts, dt_error *err)
{
    return step(world, contacts, err);
}

static void phase_gravity_only(void *context, int worker, int workers)
{
    dt_world *world = context;
    int begin, end;
    dt_pool_range(world->particles.count, worker, workers, &begin, &end);
    dt_gravity_only_range(world, begin, end);
}

int dt_world_evaluate_initial_forces(dt_world *world, dt_error *err)
{
    if (world->options.nondeterministic) dt_pool_run(world->pool, phase_gravity_only, world);
    int recorded = dt_forces_evaluate(world, world->record_stride &&
                                                 world->step % world->record_stride == 0);
    if (recorded < 0) return dt_fail(err, DT_ERR_INTERNAL, "contact forces: out of memory");
    world->recorded_step = recorded > 0 ? world->step : DT_NO_RECORDS;
    return 0;
}
