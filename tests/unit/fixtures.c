#include "fixtures.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

collision_setup collision_defaults(void)
{
    collision_setup s = {
        .model = DT_MODEL_HERTZ_MINDLIN,
        .restitution = 1.0,
        .shear_modulus = 5e6,
        .friction = 0.1,
        .offset = 0.0,
        .time_step = 5e-5,
        .integrator = DT_INTEGRATOR_VELOCITY_VERLET,
        .convention = DT_CONVENTION_EDEM,
        .beta_factor = 1.0,
        .eepa = ore_eepa(0.0),
    };
    return s;
}

dt_eepa_params ore_eepa(double pull_off_force)
{
    return (dt_eepa_params){
        .pull_off_force = pull_off_force,
        .plasticity_ratio = 0.2,
        .loading_exponent = 1.5,
        .adhesion_exponent = 1.5,
        .surface_energy = 0.0,
        .tangential_stiffness_factor = 0.4,
    };
}

void collision_scene(dt_scene *scene, const collision_setup *setup)
{
    memset(scene, 0, sizeof *scene);
    strcpy(scene->name, "collision");
    scene->time_step = setup->time_step;
    scene->duration = 0.1;
    scene->integrator = setup->integrator;
    scene->convention = setup->convention;
    scene->skin = 0.05;

    scene->material_count = 1;
    scene->materials = calloc(1, sizeof *scene->materials);
    strcpy(scene->materials[0].name, "sphere");
    scene->materials[0].shear_modulus = setup->shear_modulus;
    scene->materials[0].poisson = 0.3;
    scene->materials[0].youngs_modulus = 2.0 * setup->shear_modulus * 1.3;
    scene->materials[0].density = 1000.0;

    scene->interaction_count = 1;
    scene->interactions = calloc(1, sizeof *scene->interactions);
    dt_interaction *in = &scene->interactions[0];
    in->model = setup->model;
    in->restitution = setup->restitution;
    in->beta_normal = in->beta_tangential = setup->beta_factor * dt_damping_ratio(setup->restitution);
    in->friction = setup->friction;
    in->clamp_normal_force = setup->clamp_normal_force;
    in->eepa = setup->eepa;

    scene->particle_count = 2;
    scene->particles = calloc(2, sizeof *scene->particles);
    for (int k = 0; k < 2; k++) {
        dt_particle_def *p = &scene->particles[k];
        p->radius = 0.5;
        p->fixed_rotation = true;
    }
    /* just apart: the gap closes after a few steps */
    scene->particles[0].velocity[0] = 1.0;
    scene->particles[1].position[0] = 1.0 + 2e-4;
    scene->particles[1].position[1] = setup->offset;
    scene->particles[1].velocity[0] = -1.0;
}

void rolling_scene(dt_scene *scene, double rolling_friction, double theta_deg,
                   double t_tilt, dt_integrator_kind integrator)
{
    memset(scene, 0, sizeof *scene);
    strcpy(scene->name, "rolling");
    scene->time_step = 1e-5;
    scene->duration = t_tilt + 0.5;
    scene->integrator = integrator;
    scene->convention = DT_CONVENTION_EDEM;
    scene->skin = 5e-4;

    scene->material_count = 1;
    scene->materials = calloc(1, sizeof *scene->materials);
    strcpy(scene->materials[0].name, "sphere");
    scene->materials[0].shear_modulus = 100e6;
    scene->materials[0].poisson = 0.25;
    scene->materials[0].youngs_modulus = 2.0 * 100e6 * 1.25;
    scene->materials[0].density = 3900.0;

    scene->interaction_count = 1;
    scene->interactions = calloc(1, sizeof *scene->interactions);
    dt_interaction *in = &scene->interactions[0];
    in->model = DT_MODEL_HERTZ_MINDLIN;
    in->restitution = 0.1;
    in->beta_normal = in->beta_tangential = dt_damping_ratio(0.1);
    in->friction = 0.2;
    in->has_rolling = true;
    in->rolling_friction = rolling_friction;

    scene->particle_count = 1;
    scene->particles = calloc(1, sizeof *scene->particles);
    scene->particles[0].radius = 0.005;
    scene->particles[0].position[2] = 0.0175;

    single_wall_at_z0(scene, "plane", DT_WALL_PLANE);

    double theta = theta_deg * M_PI / 180.0, g = 9.81;
    scene->gravity_count = 2;
    scene->gravity[0] = (dt_gravity_segment){0.0, {0.0, 0.0, -g * cos(theta)}};
    scene->gravity[1] = (dt_gravity_segment){t_tilt, {g * sin(theta), 0.0, -g * cos(theta)}};
}

dt_wall_def *single_wall_at_z0(dt_scene *scene, const char *name, dt_wall_kind kind)
{
    scene->wall_count = 1;
    scene->walls = calloc(1, sizeof *scene->walls);
    dt_wall_def *wall = &scene->walls[0];
    strcpy(wall->name, name);
    wall->kind = kind;
    wall->normal[2] = 1.0;
    wall->axis_u[0] = 1.0;
    wall->material = -1;
    return wall;
}

static double next_uniform(uint64_t *state)
{
    /* splitmix64 */
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

void falling_bed(dt_scene *scene, int count, dt_model_kind model, bool rolling, uint64_t seed)
{
    memset(scene, 0, sizeof *scene);
    strcpy(scene->name, "falling-bed");
    scene->time_step = 5e-6;
    scene->duration = 1.0;
    scene->integrator = DT_INTEGRATOR_VELOCITY_VERLET;
    scene->skin = 0.2e-3;
    scene->material_count = 1;
    scene->materials = calloc(1, sizeof *scene->materials);
    scene->materials[0] = (dt_material){.name = "grain", .shear_modulus = 1e7, .youngs_modulus = 2.5e7,
                                        .poisson = 0.25, .density = 2500};
    scene->interaction_count = 1;
    scene->interactions = calloc(1, sizeof *scene->interactions);
    dt_interaction *in = &scene->interactions[0];
    in->model = model;
    in->restitution = 0.3;
    in->beta_normal = in->beta_tangential = dt_damping_ratio(0.3);
    in->friction = 0.4;
    in->has_rolling = rolling;
    in->rolling_friction = 0.1;
    in->eepa = ore_eepa(-0.0005);
    in->eepa.surface_energy = 2.0;

    int side = (int)ceil(cbrt((double)count / 2.0));
    double spacing = 2.3e-3, width = side * spacing;
    scene->particle_count = count;
    scene->particles = calloc((size_t)count, sizeof *scene->particles);
    uint64_t rng = seed;
    for (int k = 0; k < count; k++) {
        dt_particle_def *p = &scene->particles[k];
        p->radius = 1e-3 * (0.9 + 0.2 * next_uniform(&rng));
        int ix = k % side, iy = (k / side) % side, iz = k / (side * side);
        p->position[0] = (ix + 0.5) * spacing + 1e-4 * (next_uniform(&rng) - 0.5);
        p->position[1] = (iy + 0.5) * spacing + 1e-4 * (next_uniform(&rng) - 0.5);
        p->position[2] = (iz + 0.5) * spacing;
        for (int c = 0; c < 3; c++) p->velocity[c] = 0.2 * (next_uniform(&rng) - 0.5);
    }
    scene->wall_count = 5;
    scene->walls = calloc(5, sizeof *scene->walls);
    const double normals[5][3] = {{0, 0, 1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}};
    const double points[5][3] = {{0, 0, 0}, {0, 0, 0}, {width, 0, 0}, {0, 0, 0}, {0, width, 0}};
    for (int w = 0; w < 5; w++) {
        dt_wall_def *wall = &scene->walls[w];
        wall->kind = DT_WALL_PLANE;
        memcpy(wall->normal, normals[w], sizeof wall->normal);
        memcpy(wall->point, points[w], sizeof wall->point);
        wall->axis_u[0] = normals[w][0] == 0 ? 1 : 0;
        wall->axis_u[1] = normals[w][0] == 0 ? 0 : 1;
        wall->material = -1;
    }
    scene->gravity_count = 1;
    scene->gravity[0] = (dt_gravity_segment){0, {0, 0, -9.81}};
}
