/*
** Scene loading: defaults, every field reaching the dt_scene, and the exact
** message of every kind of mistake (the messages are the product: each names
** the file, the JSON path and what was expected).
*/
#include <math.h>

#include "demtrace/scene.h"
#include "harness.h"
#include "test_scene_util.h"

static void names_round_trip(void)
{
    for (int k = 0; k < DT_CONVENTION_COUNT; k++)
        CHECK(dt_convention_from_name(dt_convention_name((dt_convention)k)) == k);
    for (int k = 0; k < DT_INTEGRATOR_COUNT; k++)
        CHECK(dt_integrator_from_name(dt_integrator_name((dt_integrator_kind)k)) == k);
    CHECK_STR(dt_convention_name(DT_CONVENTION_LIGGGHTS), "liggghts");
    CHECK_STR(dt_integrator_name(DT_INTEGRATOR_SYMPLECTIC_EULER), "symplectic_euler");
    CHECK_STR(dt_model_name(DT_MODEL_EEPA), "eepa");
    CHECK(dt_model_from_name("hertz_mindlin") == DT_MODEL_HERTZ_MINDLIN);
    CHECK(dt_model_from_name("Hertz_Mindlin") == -1);
    CHECK(dt_integrator_from_name(NULL) == -1);
    CHECK_STR(dt_convention_name((dt_convention)17), "unknown");
}

static void add_helpers_grow(void)
{
    dt_scene scene;
    dt_scene_init(&scene);
    CHECK(scene.integrator == DT_INTEGRATOR_VELOCITY_VERLET);
    CHECK(scene.seed == 1 && scene.output.kpi_every == 1);
    for (int k = 0; k < 1000; k++) {
        dt_particle_def p = {.radius = 1 + k, .material = 0};
        CHECK(dt_scene_add_particle(&scene, &p) == k);
    }
    dt_material m = {.name = "glass", .shear_modulus = 1};
    dt_wall_def w = {.name = "floor"};
    dt_interaction in = {.restitution = 0.5};
    CHECK(dt_scene_add_material(&scene, &m) == 0);
    CHECK(dt_scene_add_wall(&scene, &w) == 0);
    CHECK(dt_scene_add_interaction(&scene, &in) == 0);
    CHECK(scene.particle_count == 1000 && scene.particles[999].radius == 1000);
    CHECK_STR(scene.materials[0].name, "glass");
    dt_scene_free(&scene);
    CHECK(scene.particle_count == 0 && scene.particles == NULL);
    /* Arrays a test allocated itself (as the engine fixtures do) grow too. */
    scene.particles = calloc(1, sizeof *scene.particles);
    scene.particle_count = 1;
    dt_particle_def p = {.radius = 2};
    CHECK(dt_scene_add_particle(&scene, &p) == 1 && scene.particles[1].radius == 2);
    dt_scene_free(&scene);
}

static void loads_scene_a_with_defaults(void)
{
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(scene_with(NULL, NULL, NULL, NULL), NULL, 0, NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK_STR(s.name, "A-normal-collision");
    CHECK_STR(s.case_name, "");
    CHECK_STR(s.source_path, "scene.json");
    CHECK(s.time_step == 5e-5 && s.duration == 0.08);
    CHECK(s.integrator == DT_INTEGRATOR_VELOCITY_VERLET);
    CHECK(s.convention == DT_CONVENTION_EDEM);
    CHECK(s.seed == 1 && !s.allow_large_time_step);
    CHECK(s.skin == 0.1 * 0.5);
    CHECK(s.gravity_count == 0 && s.wall_count == 0);
    CHECK(s.material_count == 1);
    CHECK(s.materials[0].shear_modulus == 5e6);
    CHECK(s.materials[0].youngs_modulus == 2 * 5e6 * 1.3);
    CHECK(s.materials[0].density == 1000 && !s.materials[0].rigid);
    CHECK(s.interaction_count == 1);
    const dt_interaction *in = &s.interactions[0];
    CHECK(in->material_a == 0 && in->material_b == 0);
    CHECK(in->model == DT_MODEL_HERTZ_MINDLIN && !in->has_rolling);
    CHECK(in->beta_normal == dt_damping_ratio(0.1));
    CHECK(in->beta_tangential == dt_damping_ratio(0.1));
    CHECK_NEAR(in->beta_normal, 0.5912, 1e-4);
    CHECK(s.particle_count == 2);
    CHECK(s.particles[1].position[0] == 0.5 && s.particles[1].velocity[0] == -1);
    CHECK(s.particles[0].fixed_rotation && s.particles[0].material == 0);
    CHECK(s.output.kpi_every == 1 && s.output.kpi_count == 0);
    CHECK(!s.drawdown.present);
    CHECK(s.canonical_text != NULL);
    dt_scene_free(&s);
}

static const char *const FULL =
    "{'name': 'C-rolling', 'description': 'a sphere on a tilted plane',"
    " 'time_step': 1e-6, 'duration': 0.8, 'integrator': 'symplectic_euler',"
    " 'convention': 'liggghts', 'seed': 42, 'skin': 0.0004,"
    " 'allow_large_time_step': true,"
    " 'gravity': [{'from': 0, 'g': [0, 0, -9.66]}, {'from': 0.3, 'g': [1.70, 0, -9.66]}],"
    " 'materials': {'ore': {'youngs_modulus': 2.5e8, 'poisson': 0.25, 'density': 3900},"
    "               'steel': {'youngs_modulus': 2e11, 'shear_modulus': 7e10, 'poisson': 0.3, 'rigid': true}},"
    " 'interactions': [{'materials': ['ore', 'steel'], 'model': 'eepa', 'restitution': 0.01,"
    "     'friction': 0.37, 'rolling_friction': 0.1, 'beta_normal': 0.5, 'beta_tangential': 0.25,"
    "     'eepa': {'pull_off_force': -0.0025, 'plasticity_ratio': 0.2, 'loading_exponent': 1.5,"
    "              'adhesion_exponent': 1.5, 'surface_energy': 8, 'tangential_stiffness_factor': 0.4}},"
    "   {'materials': ['ore', 'ore'], 'model': 'hertz_mindlin', 'restitution': 1, 'friction': 0,"
    "    'clamp_normal_force': true}],"
    " 'particles': [{'material': 'ore', 'radius': 0.005, 'position': [0, 0, 0.0175],"
    "                'angular_velocity': [0, 1, 0]}],"
    " 'walls': [{'name': 'plane', 'type': 'plane', 'point': [0, 0, 0], 'normal': [0, 0, 2],"
    "            'material': 'steel'},"
    "           {'name': 'slide', 'type': 'rectangle', 'center': [1, 2, 3], 'normal': [0, 0, -1],"
    "            'axis_u': [0, 3, 0], 'half_u': 0.125, 'half_v': 0.1, 'material': 'steel',"
    "            'motion': [{'from': 2.0, 'to': 2.5, 'velocity': [-0.1, 0, 0]},"
    "                       {'from': 2.5, 'to': 3, 'velocity': [0, 0, 1]}]}],"
    " 'output': {'kpi_every': 10, 'kpis': ['contact.rolling_torque', 'particle[0].omega_deg']}}";

static void loads_every_field(void)
{
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(FULL, NULL, 0, NULL, &s, &e) == 0, "%s", e.message);
    CHECK(s.integrator == DT_INTEGRATOR_SYMPLECTIC_EULER);
    CHECK(s.convention == DT_CONVENTION_LIGGGHTS);
    CHECK(s.seed == 42 && s.skin == 0.0004 && s.allow_large_time_step);
    CHECK(s.gravity_count == 2);
    CHECK(s.gravity[1].t_start == 0.3 && s.gravity[1].g[0] == 1.70);
    CHECK(s.gravity[0].g[2] == -9.66);
    const dt_material *ore = &s.materials[0], *steel = &s.materials[1];
    CHECK(ore->shear_modulus == 2.5e8 / (2 * 1.25));
    CHECK(steel->shear_modulus == 7e10 && steel->youngs_modulus == 2e11);
    CHECK(steel->rigid && steel->density == 0);
    const dt_interaction *in = &s.interactions[0];
    CHECK(in->model == DT_MODEL_EEPA && in->has_rolling && in->rolling_friction == 0.1);
    CHECK(in->beta_normal == 0.5 && in->beta_tangential == 0.25);
    CHECK(in->eepa.pull_off_force == -0.0025 && in->eepa.surface_energy == 8);
    CHECK(in->eepa.plasticity_ratio == 0.2 && in->eepa.loading_exponent == 1.5);
    CHECK(in->eepa.adhesion_exponent == 1.5);
    CHECK(in->eepa.tangential_stiffness_factor == 0.4);
    CHECK(s.interactions[1].beta_normal == 0);
    CHECK(!in->clamp_normal_force && s.interactions[1].clamp_normal_force);
    CHECK(s.particles[0].angular_velocity[1] == 1 && !s.particles[0].fixed_rotation);
    CHECK(s.wall_count == 2);
    const dt_wall_def *plane = &s.walls[0], *slide = &s.walls[1];
    CHECK(plane->kind == DT_WALL_PLANE && plane->normal[2] == 1 && plane->material == 1);
    CHECK(slide->kind == DT_WALL_RECTANGLE && slide->point[2] == 3);
    CHECK(slide->normal[2] == -1 && slide->axis_u[1] == 1 && slide->axis_u[0] == 0);
    CHECK(slide->half_u == 0.125 && slide->half_v == 0.1);
    CHECK(slide->motion_count == 2 && slide->motion[0].t_start == 2.0);
    CHECK(slide->motion[0].t_end == 2.5 && slide->motion[0].velocity[0] == -0.1);
    CHECK(s.output.kpi_every == 10 && s.output.kpi_count == 2);
    CHECK_STR(s.output.kpis[1], "particle[0].omega_deg");
    dt_scene_free(&s);
}

static void constant_gravity_and_nearly_perpendicular_axis(void)
{
    dt_scene s;
    dt_error e;
    const char *walls =
        "'gravity': [0, 0, -9.81], 'walls': [{'name': 'r', 'type': 'rectangle',"
        " 'center': [0, 0, 0], 'normal': [0, 0.17364817766693033, 0.984807753012208],"
        " 'axis_u': [1, 1e-7, 0], 'half_u': 1, 'half_v': 1}],";
    CHECK_MSG(load_q(scene_with(walls, NULL, NULL, NULL), NULL, 0, NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK(s.gravity_count == 1 && s.gravity[0].t_start == 0 && s.gravity[0].g[2] == -9.81);
    const dt_wall_def *w = &s.walls[0];
    double d = w->axis_u[0] * w->normal[0] + w->axis_u[1] * w->normal[1] +
               w->axis_u[2] * w->normal[2];
    CHECK(fabs(d) < 1e-15);
    CHECK_NEAR(w->axis_u[0] * w->axis_u[0] + w->axis_u[1] * w->axis_u[1] +
               w->axis_u[2] * w->axis_u[2], 1, 1e-15);
    CHECK(w->material == -1);
    dt_scene_free(&s);
}

/* A rule named is set either way; a rule not named keeps the convention's. */
static void loads_convention_rules(void)
{
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(scene_with("'convention': 'liggghts', 'convention_rules': {'displacement_history': false, "
                                "'rotate_rolling': true},", NULL, NULL, NULL), NULL, 0, NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK(s.convention == DT_CONVENTION_LIGGGHTS);
    CHECK(s.convention_rules.displacement_history == DT_RULE_OFF);
    CHECK(s.convention_rules.limit_includes_damping == DT_RULE_OF_CONVENTION);
    CHECK(s.convention_rules.rotate_rolling == DT_RULE_ON);
    dt_scene_free(&s);
    CHECK_MSG(load_q(scene_with(NULL, NULL, NULL, NULL), NULL, 0, NULL, &s, &e) == 0, "%s", e.message);
    CHECK(s.convention_rules.displacement_history == DT_RULE_OF_CONVENTION &&
          s.convention_rules.limit_includes_damping == DT_RULE_OF_CONVENTION &&
          s.convention_rules.rotate_rolling == DT_RULE_OF_CONVENTION);
    dt_scene_free(&s);
}

static void canonical_text_is_sorted_compact_and_reloads(void)
{
    dt_scene s, again;
    dt_error e;
    CHECK_MSG(load_q(FULL, NULL, 0, NULL, &s, &e) == 0, "%s", e.message);
    static const char start[] = "{\"allow_large_time_step\":true,\"convention\":\"liggghts\",";
    CHECK(strncmp(s.canonical_text, start, sizeof start - 1) == 0);
    /* Exact doubles (jansson prints 17 significant digits). */
    CHECK(strstr(s.canonical_text, "\"time_step\":9.9999999999999995e-7,") != NULL);
    /* Compact: the only spaces are inside strings. */
    CHECK(strchr(s.canonical_text, ' ') == strstr(s.canonical_text, " sphere on"));
    CHECK(dt_scene_load_text(s.canonical_text, "canonical.json", NULL, 0, NULL, &again,
                             &e) == 0);
    CHECK_STR(again.canonical_text, s.canonical_text);
    CHECK(again.particle_count == s.particle_count);
    CHECK(memcmp(again.walls, s.walls, sizeof *s.walls * (size_t)s.wall_count) == 0);
    CHECK(memcmp(again.interactions, s.interactions,
                 sizeof *s.interactions * (size_t)s.interaction_count) == 0);
    dt_scene_free(&again);
    dt_scene_free(&s);
}

static void errors_malformed_json(void)
{
    EXPECT_ERROR("{'name': 'A',\n  'time_step' 5}",
                 "scene.json:2:15: invalid JSON: ':' expected near '5'");
    EXPECT_ERROR("{'name': 'A', 'name': 'B'}",
                 "scene.json:1:20: invalid JSON: duplicate object key near '\"name\"'");
    EXPECT_ERROR("", "scene.json:1:0: invalid JSON: '[' or '{' expected near end of file");
    EXPECT_ERROR("{'name': 'A'} x", "scene.json:1:15: invalid JSON: end of file expected near 'x'");
    EXPECT_ERROR("[1, 2]", "scene.json: expected an object at the top level, got [1, 2]");
}

static void errors_unknown_keys(void)
{
    EXPECT_ERROR(scene_with(NULL, "'glass': {'shear_modulus': 5e6, 'poisson': 0.3, 'radius': 1}",
                            NULL, NULL),
                 "scene.json: materials.glass.radius: unknown key; expected one of "
                 "shear_modulus, youngs_modulus, poisson, density, rigid");
    EXPECT_ERROR(scene_with("'timestep': 1,", NULL, NULL, NULL),
                 "scene.json: timestep: unknown key; expected one of name, description, "
                 "time_step, duration, integrator, convention, convention_rules, seed, skin, "
                 "allow_large_time_step, gravity, materials, interactions, particles, "
                 "walls, drawdown, output, validity, cases, case");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glass', 'radius': 1, 'position': [0, 0, 0], 'colour': 1}"),
                 "scene.json: particles[0].colour: unknown key; expected one of material, "
                 "radius, position, velocity, angular_velocity, fixed_rotation");
    EXPECT_ERROR(scene_with(NULL, NULL,
                            "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0.1, 'friction': 0.1, 'mu_r': 0.1}", NULL),
                 "scene.json: interactions[0].mu_r: unknown key; expected one of materials, "
                 "model, restitution, friction, rolling_friction, beta_normal, "
                 "beta_tangential, clamp_normal_force, eepa");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'plane', 'point': [0, 0, 0],"
                            " 'normal': [0, 0, 1], 'half_u': 1}],", NULL, NULL, NULL),
                 "scene.json: walls[0].half_u: unknown key; expected one of name, type, "
                 "point, normal, material, motion");
}

static void messages_stay_one_line(void)
{
    EXPECT_ERROR(scene_with("'a\\nb': 1,", NULL, NULL, NULL),
                 "scene.json: a?b: unknown key; expected one of name, description, "
                 "time_step, duration, integrator, convention, convention_rules, seed, skin, "
                 "allow_large_time_step, gravity, materials, interactions, particles, "
                 "walls, drawdown, output, validity, cases, case");
    EXPECT_ERROR("{'name': 'A', 'time_step': 'line\\none'}",
                 "scene.json: time_step: expected a number > 0, got a string \"line?one\"");
}

static void errors_wrong_types(void)
{
    EXPECT_ERROR(scene_with("'seed': 1.5,", NULL, NULL, NULL),
                 "scene.json: seed: expected an integer >= 0, got 1.5");
    EXPECT_ERROR("{'name': 'A', 'time_step': 'fast'}",
                 "scene.json: time_step: expected a number > 0, got a string \"fast\"");
    EXPECT_ERROR("{'name': ['A']}",
                 "scene.json: name: expected a non-empty string of at most 63 characters, "
                 "got an array of 1 element");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glass', 'radius': 1, 'position': [1, 2]}"),
                 "scene.json: particles[0].position: expected an array of 3 numbers, got [1, 2]");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glass', 'radius': 1, 'position': [1, 'a', 2]}"),
                 "scene.json: particles[0].position[1]: expected a number, got a string \"a\"");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glass', 'radius': 1, 'position': [0, 0, 0],"
                            " 'fixed_rotation': 1}"),
                 "scene.json: particles[0].fixed_rotation: expected true or false, got 1");
    EXPECT_ERROR(scene_with("'gravity': 9.81,", NULL, NULL, NULL),
                 "scene.json: gravity: expected an array of 3 numbers or a schedule of at "
                 "most 8 {\"from\": t, \"g\": [x, y, z]}, got 9.81");
    EXPECT_ERROR("{'name': 'A', 'time_step': 1, 'duration': 1, 'materials': [],"
                 " 'interactions': [], 'particles': []}",
                 "scene.json: materials: expected an object of named materials, "
                 "{\"glass\": {...}}, got an empty array");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL, ""),
                 "scene.json: particles: expected an array of particles, {\"generate\": "
                 "{...}} or {\"file\": \"positions.csv\", \"material\": ...}, got an empty array");
}

static void errors_out_of_range(void)
{
    const char *particle_fmt[] = {"{'material': 'glass', 'radius': -0.5, 'position': [0, 0, 0]}",
                                  "{'material': 'glass', 'radius': 0, 'position': [0, 0, 0]}"};
    EXPECT_ERROR(scene_with(NULL, NULL, NULL, particle_fmt[0]),
                 "scene.json: particles[0].radius: expected a number > 0, got -0.5");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL, particle_fmt[1]),
                 "scene.json: particles[0].radius: expected a number > 0, got 0");
    EXPECT_ERROR(scene_with(NULL, NULL,
                            "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0, 'friction': 0.1}", NULL),
                 "scene.json: interactions[0].restitution: expected a number in (0, 1], got 0");
    EXPECT_ERROR(scene_with(NULL, NULL,
                            "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 1.01, 'friction': 0.1}", NULL),
                 "scene.json: interactions[0].restitution: expected a number in (0, 1], got 1.01");
    EXPECT_ERROR(scene_with(NULL, NULL,
                            "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0.5, 'friction': -0.1}", NULL),
                 "scene.json: interactions[0].friction: expected a number >= 0, got -0.1");
    EXPECT_ERROR(scene_with(NULL, "'glass': {'shear_modulus': 5e6, 'poisson': 0.7, 'density': 1}",
                            NULL, NULL),
                 "scene.json: materials.glass.poisson: expected a number in [0, 0.5], got 0.7");
    EXPECT_ERROR("{'name': 'A', 'time_step': 0}",
                 "scene.json: time_step: expected a number > 0, got 0");
    EXPECT_ERROR(scene_with("'skin': -1,", NULL, NULL, NULL),
                 "scene.json: skin: expected a number > 0, got -1");
    EXPECT_ERROR(scene_with("'seed': -1,", NULL, NULL, NULL),
                 "scene.json: seed: expected an integer >= 0, got -1");
}

static void errors_missing_keys(void)
{
    EXPECT_ERROR("{'name': 'A', 'duration': 1}",
                 "scene.json: time_step: missing required key; expected a number > 0");
    EXPECT_ERROR("{'time_step': 1}",
                 "scene.json: name: missing required key; expected a string");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL, "{'material': 'glass', 'position': [0, 0, 0]}"),
                 "scene.json: particles[0].radius: missing required key; expected a number > 0");
    EXPECT_ERROR(scene_with(NULL, "'glass': {'poisson': 0.3, 'density': 1000}", NULL, NULL),
                 "scene.json: materials.glass: expected shear_modulus or youngs_modulus "
                 "(or both), got neither");
    EXPECT_ERROR(scene_with(NULL, "'glass': {'shear_modulus': 1e6, 'density': 1000}", NULL, NULL),
                 "scene.json: materials.glass.poisson: missing required key; expected a "
                 "number in [0, 0.5]");
    EXPECT_ERROR(scene_with(NULL, NULL,
                            "{'materials': ['glass', 'glass'], 'restitution': 0.5, 'friction': 0}",
                            NULL),
                 "scene.json: interactions[0].model: missing required key; expected one of "
                 "hertz_mindlin, eepa");
    EXPECT_ERROR("{'name': 'A', 'time_step': 1, 'duration': 1, 'materials': {'a': "
                 "{'shear_modulus': 1, 'poisson': 0}}, 'interactions': []}",
                 "scene.json: particles: missing required key; expected an array of "
                 "particles, {\"generate\": {...}} or {\"file\": \"positions.csv\", "
                 "\"material\": ...}");
}

static void errors_unknown_material(void)
{
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glas', 'radius': 0.5, 'position': [0, 0, 0]}"),
                 "scene.json: particles[0].material: unknown material \"glas\"; defined: glass");
    EXPECT_ERROR(scene_with(NULL, BASE_MATERIALS ", 'steel': {'shear_modulus': 1e9, 'poisson': 0.3}",
                            "{'materials': ['glass', 'stel'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0.5, 'friction': 0}", NULL),
                 "scene.json: interactions[0].materials[1]: unknown material \"stel\"; "
                 "defined: glass, steel");
    EXPECT_ERROR(scene_with(NULL, NULL, NULL, "{'material': 3, 'radius': 1, 'position': [0, 0, 0]}"),
                 "scene.json: particles[0].material: expected a material name (defined: "
                 "glass), got 3");
    EXPECT_ERROR(scene_with(NULL, "'glass ore': {'shear_modulus': 1, 'poisson': 0}", NULL, NULL),
                 "scene.json: materials.glass ore: expected a material name of at most 63 "
                 "letters, digits, '_' or '-', got \"glass ore\"");
}

#define STEEL ", 'steel': {'youngs_modulus': 2e11, 'poisson': 0.3, 'rigid': true}"
#define FLOOR "'walls': [{'name': 'floor', 'type': 'plane', 'point': [0, 0, 0], 'normal': [0, 0, 1]%s}],"

static void errors_missing_interaction(void)
{
    char walls[256];
    snprintf(walls, sizeof walls, FLOOR, ", 'material': 'steel'");
    EXPECT_ERROR(scene_with(walls, BASE_MATERIALS STEEL, NULL, NULL),
                 "scene.json: interactions: missing an interaction for materials glass and "
                 "steel (particles of glass meet wall \"floor\")");
    /* A wall without a material has the particle's: glass-glass is enough. */
    dt_scene s;
    dt_error e;
    snprintf(walls, sizeof walls, FLOOR, "");
    CHECK_MSG(load_q(scene_with(walls, BASE_MATERIALS STEEL, NULL, NULL), NULL, 0, NULL,
                     &s, &e) == 0, "%s", e.message);
    CHECK(s.walls[0].material == -1);
    dt_scene_free(&s);
    EXPECT_ERROR(scene_with(NULL, BASE_MATERIALS ", 'ore': {'shear_modulus': 1e6, 'poisson': 0.2,"
                            " 'density': 3000}", NULL,
                            BASE_PARTICLES ", {'material': 'ore', 'radius': 1, 'position': [5, 0, 0]}"),
                 "scene.json: interactions: missing an interaction for materials glass and "
                 "ore (particles of glass meet particles of ore)");
    EXPECT_ERROR(scene_with(NULL, NULL, BASE_INTERACTIONS ", " BASE_INTERACTIONS, NULL),
                 "scene.json: interactions[1].materials: a second interaction for glass and "
                 "glass; expected one per pair (interactions[0] has them already)");
}

static void errors_materials_in_use(void)
{
    EXPECT_ERROR(scene_with(NULL, "'glass': {'shear_modulus': 5e6, 'poisson': 0.3}", NULL, NULL),
                 "scene.json: materials.glass.density: missing required key; expected a "
                 "number > 0 for a material that particles use");
    EXPECT_ERROR(scene_with(NULL, "'glass': {'shear_modulus': 5e6, 'poisson': 0.3, 'density': 1,"
                            " 'rigid': true}", NULL, NULL),
                 "scene.json: materials.glass.rigid: expected false for a material that "
                 "particles use (rigid is for walls), got true");
}

static void errors_eepa(void)
{
    static const struct {
        const char *key, *bad, *expected;
    } cases[] = {
        {"pull_off_force", "0.1", "a number <= 0, got 0.1"},
        {"plasticity_ratio", "1", "a number in [0, 1), got 1"},
        {"plasticity_ratio", "-0.1", "a number in [0, 1), got -0.1"},
        {"loading_exponent", "1", "a number > 1, got 1"},
        {"adhesion_exponent", "0", "a number > 0, got 0"},
        {"surface_energy", "-1", "a number >= 0, got -1"},
        {"tangential_stiffness_factor", "0", "a number > 0, got 0"},
    };
    static const char *const keys[] = {"pull_off_force", "plasticity_ratio",
                                       "loading_exponent", "adhesion_exponent",
                                       "surface_energy", "tangential_stiffness_factor"};
    static const char *const good[] = {"-1250", "0.2", "1.5", "1.5", "0", "0.4"};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        char eepa[512], interaction[768], expected[256];
        size_t n = 0;
        for (int f = 0; f < 6; f++)
            n += (size_t)snprintf(eepa + n, sizeof eepa - n, "%s'%s': %s", f ? ", " : "",
                                  keys[f], strcmp(keys[f], cases[k].key) == 0 ? cases[k].bad
                                                                              : good[f]);
        snprintf(interaction, sizeof interaction,
                 "{'materials': ['glass', 'glass'], 'model': 'eepa', 'restitution': 0.01,"
                 " 'friction': 0.1, 'eepa': {%s}}", eepa);
        snprintf(expected, sizeof expected, "scene.json: interactions[0].eepa.%s: expected %s",
                 cases[k].key, cases[k].expected);
        EXPECT_ERROR(scene_with(NULL, NULL, interaction, NULL), expected);
    }
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'eepa',"
                            " 'restitution': 0.01, 'friction': 0.1}", NULL),
                 "scene.json: interactions[0].eepa: missing required key; expected an object "
                 "of the six EEPA parameters");
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'eepa',"
                            " 'restitution': 0.01, 'friction': 0.1, 'eepa': {'pull_off_force': 0}}",
                            NULL),
                 "scene.json: interactions[0].eepa.plasticity_ratio: missing required key; "
                 "expected a number in [0, 1)");
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0.01, 'friction': 0.1, 'eepa': {}}", NULL),
                 "scene.json: interactions[0].eepa: expected no EEPA parameters with model "
                 "hertz_mindlin (they need \"model\": \"eepa\")");
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'eepa',"
                            " 'restitution': 0.01, 'friction': 0.1, 'clamp_normal_force': true}", NULL),
                 "scene.json: interactions[0].clamp_normal_force: expected false with model eepa "
                 "(the clamp acts on the Hertz-Mindlin total normal force), got true");
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin',"
                            " 'restitution': 0.01, 'friction': 0.1, 'clamp_normal_force': 1}", NULL),
                 "scene.json: interactions[0].clamp_normal_force: expected true or false, got 1");
}

static void errors_unknown_names(void)
{
    EXPECT_ERROR(scene_with("'integrator': 'rk4',", NULL, NULL, NULL),
                 "scene.json: integrator: unknown integrator \"rk4\"; expected one of "
                 "explicit_euler, symplectic_euler, velocity_verlet");
    EXPECT_ERROR(scene_with("'convention': 'EDEM',", NULL, NULL, NULL),
                 "scene.json: convention: unknown convention \"EDEM\"; expected one of "
                 "edem, pfc, liggghts");
    EXPECT_ERROR(scene_with("'convention_rules': {'displacement_history': 1},", NULL, NULL, NULL),
                 "scene.json: convention_rules.displacement_history: expected true or false, got 1");
    EXPECT_ERROR(scene_with("'convention_rules': {'coulomb_limit': true},", NULL, NULL, NULL),
                 "scene.json: convention_rules.coulomb_limit: unknown key; expected one of "
                 "displacement_history, limit_includes_damping, rotate_rolling, scaled_wall_rolling");
    EXPECT_ERROR(scene_with("'convention_rules': ['displacement_history'],", NULL, NULL, NULL),
                 "scene.json: convention_rules: expected an object of rules and true or false "
                 "(displacement_history, limit_includes_damping, rotate_rolling, scaled_wall_rolling), got an array "
                 "of 1 element");
    EXPECT_ERROR(scene_with(NULL, NULL, "{'materials': ['glass', 'glass'], 'model': 'jkr',"
                            " 'restitution': 0.5, 'friction': 0}", NULL),
                 "scene.json: interactions[0].model: unknown model \"jkr\"; expected one of "
                 "hertz_mindlin, eepa");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'box'}],", NULL, NULL, NULL),
                 "scene.json: walls[0].type: unknown wall type \"box\"; expected one of "
                 "plane, rectangle");
}

static void errors_walls(void)
{
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'plane', 'point': [0, 0, 0],"
                            " 'normal': [0, 0, 0]}],", NULL, NULL, NULL),
                 "scene.json: walls[0].normal: expected a non-zero vector of finite length, "
                 "got [0, 0, 0]");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'r', 'type': 'rectangle', 'center': [0, 0, 0],"
                            " 'normal': [0, 0, 1], 'axis_u': [1, 0, 1], 'half_u': 1, 'half_v': 1}],",
                            NULL, NULL, NULL),
                 "scene.json: walls[0].axis_u: expected a vector perpendicular to normal, "
                 "got one at 45 degrees to it");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'r', 'type': 'rectangle', 'center': [0, 0, 0],"
                            " 'normal': [0, 0, 1], 'axis_u': [1, 0, 0], 'half_u': 0, 'half_v': 1}],",
                            NULL, NULL, NULL),
                 "scene.json: walls[0].half_u: expected a number > 0, got 0");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'plane', 'point': [0, 0, 0],"
                            " 'normal': [0, 0, 1]}, {'name': 'f', 'type': 'plane',"
                            " 'point': [0, 0, 1], 'normal': [0, 0, -1]}],", NULL, NULL, NULL),
                 "scene.json: walls[1].name: the name \"f\" is already taken by walls[0]; "
                 "expected unique wall names");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'plane', 'point': [0, 0, 0],"
                            " 'normal': [0, 0, 1], 'motion': [{'from': 1, 'to': 2, 'velocity':"
                            " [0, 0, 1]}, {'from': 1.5, 'to': 3, 'velocity': [0, 0, 0]}]}],",
                            NULL, NULL, NULL),
                 "scene.json: walls[0].motion[1].from: expected a number >= 2, got 1.5");
    EXPECT_ERROR(scene_with("'walls': [{'name': 'f', 'type': 'plane', 'point': [0, 0, 0],"
                            " 'normal': [0, 0, 1], 'motion': [{'from': 1, 'to': 1,"
                            " 'velocity': [0, 0, 1]}]}],", NULL, NULL, NULL),
                 "scene.json: walls[0].motion[0].to: expected a number > 1, got 1");
}

static void errors_particles(void)
{
    EXPECT_ERROR(scene_with(NULL, NULL, NULL,
                            "{'material': 'glass', 'radius': 1, 'position': [0, 0, 0],"
                            " 'fixed_rotation': true, 'angular_velocity': [0, 1, 0]}"),
                 "scene.json: particles[0].angular_velocity: expected [0, 0, 0] for a "
                 "particle with fixed_rotation, got [0, 1, 0]");
}

static void errors_gravity_schedule(void)
{
    EXPECT_ERROR(scene_with("'gravity': [{'from': 0.1, 'g': [0, 0, -9.81]}],", NULL, NULL, NULL),
                 "scene.json: gravity[0].from: expected 0, got 0.1");
    EXPECT_ERROR(scene_with("'gravity': [{'from': 0, 'g': [0, 0, -9.81]},"
                            " {'from': 0, 'g': [1, 0, -9.81]}],", NULL, NULL, NULL),
                 "scene.json: gravity[1].from: expected a number > 0, got 0");
    EXPECT_ERROR(scene_with("'gravity': [{'from': 0, 'g': [0, 0]}],", NULL, NULL, NULL),
                 "scene.json: gravity[0].g: expected an array of 3 numbers, got [0, 0]");
    EXPECT_ERROR(scene_with("'gravity': [{'from': 0, 'gravity': [0, 0, 1]}],", NULL, NULL, NULL),
                 "scene.json: gravity[0].gravity: unknown key; expected one of from, g");
}

static void errors_output(void)
{
    EXPECT_ERROR(scene_with("'output': {'kpis': ['contact.overlap', 'kinetic_energy']},",
                            NULL, NULL, NULL),
                 "scene.json: output.kpis[0]: unknown KPI \"contact.overlap\"; expected a "
                 "probe name such as contact.overlap_ratio or particle[0].vx (the list is in "
                 "docs/scene-format.md)");
    EXPECT_ERROR(scene_with("'output': {'kpis': ['kinetic_energy', 'kinetic_energy']},",
                            NULL, NULL, NULL),
                 "scene.json: output.kpis[1]: \"kinetic_energy\" is already listed as kpis[0]");
    EXPECT_ERROR(scene_with("'output': {'kpis': ['particle[2].vx']},", NULL, NULL, NULL),
                 "scene.json: output.kpis[0]: \"particle[2].vx\" names particle 2; the scene "
                 "has 2 particles");
    EXPECT_ERROR(scene_with("'output': {'kpi_every': 0},", NULL, NULL, NULL),
                 "scene.json: output.kpi_every: expected an integer in [1, 2147483647], got 0");
}

static void errors_real_file(void)
{
    char path[600];
    snprintf(path, sizeof path, "%s/broken.json", temp_dir());
    write_text(path, "{\n  \"name\": \"A\",\n  \"time_step\": 5e-5,\n  \"duration\": 0.1,\n  nope\n}\n");
    dt_scene s;
    dt_error e;
    CHECK(dt_scene_load(path, NULL, 0, NULL, &s, &e) < 0);
    char expected[800];
    /* jansson's column is the end of the token it stopped at. */
    snprintf(expected, sizeof expected, "%s:5:6: invalid JSON: string or '}' expected near 'nope'",
             path);
    CHECK_STR(e.message, expected);
    snprintf(path, sizeof path, "%s/absent.json", temp_dir());
    CHECK(dt_scene_load(path, NULL, 0, NULL, &s, &e) < 0);
    CHECK(e.code == DT_ERR_IO);
    snprintf(expected, sizeof expected, "%s: cannot open: No such file or directory", path);
    CHECK_STR(e.message, expected);
}

DT_TESTS(DT_TEST(names_round_trip), DT_TEST(add_helpers_grow),
         DT_TEST(loads_scene_a_with_defaults), DT_TEST(loads_every_field),
         DT_TEST(constant_gravity_and_nearly_perpendicular_axis), DT_TEST(loads_convention_rules),
         DT_TEST(canonical_text_is_sorted_compact_and_reloads),
         DT_TEST(errors_malformed_json), DT_TEST(errors_unknown_keys),
         DT_TEST(messages_stay_one_line),
         DT_TEST(errors_wrong_types), DT_TEST(errors_out_of_range),
         DT_TEST(errors_missing_keys), DT_TEST(errors_unknown_material),
         DT_TEST(errors_missing_interaction), DT_TEST(errors_materials_in_use),
         DT_TEST(errors_eepa), DT_TEST(errors_unknown_names), DT_TEST(errors_walls),
         DT_TEST(errors_particles), DT_TEST(errors_gravity_schedule),
         DT_TEST(errors_output), DT_TEST(errors_real_file))
