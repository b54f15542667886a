/*
** Measurements (src/kpi, include/demtrace/kpi.h): the sphere-box volume,
** voidage of lattices with partial-volume counting, kinetic energy density,
** mass below the floor, the angle of repose of synthetic heaps of known
** slope, the draw-down KPI set, and the messages of degenerate input.
*/
#include "demtrace/kpi.h"
#include "harness.h"

#include <stdlib.h>

static const double particle_radius = 0.0055;   /* m, the draw-down pellets */

/* ---- a growable particle set ------------------------------------------- */

typedef struct cloud {
    int count, capacity;
    double *px, *py, *pz, *radius;
} cloud;

static void cloud_add(cloud *c, double x, double y, double z, double r)
{
    if (c->count == c->capacity) {
        c->capacity = c->capacity ? 2 * c->capacity : 1024;
        size_t bytes = (size_t)c->capacity * sizeof(double);
        c->px = realloc(c->px, bytes);
        c->py = realloc(c->py, bytes);
        c->pz = realloc(c->pz, bytes);
        c->radius = realloc(c->radius, bytes);
        if (!c->px || !c->py || !c->pz || !c->radius) abort();
    }
    c->px[c->count] = x;
    c->py[c->count] = y;
    c->pz[c->count] = z;
    c->radius[c->count] = r;
    c->count++;
}

static void cloud_free(cloud *c)
{
    free(c->px);
    free(c->py);
    free(c->pz);
    free(c->radius);
    *c = (cloud){0};
}

/* Positions and radii only; masses from the density. */
static dt_state_view cloud_view(const cloud *c, double density)
{
    dt_state_view v = {.count = c->count, .px = c->px, .py = c->py, .pz = c->pz,
                       .radius = c->radius, .density = density};
    return v;
}

static double sphere_volume(double r)
{
    return 4.0 / 3.0 * M_PI * r * r * r;
}

/* ---- sphere-box volume -------------------------------------------------- */

static void test_sphere_box_volume(void)
{
    const double R = particle_radius, V = sphere_volume(R);
    const double c[3] = {0.1, 0.2, 0.3};
    const double big = 1.0;
    dt_box inside = {{c[0] - 2 * R, c[1] - 2 * R, c[2] - 2 * R},
                     {c[0] + 2 * R, c[1] + 2 * R, c[2] + 2 * R}};
    dt_box half = {{c[0], -big, -big}, {big, big, big}};
    dt_box quarter = {{c[0], c[1], -big}, {big, big, big}};
    dt_box octant = {{c[0], c[1], c[2]}, {big, big, big}};
    /* half a cap of height h = 0.6 R: integrated (two axes cut), not the
    ** cap formula */
    const double h = 0.6 * R, cap = M_PI * h * h * (3.0 * R - h) / 3.0;
    dt_box half_cap = {{c[0] + R - h, -big, c[2]}, {big, big, big}};
    double v_inside = dt_sphere_box_volume(c, R, &inside);
    double v_half = dt_sphere_box_volume(c, R, &half);
    double v_quarter = dt_sphere_box_volume(c, R, &quarter);
    double v_octant = dt_sphere_box_volume(c, R, &octant);
    double v_half_cap = dt_sphere_box_volume(c, R, &half_cap);
    dt_test_report("inside / (4/3 pi R^3) - 1 = %.3g", v_inside / V - 1.0);
    dt_test_report("half / (V/2) - 1 = %.3g", v_half / (V / 2) - 1.0);
    dt_test_report("quarter / (V/4) - 1 = %.3g", v_quarter / (V / 4) - 1.0);
    dt_test_report("octant / (V/8) - 1 = %.3g", v_octant / (V / 8) - 1.0);
    dt_test_report("half cap (h = 0.6 R) / exact - 1 = %.3g", v_half_cap / (cap / 2) - 1.0);
    CHECK_REL(v_inside, V, 1e-15);
    CHECK_REL(v_half, V / 2, 1e-14);
    CHECK_REL(v_quarter, V / 4, 1e-12);
    CHECK_REL(v_octant, V / 8, 1e-12);
    CHECK_REL(v_half_cap, cap / 2, 1e-12);
    dt_box apart = {{c[0] + R, -big, -big}, {big, big, big}};   /* touching */
    CHECK(dt_sphere_box_volume(c, R, &apart) == 0.0);
    CHECK(!dt_sphere_box_overlap(c, R, &apart));
    CHECK(dt_sphere_box_overlap(c, R, &octant));
}

/* The boxes between the planes cuts[] (in units of R, relative to the
** centre) in every axis tile the sphere: their volumes add up to it. */
static double tiling_sum(const double c[3], double R, const double *cuts, int n)
{
    double sum = 0.0;
    for (int k = 0; k + 1 < n; k++)
        for (int j = 0; j + 1 < n; j++)
            for (int i = 0; i + 1 < n; i++) {
                dt_box b = {{c[0] + cuts[i] * R, c[1] + cuts[j] * R, c[2] + cuts[k] * R},
                            {c[0] + cuts[i + 1] * R, c[1] + cuts[j + 1] * R,
                             c[2] + cuts[k + 1] * R}};
                sum += dt_sphere_box_volume(c, R, &b);
            }
    return sum;
}

static void test_sphere_box_tiling(void)
{
    const double R = particle_radius, V = sphere_volume(R);
    const double c[3] = {0.013, -0.27, 0.5};
    /* irregular planes, one 1e-7 R from the centre (a kink next to the pole),
    ** one at 0.999 R (a sliver) */
    const double cuts_a[] = {-1.5, -0.71, -0.23, 0.0, 1e-7, 0.38, 0.86, 0.999, 1.5};
    const double cuts_b[] = {-2.0, -0.93, -0.5, -0.31, 0.17, 0.61, 2.0};
    double sum_a = tiling_sum(c, R, cuts_a, (int)(sizeof cuts_a / sizeof cuts_a[0]));
    double sum_b = tiling_sum(c, R, cuts_b, (int)(sizeof cuts_b / sizeof cuts_b[0]));
    dt_test_report("tiling of 512 boxes: sum / V - 1 = %.3g", sum_a / V - 1.0);
    dt_test_report("tiling of 216 boxes: sum / V - 1 = %.3g", sum_b / V - 1.0);
    CHECK_REL(sum_a, V, 1e-9);
    CHECK_REL(sum_b, V, 1e-9);
}

/* ---- voidage of lattices ------------------------------------------------ */

/* Fill a lattice of cells (spacing a) with the basis points, over the cell
** indices [lo, hi] in each axis. */
static void fill_lattice(cloud *c, double a, const double (*basis)[3], int basis_count,
                         int lo, int hi, double r)
{
    for (int k = lo; k <= hi; k++)
        for (int j = lo; j <= hi; j++)
            for (int i = lo; i <= hi; i++)
                for (int b = 0; b < basis_count; b++)
                    cloud_add(c, (i + basis[b][0]) * a, (j + basis[b][1]) * a,
                              (k + basis[b][2]) * a, r);
}

/* A grid of bins whose sizes are whole multiples of the lattice cell, shifted
** by fractions of it: with partial-volume counting every bin holds exactly
** the lattice's solid fraction, whatever the shift (a centre-in-bin count
** would not). */
static void check_lattice_voidage(const char *name, const double (*basis)[3], int basis_count,
                                  double a, double expected_voidage)
{
    const double density = 2500.0;   /* kg/m^3 */
    cloud c = {0};
    fill_lattice(&c, a, basis, basis_count, -2, 9, particle_radius);
    dt_bin_grid grid = {{{0.37 * a, 0.61 * a, 0.23 * a}, {6.37 * a, 4.61 * a, 6.23 * a}},
                        {3, 2, 2}};   /* bins of 2a x 2a x 3a */
    dt_state_view state = cloud_view(&c, density);
    dt_bin_measures m;
    dt_error err = {0};
    int rc = dt_measure_bins(&state, &grid, &m, &err);
    cloud_free(&c);
    CHECK_MSG(rc == 0, "%s", err.message);
    double worst = 0.0;
    for (int b = 0; b < m.bin_count; b++)
        worst = fmax(worst, fabs(m.voidage[b] - expected_voidage));
    dt_test_report("%s: mean voidage %.6f (expected %.6f), worst bin off by %.2g, "
                   "mean bulk density %.2f kg/m^3", name, m.mean_voidage, expected_voidage,
                   worst, m.mean_bulk_density);
    double mean_voidage = m.mean_voidage, mean_density = m.mean_bulk_density;
    dt_bin_measures_free(&m);
    CHECK_NEAR(mean_voidage, expected_voidage, 0.01);
    CHECK(worst < 1e-9);
    CHECK_REL(mean_density, density * (1.0 - expected_voidage), 1e-9);
}

static void test_voidage_simple_cubic(void)
{
    static const double basis[1][3] = {{0.0, 0.0, 0.0}};
    check_lattice_voidage("simple cubic", basis, 1, 2.0 * particle_radius, 1.0 - M_PI / 6.0);
}

static void test_voidage_fcc(void)
{
    static const double basis[4][3] = {
        {0.0, 0.0, 0.0}, {0.5, 0.5, 0.0}, {0.5, 0.0, 0.5}, {0.0, 0.5, 0.5}};
    check_lattice_voidage("fcc", basis, 4, 2.0 * sqrt(2.0) * particle_radius,
                          1.0 - M_PI / (3.0 * sqrt(2.0)));
}

/* ---- kinetic energy density and mass ------------------------------------ */

static void test_kinetic_energy_density(void)
{
    /* particle 2 straddles the face x = 1 with its centre in bin 0;
    ** particle 3 is outside the grid */
    const double px[] = {0.5, 1.5, 0.99, 2.5}, py[] = {0.5, 0.5, 0.5, 0.5},
                 pz[] = {0.5, 0.5, 0.5, 0.5};
    const double vx[] = {3, 0, 1, 100}, vy[] = {0, -2, 1, 0}, vz[] = {4, 0, 1, 0};
    const double wx[] = {0, 1, 0, 0}, wy[] = {0, 2, 0, 0}, wz[] = {10, 2, 0, 0};
    const double radius[] = {0.1, 0.1, 0.05, 0.1}, mass[] = {2, 1, 4, 1};
    dt_state_view state = {4, px, py, pz, vx, vy, vz, wx, wy, wz, radius, mass, 1000.0};
    dt_bin_grid grid = {{{0, 0, 0}, {2, 1, 1}}, {2, 1, 1}};   /* two 1 m^3 bins */
    /* 1/2 m v^2 + 1/2 (2/5 m R^2) w^2 */
    const double e0 = 0.5 * 2 * 25 + 0.5 * 0.4 * 2 * 0.01 * 100;   /* 25.4 J */
    const double e1 = 0.5 * 1 * 4 + 0.5 * 0.4 * 1 * 0.01 * 9;      /* 2.018 J */
    const double e2 = 0.5 * 4 * 3;                                  /* 6 J */
    CHECK_REL(dt_state_kinetic_energy(&state, 0), e0, 1e-15);
    dt_bin_measures m;
    dt_error err = {0};
    CHECK_MSG(dt_measure_bins(&state, &grid, &m, &err) == 0, "%s", err.message);
    const double cap_h = 0.04, cap = M_PI * cap_h * cap_h * (3 * 0.05 - cap_h) / 3;
    dt_test_report("KE density: bin 0 %.6f J/m^3 (expected %.6f), bin 1 %.6f (expected %.6f), "
                   "mean %.6f", m.kinetic_energy_density[0], e0 + e2,
                   m.kinetic_energy_density[1], e1, m.mean_kinetic_energy_density);
    dt_test_report("bulk density bin 1: %.9f kg/m^3 (expected %.9f)", m.bulk_density[1],
                   1.0 + 4.0 * cap / sphere_volume(0.05));
    double ke0 = m.kinetic_energy_density[0], ke1 = m.kinetic_energy_density[1];
    double mean = m.mean_kinetic_energy_density, rho1 = m.bulk_density[1];
    double solid = m.solid_volume[0] + m.solid_volume[1];
    int n0 = m.centre_count[0], n1 = m.centre_count[1];
    dt_bin_measures_free(&m);
    CHECK_REL(ke0, e0 + e2, 1e-14);
    CHECK_REL(ke1, e1, 1e-14);
    CHECK_REL(mean, 0.5 * (e0 + e1 + e2), 1e-14);
    CHECK(n0 == 2 && n1 == 1);
    CHECK_REL(rho1, 1.0 + 4.0 * cap / sphere_volume(0.05), 1e-12);
    CHECK_REL(solid, 2 * sphere_volume(0.1) + sphere_volume(0.05), 1e-12);

    /* no velocities: no energy */
    dt_state_view still = state;
    still.vx = still.vy = still.vz = still.wx = still.wy = still.wz = NULL;
    CHECK_MSG(dt_measure_bins(&still, &grid, &m, &err) == 0, "%s", err.message);
    double still_mean = m.mean_kinetic_energy_density;
    dt_bin_measures_free(&m);
    CHECK(still_mean == 0.0);
}

static void test_mass_below(void)
{
    const double pz[] = {0.2, 0.49, 0.5, 0.8}, zero[] = {0, 0, 0, 0};
    const double radius[] = {0.005, 0.005, 0.005, 0.005}, mass[] = {1, 2, 4, 8};
    dt_state_view state = {4, zero, zero, pz, NULL, NULL, NULL, NULL, NULL, NULL,
                           radius, mass, 0.0};
    double below = -1.0;
    dt_error err = {0};
    CHECK(dt_measure_mass_below(&state, 0.5, &below, &err) == 0);
    dt_test_report("mass below z = 0.5: %g kg (expected 3: a centre on the floor is above)",
                   below);
    CHECK(below == 3.0);
    state.mass = NULL;   /* from the density */
    state.density = 2500.0;
    CHECK(dt_measure_mass_below(&state, 0.5, &below, &err) == 0);
    CHECK_REL(below, 2 * 2500.0 * sphere_volume(0.005), 1e-15);
}

/* ---- synthetic heaps ---------------------------------------------------- */

/* A heap's surface above its floor as a function of u, the distance from its
** crest side (the wall for the top heap, the centre for the bottom one): flat
** at `height` up to `crest_end`, then a slope at `angle_deg` down to the
** floor; with `rounding` > 0 the two corners are blended by circular arcs of
** that radius (a rounded crest and toe). */
typedef struct heap_shape {
    double angle_deg, height, crest_end, rounding;   /* deg, m, m, m */
} heap_shape;

static double heap_profile(const heap_shape *h, double u)
{
    const double theta = h->angle_deg * M_PI / 180.0, slope = tan(theta);
    const double toe = h->crest_end + h->height / slope;
    const double rho = h->rounding, tangent = rho * tan(0.5 * theta);
    if (rho > 0.0) {
        double crest_centre = h->crest_end - tangent, toe_centre = toe + tangent;
        if (u >= crest_centre && u <= h->crest_end + tangent * cos(theta))
            return h->height - rho + sqrt(rho * rho - (u - crest_centre) * (u - crest_centre));
        if (u >= toe - tangent * cos(theta) && u <= toe_centre)
            return rho - sqrt(rho * rho - (u - toe_centre) * (u - toe_centre));
    }
    if (u <= h->crest_end) return h->height;
    if (u >= toe) return 0.0;
    return (toe - u) * slope;
}

/* The blend radius whose arcs take `fraction` of the slope's height at each
** end (tangent length t with t sin(theta) = fraction * height). */
static double rounding_for(double angle_deg, double height, double fraction)
{
    const double theta = angle_deg * M_PI / 180.0;
    return fraction * height / sin(theta) / tan(0.5 * theta);
}

/* Spheres on a 3 mm lattice (overlapping: a dense fill whose envelope is the
** surface offset by R) with centres under the profile, across the whole box
** width, in the slice +- R. */
static void fill_heaps(cloud *c, const dt_repose_params *p, const heap_shape shapes[2])
{
    const double R = particle_radius, step = 0.003, W = p->width;
    const double z0 = p->left_region.min[2];
    for (double x = R + 0.0007; x <= W - R; x += step) {
        int side = x < 0.5 * W ? DT_SIDE_LEFT : DT_SIDE_RIGHT;
        double from_wall = side == DT_SIDE_LEFT ? x : W - x;
        double u = p->shape == DT_HEAP_AGAINST_WALL ? from_wall : 0.5 * W - from_wall;
        double h = heap_profile(&shapes[side], u);
        for (double z = z0 + R; z <= z0 + h; z += step)
            for (double y = p->left_region.min[1] - R; y <= p->left_region.max[1] + R;
                 y += step)
                cloud_add(c, x, y, z, R);
    }
}

/* Fill, measure, and check both sides against their slopes. */
static int measure_heaps(const dt_repose_params *p, const heap_shape shapes[2],
                         dt_repose_result *result, dt_error *err)
{
    cloud c = {0};
    fill_heaps(&c, p, shapes);
    dt_state_view state = cloud_view(&c, 2500.0);
    int rc = dt_measure_repose(&state, p, result, err);
    cloud_free(&c);
    return rc;
}

static void report_side(const char *label, const dt_repose_side *s, double expected)
{
    dt_test_report("%s: %.3f deg (expected %.1f), %d edge points, r^2 %.5f, heap %.3f x %.3f m, "
                   "window z %.4f-%.4f m", label, s->angle_deg, expected, s->fit.points,
                   s->fit.r_squared, s->heap_width, s->heap_height, s->window_z_low,
                   s->window_z_high);
}

/* The heap of `angle_deg` in a top (against the wall) or bottom (centred)
** image: its height and where its crest ends. */
static heap_shape heap_for(const dt_repose_params *p, double angle_deg, double height_cap)
{
    const double crest_end = 0.04;                   /* m: flat crest */
    const double toe_limit = p->shape == DT_HEAP_AGAINST_WALL ? 0.2 : 0.21; /* m */
    double height = (toe_limit - crest_end) * tan(angle_deg * M_PI / 180.0);
    heap_shape h = {angle_deg, fmin(height, height_cap), crest_end, 0.0};
    return h;
}

/* Left and right at different slopes: each within 1 deg of its own; with
** rounded crests and toes (arcs over the lowest and highest 20 % of the
** slope, the bands the window leaves out), within 1 deg of the sharp heap's
** too. */
static void check_heap_pair(const dt_repose_params *p, double left_deg, double right_deg)
{
    heap_shape shapes[2] = {heap_for(p, left_deg, 0.15), heap_for(p, right_deg, 0.15)};
    if (p->shape == DT_HEAP_CENTRED) {   /* one heap: the same crest height */
        double h = fmin(shapes[0].height, shapes[1].height);
        shapes[0].height = shapes[1].height = h;
    }
    dt_repose_result sharp, rounded;
    dt_error err = {0};
    int rc = measure_heaps(p, shapes, &sharp, &err);
    CHECK_MSG(rc == 0, "%s", err.message);
    for (int s = 0; s < 2; s++)
        shapes[s].rounding = rounding_for(shapes[s].angle_deg, shapes[s].height, 0.2);
    rc = measure_heaps(p, shapes, &rounded, &err);
    CHECK_MSG(rc == 0, "%s", err.message);
    char label[64];
    for (int s = 0; s < 2; s++) {
        const char *side = s == DT_SIDE_LEFT ? "left" : "right";
        snprintf(label, sizeof label, "%s %s sharp", p->name, side);
        report_side(label, &sharp.sides[s], shapes[s].angle_deg);
        snprintf(label, sizeof label, "%s %s rounded", p->name, side);
        report_side(label, &rounded.sides[s], shapes[s].angle_deg);
    }
    double a[2] = {sharp.sides[0].angle_deg, sharp.sides[1].angle_deg};
    double b[2] = {rounded.sides[0].angle_deg, rounded.sides[1].angle_deg};
    double mean = sharp.mean_angle_deg;
    dt_repose_result_free(&sharp);
    dt_repose_result_free(&rounded);
    CHECK_NEAR(a[0], left_deg, 1.0);
    CHECK_NEAR(a[1], right_deg, 1.0);
    CHECK_NEAR(b[0], left_deg, 1.0);
    CHECK_NEAR(b[1], right_deg, 1.0);
    CHECK_NEAR(b[0], a[0], 1.0);
    CHECK_NEAR(b[1], a[1], 1.0);
    CHECK_NEAR(mean, 0.5 * (a[0] + a[1]), 1e-12);
}

static void test_repose_top(void)
{
    dt_repose_params p = dt_default_top_repose(1.0);
    check_heap_pair(&p, 20.0, 30.0);
    check_heap_pair(&p, 30.0, 20.0);
    check_heap_pair(&p, 45.0, 60.0);
    check_heap_pair(&p, 60.0, 45.0);
}

static void test_repose_bottom(void)
{
    dt_repose_params p = dt_default_bottom_repose(1.0);
    check_heap_pair(&p, 20.0, 30.0);
    check_heap_pair(&p, 30.0, 20.0);
    check_heap_pair(&p, 45.0, 60.0);
    check_heap_pair(&p, 60.0, 45.0);
}

static int count_char(const char *text, char ch)
{
    int n = 0;
    for (; *text; text++) n += *text == ch;
    return n;
}

/* The image as text; measuring twice gives the same bits. */
static void test_repose_render(void)
{
    dt_repose_params p = dt_default_top_repose(1.0);
    heap_shape shapes[2] = {heap_for(&p, 45.0, 0.15), heap_for(&p, 30.0, 0.15)};
    shapes[0].rounding = rounding_for(45.0, shapes[0].height, 0.15);
    dt_repose_result r, again;
    dt_error err = {0};
    CHECK_MSG(measure_heaps(&p, shapes, &r, &err) == 0, "%s", err.message);
    CHECK_MSG(measure_heaps(&p, shapes, &again, &err) == 0, "%s", err.message);
    int same = memcmp(r.sides[0].image, again.sides[0].image, 50 * 40) == 0 &&
               memcmp(&r.mean_angle_deg, &again.mean_angle_deg, sizeof(double)) == 0;
    char *left = dt_repose_render(&r.sides[DT_SIDE_LEFT]);
    char *right = dt_repose_render(&r.sides[DT_SIDE_RIGHT]);
    int edges = r.sides[0].edge_count, right_edges = r.sides[1].edge_count;
    dt_repose_result_free(&r);
    dt_repose_result_free(&again);
    CHECK(left && right);
    dt_test_report("top, left (45 deg, rounded), '#' heap, 'E' edge:\n%s", left);
    int lines = count_char(left, '\n'), e_left = count_char(left, 'E'),
        e_right = count_char(right, 'E');
    size_t length = strlen(left);
    int right_first_row_ends_in_heap = 0;
    /* the right side is drawn as in the box: its wall column is the last */
    for (const char *line = right; *line; line = strchr(line, '\n') + 1)
        if (line[49] == '#') right_first_row_ends_in_heap = 1;
    free(left);
    free(right);
    CHECK(same);
    CHECK(lines == 40 && length == 40 * 51);
    CHECK(e_left == edges && e_right == right_edges);
    CHECK(right_first_row_ends_in_heap);
}

/* ---- the draw-down set --------------------------------------------------- */

static void test_drawdown_set(void)
{
    dt_drawdown_regions r = dt_default_drawdown_regions(1.0);
    CHECK(r.bulk.counts[0] == 10 && r.bulk.counts[1] == 1 && r.bulk.counts[2] == 4);
    CHECK(r.top.bins_x == 50 && r.top.bins_z == 40 && r.bottom.bins_z == 60);
    CHECK_NEAR(r.bulk.box.min[2], 0.51, 1e-15);
    CHECK_NEAR(r.top.left_region.max[1] - r.top.left_region.min[1], 0.05, 1e-15);
    dt_drawdown_regions scaled = dt_default_drawdown_regions(2.0);
    CHECK(scaled.top.bins_x == 100 && scaled.bulk.counts[0] == 20);
    CHECK_NEAR(scaled.top.left_region.max[0], 0.5, 1e-15);

    /* a top heap at 45/60 deg and a bottom heap at 30/30 deg in one state */
    cloud c = {0};
    heap_shape top[2] = {heap_for(&r.top, 45.0, 0.15), heap_for(&r.top, 60.0, 0.15)};
    heap_shape bottom[2] = {heap_for(&r.bottom, 30.0, 0.15), heap_for(&r.bottom, 30.0, 0.15)};
    fill_heaps(&c, &r.top, top);
    int upper = c.count;
    fill_heaps(&c, &r.bottom, bottom);
    dt_state_view state = cloud_view(&c, 2500.0);
    dt_drawdown_kpis k;
    dt_error err = {0};
    int rc = dt_measure_drawdown(&state, &r, DT_KPI_ALL, &k, &err);
    int lower = c.count - upper;
    cloud_free(&c);
    CHECK_MSG(rc == 0, "%s", err.message);
    const double m = 2500.0 * sphere_volume(particle_radius);
    dt_test_report("draw-down set: mass lower %.4f kg of %.4f, top %.2f / %.2f deg, "
                   "bottom %.2f / %.2f deg", k.mass_lower, k.mass_total,
                   k.top.sides[0].angle_deg, k.top.sides[1].angle_deg,
                   k.bottom.sides[0].angle_deg, k.bottom.sides[1].angle_deg);
    double mass_lower = k.mass_lower, top_left = k.top.sides[0].angle_deg,
           bottom_right = k.bottom.sides[1].angle_deg;
    unsigned computed = k.computed;
    dt_drawdown_kpis_free(&k);
    CHECK(computed == DT_KPI_ALL);
    CHECK_REL(mass_lower, lower * m, 1e-12);
    CHECK_NEAR(top_left, 45.0, 1.0);
    CHECK_NEAR(bottom_right, 30.0, 1.0);
}

/* ---- degenerate input ----------------------------------------------------- */

static void test_error_messages(void)
{
    dt_error err = {0};
    cloud c = {0};
    dt_state_view empty = cloud_view(&c, 2500.0);
    dt_repose_params top = dt_default_top_repose(1.0);
    dt_repose_result r;
    CHECK(dt_measure_repose(&empty, &top, &r, &err) < 0);
    dt_repose_result_free(&r);
    CHECK(err.code == DT_ERR_INPUT);
    CHECK_STR(err.message, "angle of repose (top, left): no occupied bin on the floor row or "
                           "the wall column; expected a heap resting there");

    dt_repose_params bottom = dt_default_bottom_repose(1.0);
    cloud_add(&c, 0.1, 0.1, 0.2, particle_radius);   /* in the air */
    dt_state_view flying = cloud_view(&c, 2500.0);
    CHECK(dt_measure_repose(&flying, &bottom, &r, &err) < 0);
    dt_repose_result_free(&r);
    CHECK_STR(err.message, "angle of repose (bottom, left): no occupied bin on the floor row; "
                           "expected a heap resting there");

    /* one pellet on the slide: 3 rows high, one of them in the window */
    cloud_free(&c);
    cloud_add(&c, 0.05, 0.1, 0.5 + particle_radius, particle_radius);
    dt_state_view pellet = cloud_view(&c, 2500.0);
    CHECK(dt_measure_repose(&pellet, &top, &r, &err) < 0);
    dt_repose_result_free(&r);
    CHECK_STR(err.message, "angle of repose (top, left): heap has 1 edge row in the 20-80 % "
                           "window; expected at least 2");

    dt_repose_params bad = top;
    bad.window_low = 0.8;
    bad.window_high = 0.2;
    CHECK(dt_measure_repose(&pellet, &bad, &r, &err) < 0);
    dt_repose_result_free(&r);
    CHECK_STR(err.message, "angle of repose (top): window 0.8-0.2 of the heap height; "
                           "expected 0 <= low < high <= 1");
    bad = top;
    bad.bins_x = 0;
    CHECK(dt_measure_repose(&pellet, &bad, &r, &err) < 0);
    dt_repose_result_free(&r);
    CHECK_STR(err.message, "angle of repose (top): grid of 0 x 1 x 40 bins; expected at least "
                           "1 in each direction");

    dt_bin_grid zero = {{{0, 0, 0}, {1, 1, 1}}, {0, 1, 4}};
    dt_bin_measures m;
    CHECK(dt_measure_bins(&pellet, &zero, &m, &err) < 0);
    dt_bin_measures_free(&m);
    CHECK_STR(err.message, "bins: grid of 0 x 1 x 4 bins; expected at least 1 in each direction");

    dt_state_view massless = pellet;
    massless.density = 0.0;
    double mass;
    CHECK(dt_measure_mass_below(&massless, 0.5, &mass, &err) < 0);
    CHECK_STR(err.message, "mass below: state without masses and density 0 kg/m^3; expected "
                           "masses or a density > 0");
    cloud_free(&c);
}

DT_TESTS(DT_TEST(test_sphere_box_volume), DT_TEST(test_sphere_box_tiling),
         DT_TEST(test_voidage_simple_cubic), DT_TEST(test_voidage_fcc),
         DT_TEST(test_kinetic_energy_density), DT_TEST(test_mass_below),
         DT_TEST(test_repose_top), DT_TEST(test_repose_bottom), DT_TEST(test_repose_render),
         DT_TEST(test_drawdown_set), DT_TEST(test_error_messages))
