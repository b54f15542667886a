/*
** Generators and positions files: the loose packing (count, inside the
** region, no overlap, determinism, spatial order, refusal when too dense),
** the draw-down geometry, and positions export/import (bit-exact round
** trip, every import error).
*/
#include <math.h>
#include <unistd.h>

#include <dirent.h>
#include <sys/stat.h>

#include "common/clock.h"
#include "demtrace/positions.h"
#include "demtrace/scene.h"
#include "harness.h"
#include "scene/generate.h"
#include "test_scene_util.h"

static void rng_matches_reference(void)
{
    /* Reference values from an independent implementation of splitmix64
    ** seeding xoshiro256**: the generator is the published algorithm. */
    dt_rng rng;
    dt_rng_seed(&rng, 1);
    CHECK(dt_rng_next(&rng) == 0xb3f2af6d0fc710c5u);
    CHECK(dt_rng_next(&rng) == 0x853b559647364ceau);
    CHECK(dt_rng_unit(&rng) == 0.5741057000197225);
    dt_rng_seed(&rng, 0);
    CHECK(dt_rng_next(&rng) == 0x99ec5f36cb75f2b4u);
}

static dt_loose_spec small_spec(void)
{
    return (dt_loose_spec){.count = 2000, .radius = 0.01, .min = {0, 0, 0},
                           .max = {0.5, 0.3, 0.4}, .material = 0, .seed = 7};
}

static void generates_count_inside_without_overlap(void)
{
    dt_loose_spec spec = small_spec();
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    CHECK_MSG(dt_generate_loose(&spec, &s, &e) == 0, "%s", e.message);
    CHECK(s.particle_count == 2000);
    for (int i = 0; i < s.particle_count; i++) {
        const dt_particle_def *p = &s.particles[i];
        CHECK(p->radius == 0.01 && p->material == 0 && !p->fixed_rotation);
        for (int a = 0; a < 3; a++) {
            CHECK(p->position[a] - p->radius >= spec.min[a]);
            CHECK(p->position[a] + p->radius <= spec.max[a]);
            CHECK(p->velocity[a] == 0 && p->angular_velocity[a] == 0);
        }
        for (int j = i + 1; j < s.particle_count; j++) {
            const double *x = p->position, *y = s.particles[j].position;
            double d2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                        (x[2] - y[2]) * (x[2] - y[2]);
            CHECK_MSG(d2 >= 4 * 0.01 * 0.01, "particles %d and %d overlap", i, j);
        }
    }
    dt_scene_free(&s);
}

static void same_seed_same_bytes(void)
{
    dt_loose_spec spec = small_spec();
    dt_scene a, b, c;
    dt_error e;
    dt_scene_init(&a);
    dt_scene_init(&b);
    dt_scene_init(&c);
    CHECK(dt_generate_loose(&spec, &a, &e) == 0);
    CHECK(dt_generate_loose(&spec, &b, &e) == 0);
    spec.seed = 8;
    CHECK(dt_generate_loose(&spec, &c, &e) == 0);
    size_t bytes = sizeof *a.particles * (size_t)a.particle_count;
    CHECK(memcmp(a.particles, b.particles, bytes) == 0);
    CHECK(c.particle_count == a.particle_count);
    CHECK(memcmp(a.particles, c.particles, bytes) != 0);
    /* A fixed point of this generator, so that a change of algorithm (and a
    ** change of every golden trace) cannot go unnoticed. */
    CHECK(a.particles[0].position[0] == 0.029731084723185114);
    CHECK(a.particles[0].position[1] == 0.019445867940629948);
    CHECK(a.particles[0].position[2] == 0.028962105886108647);
    dt_scene_free(&a);
    dt_scene_free(&b);
    dt_scene_free(&c);
}

static void ordered_by_cell(void)
{
    dt_loose_spec spec = small_spec();
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    CHECK(dt_generate_loose(&spec, &s, &e) == 0);
    /* The generator's grid: whole cells of at least a diameter over the
    ** region of admissible centres. */
    long dims[3];
    double lo[3], cell[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = spec.min[a] + spec.radius;
        double span = (spec.max[a] - spec.radius) - lo[a];
        dims[a] = (long)floor(span / (2 * spec.radius));
        cell[a] = span / (double)dims[a];
    }
    long previous = -1;
    for (int k = 0; k < s.particle_count; k++) {
        long c[3];
        for (int a = 0; a < 3; a++) {
            c[a] = (long)((s.particles[k].position[a] - lo[a]) / cell[a]);
            if (c[a] >= dims[a]) c[a] = dims[a] - 1;
        }
        long key = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
        CHECK_MSG(key >= previous, "particle %d is out of spatial order", k);
        previous = key;
    }
    dt_scene_free(&s);
}

static void refuses_impossible_packings(void)
{
    dt_loose_spec spec = small_spec();
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    spec.count = 20000;
    CHECK(dt_generate_loose(&spec, &s, &e) < 0);
    CHECK_STR(e.message, "expected a region that can hold 20000 spheres of radius 0.01 loosely "
                         "(solid fraction at most 0.38), got a solid fraction of 1.396");
    spec = small_spec();
    spec.max[2] = 0.015;
    CHECK(dt_generate_loose(&spec, &s, &e) < 0);
    CHECK_STR(e.message, "expected a region at least 2 x radius = 0.02 wide on every axis, "
                         "got 0.015 on z");
    /* Feasible on paper, but random placement jams first. */
    spec = small_spec();
    spec.count = 2000;
    spec.max[0] = spec.max[1] = spec.max[2] = 0.285; /* solid fraction 0.36 */
    CHECK(dt_generate_loose(&spec, &s, &e) < 0);
    CHECK_MSG(strncmp(e.message, "gave up after ", 14) == 0, "%s", e.message);
    CHECK(strstr(e.message, "; expected fewer particles or a larger region") != NULL);
    CHECK(s.particle_count == 0 && s.particles == NULL);
    dt_scene_free(&s);
}

static void sparse_region_keeps_a_small_grid(void)
{
    /* 10 micro-spheres in a cubic kilometre: the grid is capped by the count,
    ** not by the region over the diameter (10^24 cells). */
    dt_loose_spec spec = {.count = 10, .radius = 1e-9, .min = {0, 0, 0},
                          .max = {1000, 1000, 1000}, .seed = 5};
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    CHECK_MSG(dt_generate_loose(&spec, &s, &e) == 0, "%s", e.message);
    CHECK(s.particle_count == 10);
    dt_scene_free(&s);
}

static void packs_the_full_size_bed(void)
{
    /* The draw-down test at scale 32: 430,000 pellets in the upper
    ** compartment, every one inside the region and clear of the 64 that
    ** follow it in the generator's cell order: its neighbours along x in
    ** the same row of cells, a cheap sign that the packing holds at full
    ** size (the exhaustive overlap check is
    ** generates_count_inside_without_overlap's, at 2,000). How long it
    ** takes is reported, not asserted: speed is the benchmarks'. */
    dt_loose_spec spec = {.count = 430000, .radius = 0.0055, .min = {0, 0, 0.5},
                          .max = {16, 0.2, 1.0}, .seed = 1};
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    double started = dt_monotonic_seconds();
    CHECK_MSG(dt_generate_loose(&spec, &s, &e) == 0, "%s", e.message);
    dt_test_report("430000 particles generated in %.2f s", dt_monotonic_seconds() - started);
    CHECK(s.particle_count == 430000);
    int outside = 0, overlapping = 0;
    for (int i = 0; i < s.particle_count; i++) {
        const double *x = s.particles[i].position;
        for (int a = 0; a < 3; a++)
            outside += x[a] - spec.radius < spec.min[a] || x[a] + spec.radius > spec.max[a];
        for (int j = i + 1; j < s.particle_count && j <= i + 64; j++) {
            const double *y = s.particles[j].position;
            double d2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) +
                        (x[2] - y[2]) * (x[2] - y[2]);
            overlapping += d2 < 4 * spec.radius * spec.radius;
        }
    }
    CHECK_MSG(outside == 0, "%d coordinates outside the region", outside);
    CHECK_MSG(overlapping == 0, "%d overlapping pairs", overlapping);
    dt_scene_free(&s);
}

static const char *const DRAWDOWN =
    "{'name': 'D-drawdown', 'time_step': 2e-5, 'duration': 8, 'seed': 3,"
    " 'gravity': [0, 0, -9.81],"
    " 'materials': {'pellet': {'shear_modulus': 1e8, 'poisson': 0.25, 'density': 3700},"
    "               'geometry': {'shear_modulus': 1e8, 'poisson': 0.25}},"
    " 'interactions': [{'materials': ['pellet', 'pellet'], 'model': 'hertz_mindlin',"
    "     'restitution': 0.1, 'friction': 0.21, 'rolling_friction': 0.1},"
    "   {'materials': ['pellet', 'geometry'], 'model': 'hertz_mindlin',"
    "     'restitution': 0.1, 'friction': 0.41, 'rolling_friction': 0.1}],"
    " 'drawdown': {'scale': %s, 'wall_material': 'geometry'},"
    " 'particles': {'generate': {'count': %d, 'material': 'pellet', 'radius': 0.0055}}}";

/* Where a wall is at time t: the engine's rule, segments added up. */
static double wall_x_at(const dt_wall_def *w, double t)
{
    double x = w->point[0];
    for (int k = 0; k < w->motion_count; k++) {
        const dt_motion_segment *m = &w->motion[k];
        if (t <= m->t_start) continue;
        double end = t < m->t_end ? t : m->t_end;
        x += m->velocity[0] * (end - m->t_start);
    }
    return x;
}

static void drawdown_geometry(void)
{
    char text[2048];
    snprintf(text, sizeof text, DRAWDOWN, "2", 2000);
    dt_scene s;
    dt_error e;
    CHECK_MSG(load_q(text, NULL, 0, NULL, &s, &e) == 0, "%s", e.message);
    const dt_drawdown_def *d = &s.drawdown;
    CHECK(d->present && d->scale == 2 && d->width == 1.0 && d->opening == 0.2);
    CHECK(d->depth == 0.2 && d->height == 1.0 && d->floor_z == 0.5);
    CHECK(d->t_open == 2.0 && d->open_duration == 0.5 && d->settle_time == 2.0);
    CHECK(s.wall_count == 7);
    static const char *const names[] = {"box_left", "box_right", "box_front", "box_back",
                                        "box_floor", "slide_left", "slide_right"};
    static const double points[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {0, 0.2, 0}, {0, 0, 0}};
    static const double normals[5][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    for (int k = 0; k < 7; k++) {
        const dt_wall_def *w = &s.walls[k];
        CHECK_STR(w->name, names[k]);
        CHECK(w->material == 1);
        if (k < 5) {
            CHECK(w->kind == DT_WALL_PLANE && w->motion_count == 0);
            CHECK(memcmp(w->point, points[k], sizeof w->point) == 0);
            CHECK(memcmp(w->normal, normals[k], sizeof w->normal) == 0);
        }
    }
    const dt_wall_def *left = &s.walls[5], *right = &s.walls[6];
    CHECK(left->kind == DT_WALL_RECTANGLE && right->kind == DT_WALL_RECTANGLE);
    CHECK(left->point[0] == 0.25 && right->point[0] == 0.75);
    CHECK(left->point[1] == 0.1 && left->point[2] == 0.5 && right->point[2] == 0.5);
    CHECK(left->half_u == 0.25 && left->half_v == 0.1 && left->normal[2] == 1);
    CHECK(left->axis_u[0] == 1);
    /* Closed until t_open (the slides meet at x = W/2), then 0.1 m each. */
    CHECK(wall_x_at(left, 0) + left->half_u == 0.5);
    CHECK(wall_x_at(right, 2.0) - right->half_u == 0.5);
    CHECK_NEAR(wall_x_at(left, 2.25), 0.25 - 0.05, 1e-15);
    CHECK_NEAR(wall_x_at(left, 9), 0.25 - 0.1, 1e-15);
    CHECK_NEAR(wall_x_at(right, 9), 0.75 + 0.1, 1e-15);
    CHECK_NEAR(wall_x_at(right, 9) - wall_x_at(left, 9) - 2 * left->half_u, 0.2, 1e-15);
    /* The generated particles fill the upper compartment. */
    CHECK(s.particle_count == 2000);
    for (int k = 0; k < s.particle_count; k++) {
        const dt_particle_def *p = &s.particles[k];
        CHECK(p->position[0] >= 0.0055 && p->position[0] <= 1 - 0.0055);
        CHECK(p->position[1] >= 0.0055 && p->position[1] <= 0.2 - 0.0055);
        CHECK(p->position[2] >= 0.5055 && p->position[2] <= 1 - 0.0055);
    }
    CHECK(s.skin == 0.1 * 0.0055);
    dt_scene_free(&s);
}

static void drawdown_errors(void)
{
    char text[2048];
    snprintf(text, sizeof text, DRAWDOWN, "1", 100000);
    EXPECT_ERROR(text, "scene.json: particles.generate: expected a region that can hold "
                       "100000 spheres of radius 0.0055 loosely (solid fraction at most 0.38), "
                       "got a solid fraction of 1.394");
    snprintf(text, sizeof text, DRAWDOWN, "0", 10);
    EXPECT_ERROR(text, "scene.json: drawdown.scale: expected a number > 0, got 0");
    dt_override set[] = {{"drawdown.floor_z", "1.5", NULL}};
    snprintf(text, sizeof text, DRAWDOWN, "1", 10);
    EXPECT_LOAD_ERROR(text, set, 1, NULL,
                      "scene.json: drawdown.floor_z: expected a number in (0, 1), got 1.5 "
                      "(set on the command line)");
    dt_override wall[] = {{"walls", "[{\"name\": \"slide_left\", \"type\": \"plane\","
                                    " \"point\": [0,0,0], \"normal\": [0,0,1]}]", NULL}};
    EXPECT_LOAD_ERROR(text, wall, 1, NULL,
                      "scene.json: drawdown: the wall name \"slide_left\" is taken by "
                      "walls[0]; expected the draw-down walls' names to be free");
    dt_override no_drawdown[] = {{"drawdown", "null", NULL}};
    /* Without a draw-down there is no compartment to default to. */
    EXPECT_LOAD_ERROR(text, no_drawdown, 1, NULL,
                      "scene.json: drawdown: expected an object, got null (set on the "
                      "command line)");
}

static void generate_needs_region_without_drawdown(void)
{
    EXPECT_ERROR("{'name': 'g', 'time_step': 1e-5, 'duration': 1,"
                 " 'materials': {'p': {'shear_modulus': 1e8, 'poisson': 0.25, 'density': 1}},"
                 " 'interactions': [{'materials': ['p', 'p'], 'model': 'hertz_mindlin',"
                 " 'restitution': 0.5, 'friction': 0}],"
                 " 'particles': {'generate': {'count': 10, 'material': 'p', 'radius': 0.01}}}",
                 "scene.json: particles.generate.region: missing required key; expected "
                 "{\"min\": [x, y, z], \"max\": [x, y, z]} (only a scene with a drawdown may "
                 "leave it out)");
    EXPECT_ERROR("{'name': 'g', 'time_step': 1e-5, 'duration': 1,"
                 " 'materials': {'p': {'shear_modulus': 1e8, 'poisson': 0.25, 'density': 1}},"
                 " 'interactions': [{'materials': ['p', 'p'], 'model': 'hertz_mindlin',"
                 " 'restitution': 0.5, 'friction': 0}],"
                 " 'particles': {'generate': {'count': 10, 'material': 'p', 'radius': 0.01},"
                 " 'file': 'x.csv'}}",
                 "scene.json: particles.file: unknown key; expected one of generate");
}

static void positions_round_trip_bit_exact(void)
{
    dt_loose_spec spec = small_spec();
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    CHECK(dt_generate_loose(&spec, &s, &e) == 0);
    s.particles[3].position[1] = -0.0;
    s.particles[4].position[2] = 0.1 + 0.2;
    s.particles[5].radius = 5e-324;
    char path[600];
    snprintf(path, sizeof path, "%s/pos.csv", temp_dir());
    CHECK_MSG(dt_positions_write(path, &s, &e) == 0, "%s", e.message);
    double *xyzr;
    int count;
    CHECK_MSG(dt_positions_read(path, &xyzr, &count, &e) == 0, "%s", e.message);
    CHECK(count == s.particle_count);
    for (int k = 0; k < count; k++) {
        CHECK(memcmp(&xyzr[4 * k], s.particles[k].position, 3 * sizeof(double)) == 0);
        CHECK(memcmp(&xyzr[4 * k + 3], &s.particles[k].radius, sizeof(double)) == 0);
    }
    free(xyzr);
    dt_scene_free(&s);
}

static void scene_imports_positions_file(void)
{
    char path[600], scene_path[600];
    snprintf(path, sizeof path, "%s/import.csv", temp_dir());
    write_text(path, "# demtrace positions v1\r\n# exported by hand\n0.5,0.25,0.125,0.01\n\n"
                     "1,2,3,0.02");
    snprintf(scene_path, sizeof scene_path, "%s/import.json", temp_dir());
    char *text = dq("{'name': 'imported', 'time_step': 1e-5, 'duration': 1,"
                    " 'materials': {" BASE_MATERIALS "},"
                    " 'interactions': [" BASE_INTERACTIONS "],"
                    " 'particles': {'file': 'import.csv', 'material': 'glass'}}");
    write_text(scene_path, text);
    free(text);
    dt_scene s;
    dt_error e;
    CHECK_MSG(dt_scene_load(scene_path, NULL, 0, NULL, &s, &e) == 0, "%s", e.message);
    CHECK(s.particle_count == 2);
    CHECK(s.particles[0].position[0] == 0.5 && s.particles[0].position[2] == 0.125);
    CHECK(s.particles[1].radius == 0.02 && s.particles[1].material == 0);
    CHECK(s.skin == 0.1 * 0.01);
    dt_scene_free(&s);
    /* Errors inside the file name the scene, the key and the file's line. */
    write_text(path, "# demtrace positions v1\n1,2,3\n");
    CHECK(dt_scene_load(scene_path, NULL, 0, NULL, &s, &e) < 0);
    char expected[1400];
    snprintf(expected, sizeof expected, "%s: particles.file: %s:2: expected 4 comma-separated "
             "numbers x,y,z,radius, got \"1,2,3\"", scene_path, path);
    CHECK_STR(e.message, expected);
    write_text(path, "# demtrace positions v1\n");
    CHECK(dt_scene_load(scene_path, NULL, 0, NULL, &s, &e) < 0);
    snprintf(expected, sizeof expected, "%s: particles.file: expected at least one particle "
             "in %s, got none", scene_path, path);
    CHECK_STR(e.message, expected);
    unlink(path);
    CHECK(dt_scene_load(scene_path, NULL, 0, NULL, &s, &e) < 0);
    CHECK(e.code == DT_ERR_IO);
    snprintf(expected, sizeof expected, "%s: particles.file: %s: cannot open: No such file or "
             "directory", scene_path, path);
    CHECK_STR(e.message, expected);
}

#define EXPECT_POSITIONS_ERROR(text, expected)                                  \
    do {                                                                       \
        double *xyzr_ = NULL;                                                  \
        int count_ = -1;                                                       \
        dt_error e_;                                                           \
        const char *t_ = (text);                                               \
        CHECK(dt_positions_parse(t_, strlen(t_), "pos.csv", &xyzr_, &count_, &e_) < 0); \
        CHECK(xyzr_ == NULL && count_ == 0 && e_.code == DT_ERR_INPUT);        \
        CHECK_STR(e_.message, (expected));                                     \
    } while (0)

static void positions_import_errors(void)
{
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,0,0,1\n0,0,0,1\n# c\n\n0,0,0,1\n1.0,2.0\n",
                           "pos.csv:7: expected 4 comma-separated numbers x,y,z,radius, got "
                           "\"1.0,2.0\"");
    EXPECT_POSITIONS_ERROR("x,y,z,radius\n0,0,0,1\n",
                           "pos.csv:1: expected the header \"# demtrace positions v1\", got "
                           "\"x,y,z,radius\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v2\n",
                           "pos.csv:1: expected the header \"# demtrace positions v1\", got "
                           "\"# demtrace positions v2\"");
    EXPECT_POSITIONS_ERROR("", "pos.csv:1: expected the header \"# demtrace positions v1\", "
                               "got an empty file");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,0,0,1,5\n",
                           "pos.csv:2: expected 4 comma-separated numbers x,y,z,radius, got "
                           "\"0,0,0,1,5\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,abc,0,1\n",
                           "pos.csv:2: expected 4 comma-separated numbers x,y,z,radius, got "
                           "\"0,abc,0,1\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,,0,1\n",
                           "pos.csv:2: expected 4 comma-separated numbers x,y,z,radius, got "
                           "\"0,,0,1\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\nnan,0,0,1\n",
                           "pos.csv:2: expected finite numbers, got \"nan,0,0,1\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,0,1e999,1\n",
                           "pos.csv:2: expected finite numbers, got \"0,0,1e999,1\"");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,0,0,0\n",
                           "pos.csv:2: expected a radius > 0, got 0");
    EXPECT_POSITIONS_ERROR("# demtrace positions v1\n0,0,0,-0.1\n",
                           "pos.csv:2: expected a radius > 0, got -0.1");
    const char with_nul[] = "# demtrace positions v1\n0,0\0,0,1\n";
    double *xyzr;
    int count;
    dt_error e;
    CHECK(dt_positions_parse(with_nul, sizeof with_nul - 1, "pos.csv", &xyzr, &count, &e) < 0);
    CHECK_STR(e.message, "pos.csv:2: expected 4 comma-separated numbers x,y,z,radius, got "
                         "\"0,0?,0,1\"");
    /* Spaces around numbers and a missing final newline are fine. */
    const char *loose = "# demtrace positions v1\n 1 , 2,\t3 ,4";
    CHECK(dt_positions_parse(loose, strlen(loose), "pos.csv", &xyzr, &count, &e) == 0);
    CHECK(count == 1 && xyzr[0] == 1 && xyzr[3] == 4);
    free(xyzr);
}

static int files_in(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d) return -1;
    for (struct dirent *entry; (entry = readdir(d));)
        if (entry->d_name[0] != '.') n++;
    closedir(d);
    return n;
}

static void positions_write_replaces_whole(void)
{
    char dir[600], path[700];
    snprintf(dir, sizeof dir, "%s/atomic", temp_dir());
    CHECK(mkdir(dir, 0700) == 0);
    snprintf(path, sizeof path, "%s/pos.csv", dir);
    write_text(path, "old contents\n");
    dt_scene s;
    dt_error e;
    dt_scene_init(&s);
    dt_particle_def p = {.position = {1, 2, 3}, .radius = 0.5};
    CHECK(dt_scene_add_particle(&s, &p) == 0);
    CHECK(dt_positions_write(path, &s, &e) == 0);
    CHECK(files_in(dir) == 1);
    double *xyzr;
    int count;
    CHECK(dt_positions_read(path, &xyzr, &count, &e) == 0);
    CHECK(count == 1 && xyzr[2] == 3);
    free(xyzr);
    char missing[800];
    snprintf(missing, sizeof missing, "%s/no/such/dir/pos.csv", dir);
    CHECK(dt_positions_write(missing, &s, &e) < 0);
    CHECK(e.code == DT_ERR_IO);
    char expected[2000];
    snprintf(expected, sizeof expected, "%s: cannot write the positions file: the folder %s/no/such/dir "
             "does not exist", missing, dir);
    CHECK_STR(e.message, expected);
    CHECK(files_in(dir) == 1);
    dt_scene_free(&s);
}

DT_TESTS(DT_TEST(rng_matches_reference), DT_TEST(generates_count_inside_without_overlap),
         DT_TEST(same_seed_same_bytes), DT_TEST(ordered_by_cell),
         DT_TEST(refuses_impossible_packings), DT_TEST(sparse_region_keeps_a_small_grid),
         DT_TEST(packs_the_full_size_bed),
         DT_TEST(drawdown_geometry), DT_TEST(drawdown_errors),
         DT_TEST(generate_needs_region_without_drawdown),
         DT_TEST(positions_round_trip_bit_exact), DT_TEST(scene_imports_positions_file),
         DT_TEST(positions_import_errors), DT_TEST(positions_write_replaces_whole))
