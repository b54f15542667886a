/*
** Neighbour search against an O(N^2) oracle: every pair whose surfaces are
** closer than the skin, and every particle-wall pair within reach, must be
** listed, sorted by (i, j), with nothing else; including particles exactly
** on cell boundaries and at the edges of the domain. And positions the grid
** cannot hold: one sphere far away, one flung away at 1e20 m/s, a position
** that overflowed, a box wider than a double.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng_state = 0x9e3779b97f4a7c15ULL;
static double uniform(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * 0x1.0p-53;
}

static void make_bed(dt_scene *scene, int n, double box, bool on_boundaries, bool walls)
{
    memset(scene, 0, sizeof *scene);
    scene->time_step = 1e-6;
    scene->duration = 1e-6;
    scene->integrator = DT_INTEGRATOR_SYMPLECTIC_EULER;
    scene->skin = 0.2e-3;
    scene->material_count = 1;
    scene->materials = calloc(1, sizeof *scene->materials);
    scene->materials[0] = (dt_material){.name = "m", .shear_modulus = 1e7, .youngs_modulus = 2.5e7,
                                        .poisson = 0.25, .density = 2500};
    scene->interaction_count = 1;
    scene->interactions = calloc(1, sizeof *scene->interactions);
    scene->interactions[0] = (dt_interaction){.model = DT_MODEL_HERTZ_MINDLIN, .restitution = 0.5,
                                              .friction = 0.3};
    scene->particle_count = n;
    scene->particles = calloc((size_t)n, sizeof *scene->particles);
    /* radii 0.8 .. 1.2 mm: largest diameter + skin = 2.6 mm is the cell */
    double cell = 2.6e-3;
    for (int k = 0; k < n; k++) {
        dt_particle_def *p = &scene->particles[k];
        p->radius = 0.8e-3 + 0.4e-3 * uniform();
        for (int c = 0; c < 3; c++) {
            double x = box * uniform();
            if (on_boundaries && k % 3 == 0) x = cell * floor(x / cell);  /* exactly on a cell face */
            p->position[c] = x;
        }
    }
    if (on_boundaries) {
        /* the particles that fix the grid's origin and far corner, so that cell
        ** faces sit at multiples of the cell from 0 */
        scene->particles[0].radius = 1.2e-3;
        scene->particles[1].radius = 1.2e-3;
        for (int c = 0; c < 3; c++) {
            scene->particles[0].position[c] = 0.0;
            scene->particles[1].position[c] = box;
        }
    }
    if (walls) {
        scene->wall_count = 3;
        scene->walls = calloc(3, sizeof *scene->walls);
        scene->walls[0] = (dt_wall_def){.kind = DT_WALL_PLANE, .normal = {0, 0, 1}, .axis_u = {1, 0, 0},
                                        .material = -1};
        scene->walls[1] = (dt_wall_def){.kind = DT_WALL_PLANE, .point = {box, 0, 0}, .normal = {-1, 0, 0},
                                        .axis_u = {0, 1, 0}, .material = -1};
        scene->walls[2] = (dt_wall_def){.kind = DT_WALL_RECTANGLE, .point = {box / 2, box / 2, box / 2},
                                        .normal = {0, 0, 1}, .axis_u = {1, 0, 0}, .half_u = box / 4,
                                        .half_v = box / 8, .material = -1};
    }
}

static int compare_with_oracle(const dt_world *w, int *pair_count, int *wall_count)
{
    const dt_particles *p = &w->particles;
    int n = p->count, k = 0, kw = 0;
    for (int i = 0; i < n; i++) {
        for (int j = i + 1; j < n; j++) {
            double dx = p->px[j] - p->px[i], dy = p->py[j] - p->py[i], dz = p->pz[j] - p->pz[i];
            double reach = p->radius[i] + p->radius[j] + w->skin;
            if (dx * dx + dy * dy + dz * dz >= reach * reach) continue;
            if (k >= w->pp.count || w->pp.i[k] != i || w->pp.j[k] != j) {
                dt_test_fail(__FILE__, __LINE__, "pair (%d, %d) missing or out of order at %d", i, j, k);
                return -1;
            }
            k++;
        }
        double x[3] = {p->px[i], p->py[i], p->pz[i]}, nearest[3];
        for (int wall = 0; wall < w->wall_count; wall++) {
            if (dt_wall_nearest_point(&w->walls[wall], x, nearest) >= p->radius[i] + w->skin) continue;
            if (kw >= w->pw.count || w->pw.i[kw] != i || w->pw.j[kw] != wall) {
                dt_test_fail(__FILE__, __LINE__, "wall pair (%d, %d) missing at %d", i, wall, kw);
                return -1;
            }
            kw++;
        }
    }
    if (k != w->pp.count || kw != w->pw.count) {
        dt_test_fail(__FILE__, __LINE__, "lists hold %d pairs and %d wall pairs, oracle %d and %d",
                     w->pp.count, w->pw.count, k, kw);
        return -1;
    }
    *pair_count = k;
    *wall_count = kw;
    return 0;
}

static void check_bed(int n, double box, bool on_boundaries, int threads)
{
    dt_scene scene;
    make_bed(&scene, n, box, on_boundaries, true);
    dt_run_options options = {.threads = threads};
    dt_error err;
    dt_world *w = dt_world_create(&scene, &options, &err);
    CHECK_MSG(w, "%s", err.message);
    int pairs = 0, walls = 0;
    int rc = compare_with_oracle(w, &pairs, &walls);
    dt_test_report("%d particles in a %.3g m box, %d threads%s: %d pairs, %d wall pairs match the oracle",
                   n, box, threads, on_boundaries ? ", a third on cell faces" : "", pairs, walls);
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK(rc == 0);
}

static void random_packing_matches_oracle(void) { check_bed(3000, 0.03, false, 1); }
static void dense_packing_matches_oracle(void) { check_bed(3000, 0.02, false, 3); }
static void cell_boundaries_match_oracle(void) { check_bed(2000, 0.025, true, 2); }

/* The lists stay right while particles move and rebuild: at the last step
** the live contacts are exactly the overlapping pairs at the positions the
** forces were evaluated at (symplectic Euler evaluates before moving). */
static void contacts_after_motion_match_oracle(void)
{
    dt_scene scene;
    make_bed(&scene, 1000, 0.026, false, true);
    /* a loose lattice (spacing 2.45 mm > the largest diameter) with random velocities */
    for (int k = 0; k < scene.particle_count; k++) {
        dt_particle_def *pd = &scene.particles[k];
        pd->position[0] = 2.45e-3 * (k % 10) + 1.3e-3;
        pd->position[1] = 2.45e-3 * ((k / 10) % 10) + 1.3e-3;
        pd->position[2] = 2.45e-3 * (k / 100) + 1.3e-3;
        for (int c = 0; c < 3; c++) pd->velocity[c] = 0.4 * (uniform() - 0.5);
    }
    scene.time_step = 2e-6;
    scene.gravity_count = 1;
    scene.gravity[0] = (dt_gravity_segment){0, {0, 0, -9.81}};
    dt_error err;
    dt_run_options options = {.threads = 2};
    dt_world *w = dt_world_create(&scene, &options, &err);
    CHECK_MSG(w, "%s", err.message);
    int n = scene.particle_count;
    double *x = malloc(sizeof(double) * 3 * (size_t)n);
    for (int s = 0; s < 2500; s++) {
        const dt_particles *p = &w->particles;
        for (int k = 0; k < n; k++) {
            x[3 * k] = p->px[k]; x[3 * k + 1] = p->py[k]; x[3 * k + 2] = p->pz[k];
        }
        CHECK(dt_world_step(w, &err) == 0);
    }
    int live = 0, oracle = 0, mismatched = 0;
    for (int k = 0; k < w->pp.count; k++) live += w->pp.touching[k];
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) {
            double dx = x[3 * j] - x[3 * i], dy = x[3 * j + 1] - x[3 * i + 1], dz = x[3 * j + 2] - x[3 * i + 2];
            double r = w->particles.radius[i] + w->particles.radius[j];
            if (dx * dx + dy * dy + dz * dz >= r * r) continue;
            oracle++;
            bool found = false;
            for (int k = w->pp.start[i]; k < w->pp.start[i + 1]; k++)
                if (w->pp.j[k] == j) found = w->pp.touching[k];
            mismatched += !found;
        }
    dt_test_report("after 2500 steps and %llu builds: %d live contacts, %d overlapping pairs, %d not live",
                   (unsigned long long)w->stats.neighbour_builds, live, oracle, mismatched);
    free(x);
    uint64_t builds = w->stats.neighbour_builds;
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK(builds > 1);
    CHECK(oracle >= 20);
    CHECK(live == oracle && mismatched == 0);
}

/* Every particle's cell is one of the grid's, and the grid has at most
** 2 n + 64 cells (the bound that keeps it from allocating empty space). */
static bool grid_is_bounded(const dt_world *w)
{
    const dt_neighbour_grid *g = &w->grid;
    if (g->cell_count != g->dims[0] * g->dims[1] * g->dims[2]) return false;
    if (g->cell_count < 1 || g->cell_count > 2 * w->particles.count + 64) return false;
    for (int k = 0; k < w->particles.count; k++)
        if (g->particle_cell[k] < 0 || g->particle_cell[k] >= g->cell_count) return false;
    return true;
}

/* Scene A with sphere 1 at x = 3e9 m: 3e9 / 1.05 m cells did not fit an int
** (the build crashed); the cells now grow until the box fits, and the two
** spheres land in the first and the last cell along x. */
static void far_sphere_is_binned(void)
{
    dt_scene scene;
    collision_setup setup = collision_defaults();
    collision_scene(&scene, &setup);
    scene.particles[1].position[0] = 3e9;
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w, "%s", err.message);
    bool bounded = grid_is_bounded(w);
    int dims[3] = {w->grid.dims[0], w->grid.dims[1], w->grid.dims[2]};
    int cells[2] = {w->grid.particle_cell[0], w->grid.particle_cell[1]}, pairs = w->pp.count;
    int stepped = 0;
    while (stepped < 5 && dt_world_step(w, &err) == 0) stepped++;
    double x1 = w->particles.px[1];
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK(bounded);
    CHECK_MSG(dims[0] > 1 && dims[1] == 1 && dims[2] == 1, "dims %d %d %d", dims[0], dims[1], dims[2]);
    CHECK(cells[0] == 0 && cells[1] == dims[0] - 1);
    CHECK(pairs == 0);
    CHECK_MSG(stepped == 5, "%s", err.message);
    CHECK_NEAR(x1, 3e9 - 5 * 5e-5, 1e-6);  /* at -1 m/s, as it started */
}

/* Sphere 1 at 1e20 m/s moves 5e15 m a step: every step rebuilds the lists
** over a box that grows by that much, each time a bounded grid. */
static void sphere_at_1e20_m_per_s_is_binned(void)
{
    dt_scene scene;
    collision_setup setup = collision_defaults();
    collision_scene(&scene, &setup);
    scene.particles[1].velocity[0] = 1e20;
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w, "%s", err.message);
    int stepped = 0;
    bool bounded = true;
    while (stepped < 20 && dt_world_step(w, &err) == 0) {
        stepped++;
        bounded &= grid_is_bounded(w);
    }
    double x1 = w->particles.px[1];
    uint64_t builds = w->stats.neighbour_builds;
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK_MSG(stepped == 20, "%s", err.message);
    CHECK(bounded);
    CHECK(builds == 21);
    CHECK_REL(x1, 20 * 1e20 * 5e-5, 1e-12);
}

/* A drift to infinity inside a step (x 1e308 + 1.5e308 m/s x 1 s) has no
** cell: the step fails as a blow-up, at the step the drift made. */
static void non_finite_position_is_an_error(void)
{
    dt_scene scene;
    collision_setup setup = collision_defaults();
    collision_scene(&scene, &setup);
    scene.time_step = 1.0;
    scene.allow_large_time_step = true;
    scene.particles[1].position[0] = 1e308;
    scene.particles[1].velocity[0] = 1.5e308;
    dt_error err = {0};
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w, "%s", err.message);
    int rc = dt_world_step(w, &err);
    uint64_t step = dt_world_step_index(w);
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK(rc == -1 && err.code == DT_ERR_NUMERIC && step == 1);
    CHECK_STR(err.message, "step 1 (t = 1 s): particle 1 has a non-finite position (inf, 0, 0) m; the neighbour "
                           "search cannot place it in a cell");
}

/* Spheres at -1e308 and 1e308 m: each position is finite, their distance
** is not, so no cell size spans the box. */
static void box_wider_than_a_double_is_an_error(void)
{
    dt_scene scene;
    collision_setup setup = collision_defaults();
    collision_scene(&scene, &setup);
    scene.particles[0].position[0] = -1e308;
    scene.particles[1].position[0] = 1e308;
    dt_error err = {0};
    dt_world *w = dt_world_create(&scene, NULL, &err);
    dt_world_destroy(w);
    dt_scene_free(&scene);
    CHECK(!w && err.code == DT_ERR_NUMERIC);
    CHECK_STR(err.message, "step 0 (t = 0 s): particles 0 at (-1e+308, 0, 0) m and 1 at (1e+308, 0, 0) m are "
                           "farther apart in x than a double holds; the neighbour search cannot place them in cells");
}

DT_TESTS(DT_TEST(random_packing_matches_oracle), DT_TEST(dense_packing_matches_oracle),
         DT_TEST(cell_boundaries_match_oracle), DT_TEST(contacts_after_motion_match_oracle),
         DT_TEST(far_sphere_is_binned), DT_TEST(sphere_at_1e20_m_per_s_is_binned),
         DT_TEST(non_finite_position_is_an_error), DT_TEST(box_wider_than_a_double_is_an_error))
