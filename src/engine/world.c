/*
** Building a world from a scene: arrays, the interaction table, walls, the
** time-step check, threads, the first neighbour lists.
*/
#include "engine/contact_batch.h"
#include "common/pool.h"
#include "common/portable_math.h"
#include "engine/step.h"
#include "engine/world_impl.h"
#include "models/conventions.h"
#include "integrators/integrator.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

dt_run_options dt_default_run_options(void)
{
    return (dt_run_options){.threads = 1, .nondeterministic = false};
}

static const char *scene_file(const dt_scene *scene)
{
    return scene->source_path[0] ? scene->source_path : "scene";
}

/* The material's compliance terms of E* and G*: zero for a rigid wall. */
static void compliance(const dt_material *m, double *normal, double *shear)
{
    if (m->rigid) {
        *normal = *shear = 0.0;
        return;
    }
    *normal = (1.0 - m->poisson * m->poisson) / m->youngs_modulus;
    *shear = (2.0 - m->poisson) / m->shear_modulus;
}

static void fill_pair_params(dt_pair_params *pp, const dt_scene *scene,
                             const dt_interaction *in, const dt_convention_rules *rules)
{
    double na, sa, nb, sb;
    compliance(&scene->materials[in->material_a], &na, &sa);
    compliance(&scene->materials[in->material_b], &nb, &sb);
    pp->defined = true;
    pp->model = in->model;
    pp->has_rolling = in->has_rolling;
    pp->clamp_normal = in->model == DT_MODEL_HERTZ_MINDLIN && in->clamp_normal_force;
    pp->e_star = 1.0 / (na + nb);
    pp->g_star = 1.0 / (sa + sb);
    pp->damp_normal = 2.0 * rules->damping_factor * in->beta_normal;
    pp->damp_tangential = 2.0 * rules->damping_factor * in->beta_tangential;
    pp->root_kt_over_kn = sqrt(4.0 * pp->g_star / pp->e_star);
    pp->friction = in->friction;
    pp->rolling_friction = in->has_rolling ? in->rolling_friction : 0.0;
    if (in->model == DT_MODEL_EEPA) {
        const dt_eepa_params *e = &in->eepa;
        pp->eepa_f0 = e->pull_off_force;
        pp->eepa_lambda = e->plasticity_ratio;
        pp->eepa_m = e->loading_exponent;
        pp->eepa_chi = e->adhesion_exponent;
        pp->eepa_gamma = e->surface_energy;
        pp->eepa_ksf = e->tangential_stiffness_factor;
        pp->eepa_lambda_pow = dt_pow(e->plasticity_ratio, 1.0 / e->loading_exponent);
    }
}

/* A rule as the scene chose it: the convention row's, or set otherwise. */
static bool chosen(dt_rule_choice choice, bool of_convention)
{
    return choice == DT_RULE_OF_CONVENTION ? of_convention : choice == DT_RULE_ON;
}

/* The scene's convention row with the single rules its convention_rules
** set otherwise. */
static dt_convention_rules scene_rules(const dt_scene *scene)
{
    dt_convention_rules rules = dt_convention_table[scene->convention];
    const dt_rule_overrides *o = &scene->convention_rules;
    rules.displacement_history = chosen(o->displacement_history, rules.displacement_history);
    rules.limit_includes_damping = chosen(o->limit_includes_damping, rules.limit_includes_damping);
    rules.rotate_rolling = chosen(o->rotate_rolling, rules.rotate_rolling);
    rules.scaled_wall_rolling = chosen(o->scaled_wall_rolling, rules.scaled_wall_rolling);
    return rules;
}

/* The interaction of every material pair that can meet must exist. */
static int build_params(dt_world *world, dt_error *err)
{
    const dt_scene *scene = world->scene;
    int n = scene->material_count;
    world->material_count = n;
    world->params = calloc((size_t)(n > 0 ? n * n : 1), sizeof *world->params);
    if (!world->params) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    for (int k = 0; k < scene->interaction_count; k++) {
        const dt_interaction *in = &scene->interactions[k];
        dt_pair_params pp = {0};
        fill_pair_params(&pp, scene, in, &world->rules);
        world->params[in->material_a * n + in->material_b] = pp;
        world->params[in->material_b * n + in->material_a] = pp;
    }
    bool *used = calloc((size_t)(n > 0 ? n : 1), sizeof *used);
    if (!used) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    for (int k = 0; k < scene->particle_count; k++) used[scene->particles[k].material] = true;
    int rc = 0;
    for (int a = 0; a < n && rc == 0; a++) {
        if (!used[a]) continue;
        for (int b = 0; b < n && rc == 0; b++) {
            bool meets = used[b];
            for (int w = 0; w < scene->wall_count; w++) {
                int wm = scene->walls[w].material;
                if ((wm < 0 ? a : wm) == b) meets = true;
            }
            if (meets && !world->params[a * n + b].defined)
                rc = dt_fail(err, DT_ERR_INPUT, "%s: interactions: no interaction between \"%s\" and \"%s\"; "
                             "expected one for every pair of materials that meet",
                             scene_file(scene), scene->materials[a].name, scene->materials[b].name);
            if (meets && world->params[a * n + b].has_rolling) world->has_rolling = true;
            if (meets && world->params[a * n + b].model == DT_MODEL_EEPA) world->has_eepa = true;
        }
    }
    free(used);
    return rc;
}

double dt_world_rayleigh_time_step(const dt_world *world)
{
    const dt_scene *scene = world->scene;
    double smallest = INFINITY;
    for (int k = 0; k < scene->particle_count; k++) {
        const dt_particle_def *p = &scene->particles[k];
        const dt_material *m = &scene->materials[p->material];
        double t = dt_rayleigh_time_step(p->radius, m->density, m->shear_modulus, m->poisson);
        if (t < smallest) smallest = t;
    }
    return smallest;
}

static int check_time_step(const dt_world *world, dt_error *err)
{
    const dt_scene *scene = world->scene;
    double rayleigh = dt_world_rayleigh_time_step(world);
    if (scene->time_step > rayleigh && !scene->allow_large_time_step)
        return dt_fail(err, DT_ERR_TIME_STEP,
                       "%s: time_step: %.6g s is %.3g times the Rayleigh time step %.6g s; "
                       "expected at most %.6g s (or set allow_large_time_step to run anyway)",
                       scene_file(scene), scene->time_step, scene->time_step / rayleigh,
                       rayleigh, rayleigh);
    return 0;
}

static int fill_particles(dt_world *world, dt_error *err)
{
    const dt_scene *scene = world->scene;
    dt_particles *p = &world->particles;
    if (dt_particles_alloc(p, scene->particle_count))
        return dt_fail(err, DT_ERR_INTERNAL, "out of memory for %d particles", scene->particle_count);
    for (int k = 0; k < scene->particle_count; k++) {
        const dt_particle_def *d = &scene->particles[k];
        double r = d->radius;
        double mass = dt_sphere_mass(scene->materials[d->material].density, r);
        p->px[k] = d->position[0]; p->py[k] = d->position[1]; p->pz[k] = d->position[2];
        p->vx[k] = d->velocity[0]; p->vy[k] = d->velocity[1]; p->vz[k] = d->velocity[2];
        if (!d->fixed_rotation) {
            p->wx[k] = d->angular_velocity[0];
            p->wy[k] = d->angular_velocity[1];
            p->wz[k] = d->angular_velocity[2];
        }
        p->radius[k] = r;
        p->mass[k] = mass;
        p->inv_mass[k] = 1.0 / mass;
        p->inv_inertia[k] = d->fixed_rotation ? 0.0 : 1.0 / dt_sphere_inertia(mass, r);
        p->material[k] = d->material;
    }
    return 0;
}

static int fill_walls(dt_world *world, dt_error *err)
{
    const dt_scene *scene = world->scene;
    world->wall_count = scene->wall_count;
    world->walls = calloc((size_t)(scene->wall_count > 0 ? scene->wall_count : 1), sizeof *world->walls);
    if (!world->walls) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    for (int w = 0; w < scene->wall_count; w++) {
        const dt_wall_def *d = &scene->walls[w];
        dt_wall *wall = &world->walls[w];
        wall->def = *d;
        wall->kind = d->kind;
        memcpy(wall->normal, d->normal, sizeof wall->normal);
        memcpy(wall->axis_u, d->axis_u, sizeof wall->axis_u);
        wall->axis_v[0] = d->normal[1] * d->axis_u[2] - d->normal[2] * d->axis_u[1];
        wall->axis_v[1] = d->normal[2] * d->axis_u[0] - d->normal[0] * d->axis_u[2];
        wall->axis_v[2] = d->normal[0] * d->axis_u[1] - d->normal[1] * d->axis_u[0];
        wall->half_u = d->half_u;
        wall->half_v = d->half_v;
        wall->material = d->material;
    }
    return 0;
}

static double default_skin(const dt_scene *scene)
{
    double smallest = INFINITY;
    for (int k = 0; k < scene->particle_count; k++)
        if (scene->particles[k].radius < smallest) smallest = scene->particles[k].radius;
    return isfinite(smallest) ? 0.1 * smallest : 1e-3;
}

dt_world *dt_world_create(const dt_scene *scene, const dt_run_options *options, dt_error *err)
{
    dt_world *world = calloc(1, sizeof *world);
    if (!world) {
        dt_fail(err, DT_ERR_INTERNAL, "out of memory");
        return NULL;
    }
    world->scene = scene;
    world->rules = scene_rules(scene);
    world->gravity_count = scene->gravity_count;
    memcpy(world->gravity_schedule, scene->gravity, sizeof world->gravity_schedule);
    world->options = options ? *options : dt_default_run_options();
    if (world->options.threads < 1) world->options.threads = 1;
    world->dt = scene->time_step;
    world->integrator = dt_integrator_for(scene->integrator);
    world->skin = scene->skin > 0 ? scene->skin : default_skin(scene);
    world->needs_rebuild = true;
    world->recorded_step = DT_NO_RECORDS;

    if (!world->integrator) {
        dt_fail(err, DT_ERR_INPUT, "%s: integrator: unknown integrator", scene_file(scene));
        goto fail;
    }
    if (world->options.threads > DT_MAX_THREADS) {
        dt_fail(err, DT_ERR_INPUT, "%d worker threads; expected 1 to %d", world->options.threads,
                DT_MAX_THREADS);
        goto fail;
    }
    if (check_time_step(world, err) || build_params(world, err) ||
        fill_particles(world, err) || fill_walls(world, err))
        goto fail;
    world->pool = dt_pool_create(world->options.threads);
    world->worker = calloc((size_t)world->options.threads, sizeof *world->worker);
    world->records = calloc((size_t)world->options.threads, sizeof *world->records);
    world->force_work = calloc((size_t)world->options.threads, sizeof *world->force_work);
    if (!world->pool || !world->worker || !world->records || !world->force_work) {
        dt_fail(err, DT_ERR_INTERNAL, "cannot start %d worker threads: the system refused a thread or "
                "the memory for them", world->options.threads);
        goto fail;
    }
    /* the rows start split by equal shares of the listed pairs (forces.c);
    ** each worker's two contact batches share one cache-line-aligned block */
    size_t batches_size = (2 * sizeof(dt_contact_batch) + 63) / 64 * 64;
    for (int w = 0; w < world->options.threads; w++) {
        dt_force_work *work = &world->force_work[w];
        work->share_end = (double)(w + 1) / world->options.threads;
        work->batches = aligned_alloc(64, batches_size);
        if (!work->batches) {
            dt_fail(err, DT_ERR_INTERNAL, "out of memory for the contact batches");
            goto fail;
        }
        memset(work->batches, 0, batches_size);
    }
    if (dt_world_prepare_forces(world, 0, err)) goto fail;
    if (world->integrator->forces_after_drift && dt_world_evaluate_initial_forces(world, err)) goto fail;
    return world;
fail:
    dt_world_destroy(world);
    return NULL;
}

void dt_world_destroy(dt_world *world)
{
    if (!world) return;
    if (world->pool) dt_pool_destroy(world->pool);
    dt_neighbour_free(world);
    dt_particles_free(&world->particles);
    dt_contact_list_free(&world->pp);
    dt_contact_list_free(&world->pw);
    dt_contact_list_free(&world->pp_old);
    dt_contact_list_free(&world->pw_old);
    free(world->walls);
    free(world->params);
    free(world->worker);
    if (world->records)
        for (int w = 0; w < world->options.threads; w++) {
            dt_bytes_free(&world->records[w].pairs);
            dt_bytes_free(&world->records[w].walls);
        }
    free(world->records);
    if (world->force_work)
        for (int w = 0; w < world->options.threads; w++) {
            dt_bytes_free(&world->force_work[w].outgoing);
            dt_bytes_free(&world->force_work[w].outgoing_results);
            dt_bytes_free(&world->force_work[w].live);
            dt_bytes_free(&world->force_work[w].results);
            free(world->force_work[w].batches);
        }
    free(world->force_work);
    free(world);
}

void dt_world_keep_contact_records(dt_world *world, uint64_t stride)
{
    world->record_stride = stride;
}

uint64_t dt_world_step_index(const dt_world *world) { return world->step; }

int dt_world_require_state(const dt_world *world, const char *reader, dt_error *err)
{
    if (!world->state_elsewhere) return 0;
    return dt_fail(err, DT_ERR_INTERNAL, "%s read the state after step %llu, which stayed on the MPI ranks: "
                   "the run loop did not declare that this step's outputs need it (demtrace/run.h, "
                   "DT_STEP_NEEDS_STATE)", reader, (unsigned long long)world->step);
}
double dt_world_time(const dt_world *world) { return (double)world->step * world->dt; }
int dt_world_particle_count(const dt_world *world) { return world->particles.count; }
const dt_scene *dt_world_scene(const dt_world *world) { return world->scene; }
