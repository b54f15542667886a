#include "fixtures.h"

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
        .integrator = DT_INTEGRATOR_VELOCITY_VERLET,
        .convention = DT_CONVENTION_EDEM,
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
    scene->time_step = 5e-5;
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
    in->beta_normal = in->beta_tangential = dt_damping_ratio(setup->restitution);
    in->friction = setup->friction;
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
