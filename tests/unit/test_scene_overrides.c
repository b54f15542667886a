/*
** Overrides (--set) and cases: path syntax, creation of a missing key, the
** messages for bad paths, the order "file, case, command line", and the
** canonical text of the scene that results.
*/
#include "demtrace/scene.h"
#include "harness.h"
#include "test_scene_util.h"

#define N(a) ((int)(sizeof(a) / sizeof((a)[0])))

static void object_keys_and_array_indices(void)
{
    dt_override set[] = {{"materials.glass.density", "2000", NULL},
                         {"interactions[0].restitution", "0.5", NULL},
                         {"particles[1].velocity", "[-2, 0, 0]", NULL},
                         {"gravity", "[0,0,-9.81]", NULL},
                         {"allow_large_time_step", "true", NULL}};
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(scene_with(NULL, NULL, NULL, NULL), set, N(set), NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK(s.materials[0].density == 2000);
    CHECK(s.interactions[0].restitution == 0.5);
    CHECK(s.interactions[0].beta_normal == dt_damping_ratio(0.5));
    CHECK(s.particles[1].velocity[0] == -2);
    CHECK(s.gravity_count == 1 && s.gravity[0].g[2] == -9.81);
    CHECK(s.allow_large_time_step);
    CHECK(strstr(s.canonical_text, "\"density\":2000") != NULL);
    dt_scene_free(&s);
}

static void bare_strings_and_created_keys(void)
{
    dt_override set[] = {{"integrator", "symplectic_euler", NULL},
                         {"name", "\"quoted\"", NULL},
                         {"interactions[0].rolling_friction", "0.1", NULL},
                         {"skin", "0.01", NULL},
                         {"materials.steel", "{\"youngs_modulus\": 2e11, \"poisson\": 0.3}", NULL},
                         {"walls", "[{\"name\": \"floor\", \"type\": \"plane\", \"point\": [0,0,-1],"
                                   " \"normal\": [0,0,1]}]", NULL}};
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(scene_with(NULL, NULL, NULL, NULL), set, N(set), NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK(s.integrator == DT_INTEGRATOR_SYMPLECTIC_EULER);
    CHECK_STR(s.name, "quoted");
    CHECK(s.interactions[0].has_rolling && s.interactions[0].rolling_friction == 0.1);
    CHECK(s.skin == 0.01);
    CHECK(s.material_count == 2 && strcmp(s.materials[1].name, "steel") == 0);
    CHECK(s.wall_count == 1);
    dt_scene_free(&s);
}

static void later_overrides_win(void)
{
    dt_override set[] = {{"duration", "1", NULL}, {"duration", "2", NULL}};
    dt_scene s;
    dt_error e;
    CHECK(load_q(scene_with(NULL, NULL, NULL, NULL), set, N(set), NULL, &s, &e) == 0);
    CHECK(s.duration == 2);
    dt_scene_free(&s);
}

#define EXPECT_SET_ERROR(path, value, expected)                                \
    do {                                                                       \
        dt_override one_[] = {{(path), (value), NULL}};                              \
        EXPECT_LOAD_ERROR(scene_with(NULL, NULL, NULL, NULL), one_, 1, NULL,   \
                          (expected));                                         \
    } while (0)

static void bad_paths(void)
{
    EXPECT_SET_ERROR("interactions[7].restitution", "0.5",
                     "command line: --set interactions[7].restitution: no such element; "
                     "interactions has 1");
    EXPECT_SET_ERROR("interactions[1]", "{}",
                     "command line: --set interactions[1]: no such element; interactions has 1");
    EXPECT_SET_ERROR("materials.ore.density", "3000",
                     "command line: --set materials.ore.density: no such key; materials has glass");
    EXPECT_SET_ERROR("material.glass.density", "3000",
                     "command line: --set material.glass.density: no such key; the top level "
                     "has name, time_step, duration, materials, interactions, particles");
    EXPECT_SET_ERROR("time_step.value", "1",
                     "command line: --set time_step.value: time_step is a number, not an object");
    EXPECT_SET_ERROR("name[0]", "1", "command line: --set name[0]: name is a string, not an array");
    EXPECT_SET_ERROR("particles.radius", "1",
                     "command line: --set particles.radius: particles is an array, not an object");
    EXPECT_SET_ERROR("particles[0][1]", "1",
                     "command line: --set particles[0][1]: particles[0] is an object, not an array");
    static const char *const syntax[] = {"interactions[x].restitution", "", ".name", "name.",
                                         "a..b", "[0]", "particles[0]x", "particles[]",
                                         "particles[0", "a]"};
    for (int k = 0; k < N(syntax); k++) {
        char expected[512];
        snprintf(expected, sizeof expected,
                 "command line: --set %s: bad path; expected keys joined by \".\" with "
                 "[index] for array elements, like interactions[0].restitution", syntax[k]);
        EXPECT_SET_ERROR(syntax[k], "1", expected);
    }
    EXPECT_SET_ERROR("cases[0].name", "x",
                     "command line: --set cases[0].name: the cases cannot be overridden; "
                     "select a case instead");
}

static void refused_values_say_where_they_came_from(void)
{
    EXPECT_SET_ERROR("interactions[0].restitution", "2",
                     "scene.json: interactions[0].restitution: expected a number in (0, 1], "
                     "got 2 (set on the command line)");
    EXPECT_SET_ERROR("materials.glass.radius", "1",
                     "scene.json: materials.glass.radius: unknown key; expected one of "
                     "shear_modulus, youngs_modulus, poisson, density, rigid (set on the "
                     "command line)");
    EXPECT_SET_ERROR("particles[0]", "{\"radius\": 1}",
                     "scene.json: particles[0].material: missing required key; expected a "
                     "material name (set on the command line)");
    EXPECT_SET_ERROR("time_step", "fast",
                     "scene.json: time_step: expected a number > 0, got a string \"fast\" "
                     "(set on the command line)");
}

static const char *const CASES =
    "'cases': [{'name': 'e0.1', 'description': 'the reference'},"
    "          {'name': 'e0.01', 'set': {'interactions[0].restitution': 0.01}},"
    "          {'name': 'e1', 'set': {'interactions[0].restitution': 1,"
    "                                 'materials.glass.shear_modulus': 5e5}}],";

static void cases_select_and_apply(void)
{
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(scene_with(CASES, NULL, NULL, NULL), NULL, 0, NULL, &s, &e) == 0,
              "%s", e.message);
    CHECK_STR(s.case_name, "e0.1");
    CHECK(s.interactions[0].restitution == 0.1);
    dt_scene_free(&s);
    CHECK(load_q(scene_with(CASES, NULL, NULL, NULL), NULL, 0, "", &s, &e) == 0);
    CHECK_STR(s.case_name, "e0.1");
    dt_scene_free(&s);
    CHECK(load_q(scene_with(CASES, NULL, NULL, NULL), NULL, 0, "e1", &s, &e) == 0);
    CHECK_STR(s.case_name, "e1");
    CHECK(s.interactions[0].restitution == 1 && s.materials[0].shear_modulus == 5e5);
    CHECK(strstr(s.canonical_text, "\"case\":\"e1\"") != NULL);
    CHECK(strstr(s.canonical_text, "\"cases\"") == NULL);
    /* The canonical text is a scene of its own: the same scene again. */
    dt_scene again;
    CHECK_MSG(dt_scene_load_text(s.canonical_text, "canonical.json", NULL, 0, "e1", &again,
                                 &e) == 0, "%s", e.message);
    CHECK_STR(again.case_name, "e1");
    CHECK_STR(again.canonical_text, s.canonical_text);
    dt_scene_free(&again);
    dt_scene_free(&s);
    /* The command line is applied after the case. */
    dt_override set[] = {{"interactions[0].restitution", "0.5", NULL}};
    CHECK(load_q(scene_with(CASES, NULL, NULL, NULL), set, 1, "e0.01", &s, &e) == 0);
    CHECK(s.interactions[0].restitution == 0.5);
    dt_scene_free(&s);
}

static void cases_errors(void)
{
    EXPECT_LOAD_ERROR(scene_with(CASES, NULL, NULL, NULL), NULL, 0, "e0.5",
                      "scene.json: cases: unknown case \"e0.5\"; defined: e0.1, e0.01, e1");
    EXPECT_LOAD_ERROR(scene_with(NULL, NULL, NULL, NULL), NULL, 0, "e0.5",
                      "scene.json: cases: unknown case \"e0.5\"; the scene has no cases");
    EXPECT_ERROR(scene_with("'cases': [{'name': 'a'}, {'name': 'a'}],", NULL, NULL, NULL),
                 "scene.json: cases[1].name: the name \"a\" is already taken by cases[0]; "
                 "expected unique case names");
    EXPECT_ERROR(scene_with("'cases': [{'name': 'a', 'values': {}}],", NULL, NULL, NULL),
                 "scene.json: cases[0].values: unknown key; expected one of name, "
                 "description, set");
    EXPECT_ERROR(scene_with("'cases': [],", NULL, NULL, NULL),
                 "scene.json: cases: expected an array of 1 to 32 cases, got an empty array");
    EXPECT_ERROR(scene_with("'cases': [{'set': {}}],", NULL, NULL, NULL),
                 "scene.json: cases[0].name: missing required key; expected a string");
    EXPECT_ERROR(scene_with("'cases': [{'name': 'a', 'set': {'cases[0].name': 'b'}}],",
                            NULL, NULL, NULL),
                 "scene.json: cases[0].set: cases[0].name: a case cannot change the cases");
    EXPECT_ERROR(scene_with("'case': 'x', 'cases': [{'name': 'a'}],", NULL, NULL, NULL),
                 "scene.json: case: expected no \"case\" beside \"cases\" (a case is "
                 "selected when the scene is loaded)");
    const char *bad_set = "'cases': [{'name': 'a'}, {'name': 'b', 'set': "
                          "{'interactions[7].restitution': 0.5}}],";
    EXPECT_LOAD_ERROR(scene_with(bad_set, NULL, NULL, NULL), NULL, 0, "b",
                      "scene.json: cases[1].set: interactions[7].restitution: no such "
                      "element; interactions has 1");
    const char *bad_value = "'cases': [{'name': 'a'}, {'name': 'e2', 'set': "
                            "{'interactions[0]': {'restitution': 2}}}],";
    EXPECT_LOAD_ERROR(scene_with(bad_value, NULL, NULL, NULL), NULL, 0, "e2",
                      "scene.json: interactions[0].materials: missing required key; "
                      "expected an array of 2 material names (set by case \"e2\")");
}

static void list_cases_of_a_file(void)
{
    char path[600];
    snprintf(path, sizeof path, "%s/cases.json", temp_dir());
    char *text = dq(scene_with(CASES, NULL, NULL, NULL));
    write_text(path, text);
    free(text);
    char names[DT_MAX_CASES][DT_NAME_MAX];
    dt_error e;
    CHECK(dt_scene_list_cases(path, names, DT_MAX_CASES, &e) == 3);
    CHECK_STR(names[0], "e0.1");
    CHECK_STR(names[2], "e1");
    char expected[800];
    snprintf(expected, sizeof expected, "%s: cases: expected at most 2 cases, got 3", path);
    CHECK(dt_scene_list_cases(path, names, 2, &e) == -1);
    CHECK_STR(e.message, expected);
    snprintf(path, sizeof path, "%s/no-cases.json", temp_dir());
    text = dq(scene_with(NULL, NULL, NULL, NULL));
    write_text(path, text);
    free(text);
    CHECK(dt_scene_list_cases(path, names, DT_MAX_CASES, &e) == 0);
    /* A case selected in a file, by name. */
    dt_scene s;
    snprintf(path, sizeof path, "%s/cases.json", temp_dir());
    CHECK(dt_scene_load(path, NULL, 0, "e0.01", &s, &e) == 0);
    CHECK_STR(s.source_path, path);
    CHECK(s.interactions[0].restitution == 0.01);
    dt_scene_free(&s);
}

DT_TESTS(DT_TEST(object_keys_and_array_indices), DT_TEST(bare_strings_and_created_keys),
         DT_TEST(later_overrides_win), DT_TEST(bad_paths),
         DT_TEST(refused_values_say_where_they_came_from), DT_TEST(cases_select_and_apply),
         DT_TEST(cases_errors), DT_TEST(list_cases_of_a_file))
