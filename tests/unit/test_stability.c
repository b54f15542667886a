/*
** The stability matrix (issue 9; reasoning for every expected outcome:
** docs/robustness.md). Each case runs through the run loop (dt_run_world)
** with the validity checks at their defaults, checked every step, and
** asserts one of three outcomes:
**
**   stable and accurate  no validity event, values within a stated
**                        tolerance of the Hertz solution
**   refused              the world is not built, with the exact message
**   detected and stopped the run fails with the named event at the named
**                        step and particle, and the last good state is
**                        snapshotted
*/
#include "demtrace/run.h"
#include "engine/validity.h"
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_EVENTS 8

/* What a run showed its output. */
typedef struct capture {
    int events;
    char kind[MAX_EVENTS][48];
    uint64_t event_step[MAX_EVENTS];
    char message[MAX_EVENTS][1200];
    bool snapshot;
    uint64_t snapshot_step;
    double peak_overlap;   /* largest overlap / smaller radius seen, particle pairs */
    int rc;
    dt_error err;
    uint64_t last_step;
    double v0, v1;         /* final x velocities, m/s */
    double z0, vz0;        /* particle 0's final z, m, and v_z, m/s */
    double w_max;          /* largest |omega| seen, rad/s */
    double vyz_max;        /* largest |v_y|, |v_z| seen, m/s */
    bool flim_branch;      /* an EEPA contact's F_min was on the F_lim branch */
} capture;

static bool on_flim_branch(const dt_world *w);

static int capture_step(void *self, const dt_world *w, dt_error *err)
{
    (void)err;
    capture *c = self;
    const dt_particles *p = &w->particles;
    for (int k = 0; k < w->pp.count; k++) {
        if (!w->pp.touching[k]) continue;
        double r = fmin(p->radius[w->pp.i[k]], p->radius[w->pp.j[k]]);
        c->peak_overlap = fmax(c->peak_overlap, w->pp.overlap[k] / r);
    }
    for (int k = 0; k < p->count; k++) {
        double s = sqrt(p->wx[k] * p->wx[k] + p->wy[k] * p->wy[k] + p->wz[k] * p->wz[k]);
        c->w_max = fmax(c->w_max, s);
        c->vyz_max = fmax(c->vyz_max, fmax(fabs(p->vy[k]), fabs(p->vz[k])));
    }
    c->flim_branch |= on_flim_branch(w);
    return 0;
}

static int capture_event(void *self, const dt_world *w, const char *kind, const char *message,
                         dt_error *err)
{
    (void)err;
    capture *c = self;
    if (c->events == MAX_EVENTS) return 0;
    snprintf(c->kind[c->events], sizeof c->kind[0], "%s", kind);
    snprintf(c->message[c->events], sizeof c->message[0], "%s", message);
    c->event_step[c->events++] = w->step;
    return 0;
}

static int capture_snapshot(void *self, const dt_world *w, dt_error *err)
{
    (void)err;
    capture *c = self;
    c->snapshot = true;
    c->snapshot_step = w->step;
    return 0;
}

/* Runs the scene to its end with `threads` workers. */
static int run_threads(dt_scene *scene, int threads, capture *c)
{
    memset(c, 0, sizeof *c);
    dt_run_options options = dt_default_run_options();
    options.threads = threads;
    dt_world *w = dt_world_create(scene, &options, &c->err);
    if (!w) return -1;
    dt_output out = {.self = c, .step = capture_step, .event = capture_event,
                     .snapshot = capture_snapshot};
    dt_run_identity id = {.scene = scene, .options = options, .command_line = "test"};
    dt_run_control control = {.quiet = true};
    c->rc = dt_run_world(w, &id, &out, &control, &c->err);
    c->last_step = w->step;
    c->v0 = w->particles.vx[0];
    c->v1 = w->particles.count > 1 ? w->particles.vx[1] : 0.0;
    c->z0 = w->particles.pz[0];
    c->vz0 = w->particles.vz[0];
    dt_world_destroy(w);
    return 0;
}

/* Runs the scene to its end; the world's creation must succeed. */
static int run_scene(dt_scene *scene, capture *c)
{
    return run_threads(scene, 1, c);
}

/* The event of that kind, or -1. */
static int find_event(const capture *c, const char *kind)
{
    for (int k = 0; k < c->events; k++)
        if (strcmp(c->kind[k], kind) == 0) return k;
    return -1;
}

static int validity_events(const capture *c)
{
    int n = 0;
    for (int k = 0; k < c->events; k++) n += strcmp(c->kind[k], "time_step_warning") != 0;
    return n;
}

/* Scene A with the defaults of the checks, checked at every step. */
static void scene_a(dt_scene *scene, const collision_setup *setup)
{
    collision_scene(scene, setup);
    scene->validity = dt_default_validity();
    scene->validity.every = 1;
}

/* Hertz: peak overlap and contact duration of scene A's spheres at 2 m/s. */
static void hertz_solution(double shear_modulus, double *peak, double *duration)
{
    double nu = 0.3, E = 2.0 * shear_modulus * (1.0 + nu);
    double e_star = E / (2.0 * (1.0 - nu * nu));
    double m_star = 1000.0 * 4.0 / 3.0 * M_PI * 0.125 / 2.0, r_star = 0.25, v = 2.0;
    *peak = pow(15.0 * m_star * v * v / (16.0 * e_star * sqrt(r_star)), 0.4);
    double integral = 0.4 * tgamma(0.4) * tgamma(0.5) / tgamma(0.9);
    *duration = 2.0 * integral * *peak / v;
}

/* ---- restitution 0.01 and 1.0 ------------------------------------------ */

static void restitution_extremes(void)
{
    /* realized values: the reference integration of test_collision.c (the
    ** unclamped law rebounds at e; dt = 5e-5 s costs 1 % at e = 0.01; the
    ** clamp raises e = 0.01 to 0.1729) */
    const struct { double e; dt_convention convention; bool clamp; double realized, tol; } cases[] = {
        {1.0, DT_CONVENTION_EDEM, false, 1.0, 1e-6},
        {1.0, DT_CONVENTION_LIGGGHTS, false, 1.0, 1e-6},
        {0.01, DT_CONVENTION_EDEM, false, 0.0100, 0.0105},
        {0.01, DT_CONVENTION_LIGGGHTS, false, 0.0100, 0.0105},
        {0.01, DT_CONVENTION_EDEM, true, 0.172881, 2e-3},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        collision_setup s = collision_defaults();
        s.restitution = cases[k].e;
        s.convention = cases[k].convention;
        s.clamp_normal_force = cases[k].clamp;
        dt_scene scene;
        scene_a(&scene, &s);
        scene.duration = 0.5;  /* the damped contacts end late */
        capture c;
        CHECK(run_scene(&scene, &c) == 0);
        dt_scene_free(&scene);
        double realized = 0.5 * (fabs(c.v0) + fabs(c.v1));
        dt_test_report("e = %.2f, %s%s: realized %.6f, events %d", cases[k].e,
                       dt_convention_name(cases[k].convention), cases[k].clamp ? ", clamped" : "", realized,
                       c.events);
        CHECK(c.rc == 0);
        CHECK_MSG(c.events == 0, "unexpected event %s: %s", c.kind[0], c.message[0]);
        CHECK_REL(realized, cases[k].realized, cases[k].tol);
    }
}

/* ---- G 0.5 MPa .. 100 GPa x dt 0.1, 0.3, 0.9, 1.5 of the Rayleigh step --- */

static const double moduli[] = {0.5e6, 5e6, 100e6, 10e9, 100e9};
#define MODULI (int)(sizeof moduli / sizeof moduli[0])

/* Scene A, e = 1, at G and dt = fraction x the Rayleigh step, run for three
** contact durations. */
static void stiffness_scene(dt_scene *scene, double shear_modulus, double fraction, bool allow)
{
    collision_setup s = collision_defaults();
    s.shear_modulus = shear_modulus;
    scene_a(scene, &s);
    double peak, duration;
    hertz_solution(shear_modulus, &peak, &duration);
    scene->time_step = fraction * dt_rayleigh_time_step(0.5, 1000.0, shear_modulus, 0.3);
    scene->duration = 1e-4 + 3.0 * duration;
    scene->allow_large_time_step = allow;
}

/* One row of the matrix: what must happen. */
typedef struct step_case {
    double modulus, fraction;   /* Pa; dt / Rayleigh step */
    const char *stop;           /* the event that stops the run, or NULL: it completes */
    uint64_t stop_step;
    bool overlap_warning;       /* delta_max / R = 0.19 at 0.5 MPa: beyond small strain */
    double rebound_tol, peak_tol;  /* relative, vs 1 m/s and Hertz's delta_max */
} step_case;

/* Measured outcomes, asserted (reasoning: docs/robustness.md). dt / contact
** duration = fraction x T_R / t_c, and T_R / t_c ~ G^(-1/10) is 0.44 at
** 5 MPa: the Rayleigh fraction alone does not fix the accuracy of a binary
** impact. Rows of 1.5 run with allow_large_time_step; without it they are
** refused (time_step_matrix_refuses_above_rayleigh). */
static const step_case step_cases[] = {
    {0.5e6, 0.1, NULL, 0, true, 3e-4, 2e-3},   {5e6, 0.1, NULL, 0, false, 3e-4, 2e-3},
    {100e6, 0.1, NULL, 0, false, 3e-4, 2e-3},  {10e9, 0.1, NULL, 0, false, 3e-4, 2e-3},
    {100e9, 0.1, NULL, 0, false, 3e-4, 2e-3},
    {0.5e6, 0.3, NULL, 0, true, 6e-3, 2e-2},   {5e6, 0.3, NULL, 0, false, 6e-3, 2e-2},
    {100e6, 0.3, NULL, 0, false, 6e-3, 2e-2},  {10e9, 0.3, NULL, 0, false, 6e-3, 2e-2},
    {100e9, 0.3, NULL, 0, false, 6e-3, 2e-2},
    {0.5e6, 0.9, "energy_growth", 2, true, 0, 0},
    {5e6, 0.9, NULL, 0, false, 0.04, 0.15},   {100e6, 0.9, NULL, 0, false, 0.04, 0.15},
    {10e9, 0.9, NULL, 0, false, 0.04, 0.15},  {100e9, 0.9, NULL, 0, false, 0.04, 0.15},
    {0.5e6, 1.5, "energy_growth", 1, false, 0, 0}, {5e6, 1.5, "energy_growth", 1, false, 0, 0},
    {100e6, 1.5, "energy_growth", 2, false, 0, 0},
    {10e9, 1.5, NULL, 0, false, 0.03, 0.04},  {100e9, 1.5, NULL, 0, false, 0.03, 0.04},
};

static void time_step_matrix(void)
{
    for (size_t k = 0; k < sizeof step_cases / sizeof step_cases[0]; k++) {
        const step_case *sc = &step_cases[k];
        dt_scene scene;
        stiffness_scene(&scene, sc->modulus, sc->fraction, sc->fraction > 1.0);
        capture c;
        int made = run_scene(&scene, &c);
        dt_scene_free(&scene);
        CHECK_MSG(made == 0, "G %g, %g x Rayleigh: %s", sc->modulus, sc->fraction, c.err.message);
        double peak, duration;
        hertz_solution(sc->modulus, &peak, &duration);
        double rebound = -c.v0, peak_ratio = c.peak_overlap * 0.5 / peak;
        dt_test_report("G %-6.3g dt %.1f x Rayleigh: %s, rebound %.6f m/s, peak overlap / Hertz %.5f",
                       sc->modulus, sc->fraction, c.rc ? c.err.message : "completed", rebound, peak_ratio);
        /* above 0.3 of the Rayleigh step the run says so first */
        CHECK((find_event(&c, "time_step_warning") == 0) == (sc->fraction > 0.3));
        CHECK((find_event(&c, "overlap_warning") >= 0) == sc->overlap_warning);
        if (sc->stop) {
            int e = find_event(&c, sc->stop);
            CHECK(c.rc == -1 && c.err.code == DT_ERR_NUMERIC);
            CHECK_MSG(e == c.events - 1, "expected the run to end with %s", sc->stop);
            CHECK(c.event_step[e] == sc->stop_step && c.last_step == sc->stop_step);
            CHECK(c.snapshot && c.snapshot_step == sc->stop_step - 1);
            continue;
        }
        CHECK(c.rc == 0);
        CHECK(validity_events(&c) == (sc->overlap_warning ? 1 : 0));
        CHECK_NEAR(rebound, 1.0, sc->rebound_tol);
        CHECK_NEAR(c.v1, 1.0, sc->rebound_tol);
        CHECK_NEAR(peak_ratio, 1.0, sc->peak_tol);
    }
}

/* Without allow_large_time_step a step above the Rayleigh step is refused
** when the world is built, at every stiffness. */
static void time_step_matrix_refuses_above_rayleigh(void)
{
    for (int g = 0; g < MODULI; g++) {
        dt_scene scene;
        stiffness_scene(&scene, moduli[g], 1.5, false);
        dt_error err = {0};
        dt_world *w = dt_world_create(&scene, NULL, &err);
        double rayleigh = dt_rayleigh_time_step(0.5, 1000.0, moduli[g], 0.3);
        char expected[512];
        snprintf(expected, sizeof expected,
                 "scene: time_step: %.6g s is 1.5 times the Rayleigh time step %.6g s; "
                 "expected at most %.6g s (or set allow_large_time_step to run anyway)",
                 scene.time_step, rayleigh, rayleigh);
        dt_world_destroy(w);
        dt_scene_free(&scene);
        CHECK(w == NULL);
        CHECK(err.code == DT_ERR_TIME_STEP);
        CHECK_STR(err.message, expected);
    }
}

/* ---- EEPA: lambda_p 0 and 0.95, the F_lim branch, m != chi ------------ */

/* Scene A under EEPA, e = 1 (no damping), F_0 = 0, gamma* = 1e6 J/m^2. */
static void eepa_scene(dt_scene *scene, double lambda, double m, double chi)
{
    collision_setup s = collision_defaults();
    s.model = DT_MODEL_EEPA;
    s.eepa = ore_eepa(0.0);
    s.eepa.plasticity_ratio = lambda;
    s.eepa.loading_exponent = m;
    s.eepa.adhesion_exponent = chi;
    s.eepa.surface_energy = 1e6;
    scene_a(scene, &s);
    scene->duration = 0.5;
}

/* Whether contact 0's adhesion branch is the F_lim one: F_min = (F_0 + F_lim) / 2
** with F_lim = F_0 - k_2 delta_e^m (models.md, EEPA). */
static bool on_flim_branch(const dt_world *w)
{
    if (!w->pp.eepa || w->pp.count == 0 || !w->pp.touching[0]) return false;
    const dt_pair_params *pp = &w->params[0];
    const dt_eepa_state *st = &w->pp.eepa[0];
    double k1 = 4.0 / 3.0 * pp->e_star * sqrt(0.25), k2 = k1 / (1.0 - pp->eepa_lambda);
    double f_lim = pp->eepa_f0 - k2 * pow(st->delta_e, pp->eepa_m);
    return st->delta_e > 0 && fabs(st->f_min - 0.5 * (pp->eepa_f0 + f_lim)) <= 1e-9 * fabs(f_lim);
}

static void eepa_extremes(void)
{
    /* lambda_p = 0: delta_e = 0, so F_min = F_0 and the contact is Hertz
    ** whatever gamma* and chi: e = 1 rebounds at 1 m/s */
    dt_scene scene;
    eepa_scene(&scene, 0.0, 1.5, 1.2);
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    dt_test_report("EEPA lambda_p 0, chi 1.2: rebound %.9f m/s, events %d", -c.v0, c.events);
    CHECK(c.rc == 0 && c.events == 0);
    CHECK_NEAR(-c.v0, 1.0, 1e-6);
    CHECK(!c.flim_branch);

    /* lambda_p = 0.95 (k_2 = 20 k_1), m = 1.3, chi = 1.7: the plastic contact
    ** keeps almost nothing elastic, gamma* puts F_min on F_lim, and the spheres
    ** stay stuck: finite, no energy made, no event */
    eepa_scene(&scene, 0.95, 1.3, 1.7);
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    dt_test_report("EEPA lambda_p 0.95, m 1.3, chi 1.7: final v %.6g / %.6g m/s, F_lim branch %d, events %d",
                   c.v0, c.v1, c.flim_branch, c.events);
    CHECK(c.rc == 0);
    CHECK_MSG(c.events == 0, "unexpected %s: %s", c.kind[0], c.message[0]);
    CHECK(c.flim_branch);
    /* recorded: they part at 0.137 m/s (an elastic recovery of ~2 %) */
    CHECK(c.v1 == -c.v0);
    CHECK_REL(c.v1, 0.137161, 1e-4);
}

/* ---- exactly head-on: no tangent direction ------------------------------- */

static void head_on_without_tangent(void)
{
    /* scene A with rotation free, friction and rolling resistance: the
    ** relative velocity has no tangential part, so no tangential or rolling
    ** force may appear (no 0/0 direction) */
    collision_setup s = collision_defaults();
    s.friction = 0.5;
    dt_scene scene;
    scene_a(&scene, &s);
    scene.interactions[0].has_rolling = true;
    scene.interactions[0].rolling_friction = 0.1;
    for (int k = 0; k < 2; k++) scene.particles[k].fixed_rotation = false;
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    dt_test_report("head-on, free rotation: rebound %.9f, max |omega| %g, max |v_y|,|v_z| %g", -c.v0,
                   c.w_max, c.vyz_max);
    CHECK(c.rc == 0 && c.events == 0);
    CHECK(c.w_max == 0.0 && c.vyz_max == 0.0);
    CHECK_NEAR(-c.v0, 1.0, 1e-6);

    /* scene C's sphere dropped straight onto its plane, no tilt */
    rolling_scene(&scene, 0.1, 0.0, 1e9, DT_INTEGRATOR_VELOCITY_VERLET);
    scene.validity = dt_default_validity();
    scene.validity.every = 1;
    scene.duration = 0.2;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    dt_test_report("dropped on the plane: max |omega| %g, events %d", c.w_max, c.events);
    CHECK(c.rc == 0 && c.events == 0);
    CHECK(c.w_max == 0.0);
}

/* ---- a sphere exactly on a cell boundary --------------------------------- */

static double hertz_force(double e_star, double r_star, double overlap)
{
    return 4.0 / 3.0 * e_star * sqrt(r_star * overlap) * overlap;
}

static void sphere_on_cell_boundary(void)
{
    /* cell = 2 R + skin = 1.25 m from the lowest centre (x = 0, particle 3):
    ** particle 1 sits exactly on the boundary x = 1.25 and touches particle
    ** 0 (cell 0) and particle 2 (cell 1), 1/32 m deep each (every number
    ** here is exact in binary) */
    collision_setup s = collision_defaults();
    dt_scene scene;
    scene_a(&scene, &s);
    scene.skin = 0.25;
    free(scene.particles);
    scene.particle_count = 4;
    scene.particles = calloc(4, sizeof *scene.particles);
    const double x[4][3] = {{0.28125, 0, 0}, {1.25, 0, 0}, {2.21875, 0, 0}, {0, 3.75, 0}};
    for (int k = 0; k < 4; k++) {
        memcpy(scene.particles[k].position, x[k], sizeof x[k]);
        scene.particles[k].radius = 0.5;
        scene.particles[k].fixed_rotation = true;
    }
    dt_error err = {0};
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w, "%s", err.message);
    CHECK(w->grid.cell_size == 1.25 && w->grid.origin[0] == 0.0);
    CHECK(w->grid.particle_cell[1] != w->grid.particle_cell[0]);
    double e_star = 2.0 * 5e6 * 1.3 / (2.0 * (1.0 - 0.09));
    int live = 0;
    for (int k = 0; k < w->pp.count; k++) {
        if (!w->pp.touching[k]) continue;
        live++;
        CHECK(w->pp.i[k] == 0 || w->pp.i[k] == 1);
        CHECK(w->pp.j[k] == w->pp.i[k] + 1);
        CHECK(w->pp.overlap[k] == 0.03125);
        CHECK_REL(w->pp.fn_elastic[k], hertz_force(e_star, 0.25, w->pp.overlap[k]), 1e-14);
    }
    CHECK(live == 2);
    dt_world_destroy(w);
    capture c;
    scene.duration = 0.05;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    CHECK(c.rc == 0 && c.events == 0);
    /* symmetric push on particle 1: it stays where it is, up to the rounding
    ** of its neighbours' positions (different magnitudes) */
    dt_test_report("particle 1 after 0.05 s: v_x %.3g m/s", c.v1);
    CHECK(fabs(c.v1) < 1e-12);
}

/* ---- a sphere on a plate's edge and corner ------------------------------- */

/* One sphere (R 0.1 m, G 5 MPa) at `position` near a 1 x 1 m plate in z = 0. */
static void plate_scene(dt_scene *scene, const double position[3])
{
    collision_setup s = collision_defaults();
    scene_a(scene, &s);
    scene->particle_count = 1;
    scene->particles[0].radius = 0.1;
    memcpy(scene->particles[0].position, position, 3 * sizeof(double));
    scene->particles[0].velocity[0] = 0.0;
    scene->skin = 0.01;
    scene->duration = 0.01;
    dt_wall_def *plate = single_wall_at_z0(scene, "plate", DT_WALL_RECTANGLE);
    plate->half_u = plate->half_v = 0.5;
}

static void sphere_on_plate_edge_and_corner(void)
{
    double e_star = 2.0 * 5e6 * 1.3 / (2.0 * (1.0 - 0.09));
    /* centre 0.05 m beyond the edge x = 0.5 and 0.05 m above; beyond the
    ** corner (0.5, 0.5) the same along both axes: the force points from the
    ** edge / corner to the centre, with Hertz's magnitude for R* = R */
    const struct { double x[3]; double n[3]; } cases[] = {
        {{0.55, 0.0, 0.05}, {M_SQRT1_2, 0.0, M_SQRT1_2}},
        {{0.55, 0.55, 0.05}, {1 / sqrt(3.0), 1 / sqrt(3.0), 1 / sqrt(3.0)}},
    };
    for (int k = 0; k < 2; k++) {
        dt_scene scene;
        plate_scene(&scene, cases[k].x);
        dt_error err = {0};
        dt_world *w = dt_world_create(&scene, NULL, &err);
        CHECK_MSG(w, "%s", err.message);
        CHECK(w->pw.count == 1 && w->pw.touching[0]);
        double distance = 0.05 * sqrt(k == 0 ? 2.0 : 3.0);
        CHECK_NEAR(w->pw.overlap[0], 0.1 - distance, 1e-15);
        double f = hertz_force(e_star, 0.1, 0.1 - distance);
        CHECK_REL(w->pw.fn_elastic[0], f, 1e-13);
        for (int c = 0; c < 3; c++) CHECK_NEAR(w->pw.force[c], f * cases[k].n[c], 1e-12 * f);
        dt_world_destroy(w);
        dt_scene_free(&scene);
    }
    /* a centre exactly on the edge line: the plate's -normal is the contact
    ** normal and the overlap is the whole radius, twice the stop level: the
    ** initial state's check stops the run before its first step (so there
    ** is no last good state to rebuild) */
    dt_scene scene;
    plate_scene(&scene, (const double[3]){0.5, 0.0, 0.0});
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    int e = find_event(&c, "overlap");
    dt_test_report("centre on the edge: %s", e >= 0 ? c.message[e] : "no event");
    CHECK(c.rc == -1 && e == 0 && c.events == 1 && c.event_step[e] == 0 && c.last_step == 0);
    CHECK_STR(c.message[e], "step 0 (t = 0 s): particle 0 and wall 0 (plate) overlap by 0.1 m, 1 of the smaller "
                            "radius 0.1 m (stop above 0.5)");
    CHECK(!c.snapshot);
}

/* ---- impacts fast enough to tunnel --------------------------------------- */

/* A sphere R 0.01 m at 500 m/s towards a plate 2.02 m ahead, dt 1e-4 s: it
** moves 0.05 m a step, more than its diameter, and goes from 0.02 m above
** the plate to 0.03 m below it: the plate is never seen. */
static void tunnelling_scene(dt_scene *scene)
{
    plate_scene(scene, (const double[3]){0.0, 0.0, 2.02});
    scene->particles[0].radius = 0.01;
    scene->particles[0].velocity[2] = -500.0;
    scene->skin = 0.001;
    scene->time_step = 1e-4;
    scene->duration = 0.01;
}

static void fast_impact_tunnels_unless_stopped(void)
{
    /* what the check prevents: with it off the sphere passes the plate */
    dt_scene scene;
    tunnelling_scene(&scene);
    scene.validity.limits[DT_CHECK_MOTION] = (dt_check_limits){0, 0};
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    dt_test_report("checks off: final z %.6g m, v_z %.9g m/s", c.z0, c.vz0);
    CHECK(c.rc == 0 && c.events == 0);
    CHECK(c.vz0 == -500.0 && c.z0 < -2.9);

    /* the defaults (checked every 20 steps) stop it at step 20, 1 m before
    ** the plate: 0.05 m a step is 50 skins */
    tunnelling_scene(&scene);
    scene.validity.every = dt_default_validity().every;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    int e = find_event(&c, "step_motion");
    dt_test_report("fast impact: %s", e >= 0 ? c.message[e] : "no event");
    CHECK(c.rc == -1 && e == c.events - 1 && c.event_step[e] == 20 && c.last_step == 20);
    CHECK(strstr(c.message[e], "particle 0 moves 0.05 m per step (speed 500 m/s x time step 0.0001 s), "
                               "50 of the neighbour skin 0.001 m") != NULL);
    CHECK(c.snapshot && c.snapshot_step == 0);
}

/* ---- detected and stopped: non-finite values, leaving the domain -------- */

static void non_finite_state_stops(void)
{
    collision_setup s = collision_defaults();
    dt_scene scene;
    scene_a(&scene, &s);
    scene.particles[1].position[0] = 10.0;  /* alone: the NaN stays its own */
    scene.particles[1].velocity[1] = NAN;
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    int e = find_event(&c, "blow_up");
    CHECK(c.rc == -1 && e == c.events - 1 && c.event_step[e] == 1);
    CHECK(strstr(c.message[e], "particle 1 has a non-finite position or velocity") != NULL);
    CHECK(strstr(c.message[e], "; last good state: step 0 (snapshot in the trace)") != NULL);
    CHECK(c.snapshot && c.snapshot_step == 0);
}

/* Two stiff spheres (100 GPa) made 0.2 m deep into each other: the stored
** energy (counted, so no energy event) throws them apart at ~1.5 km/s; the
** box is x in [-0.5, 1.3] with a 1.8 m margin. */
static void exploding_pair(dt_scene *scene)
{
    collision_setup s = collision_defaults();
    s.shear_modulus = 100e9;
    scene_a(scene, &s);
    scene->particles[1].position[0] = 0.8;
    for (int k = 0; k < 2; k++) scene->particles[k].velocity[0] = 0.0;
    scene->time_step = 1e-5;
    scene->duration = 0.01;
}

static void explosion_leaves_the_domain(void)
{
    dt_scene scene;
    exploding_pair(&scene);
    capture c;
    CHECK(run_scene(&scene, &c) == 0);
    dt_scene_free(&scene);
    for (int k = 0; k < c.events; k++) dt_test_report("%s @%llu: %.200s", c.kind[k],
                                                      (unsigned long long)c.event_step[k], c.message[k]);
    /* the setup error is reported in the initial state */
    CHECK(find_event(&c, "overlap_warning") == 0 && c.event_step[0] == 0);
    CHECK_STR(c.message[0], "step 0 (t = 0 s): particles 0 and 1 overlap by 0.2 m, 0.4 of the smaller radius 0.5 m "
                            "(warn above 0.1)");
    CHECK(find_event(&c, "energy_growth") < 0 && find_event(&c, "energy_growth_warning") < 0);
    int e = find_event(&c, "domain");
    CHECK(c.rc == -1 && e == c.events - 1);
    CHECK(c.snapshot && c.snapshot_step == c.event_step[e] - 1);
}

/* The findings read the state serially in id order: the same events, to
** the byte, for any thread count. */
static void findings_independent_of_threads(void)
{
    dt_scene scene;
    exploding_pair(&scene);
    static capture one, three;
    CHECK(run_threads(&scene, 1, &one) == 0 && run_threads(&scene, 3, &three) == 0);
    dt_scene_free(&scene);
    CHECK(one.events == 2 && three.events == one.events);
    for (int k = 0; k < one.events; k++) {
        CHECK_STR(three.kind[k], one.kind[k]);
        CHECK_STR(three.message[k], one.message[k]);
        CHECK(three.event_step[k] == one.event_step[k]);
    }
}

DT_TESTS(DT_TEST(restitution_extremes), DT_TEST(time_step_matrix),
         DT_TEST(time_step_matrix_refuses_above_rayleigh), DT_TEST(eepa_extremes),
         DT_TEST(head_on_without_tangent), DT_TEST(sphere_on_cell_boundary),
         DT_TEST(sphere_on_plate_edge_and_corner), DT_TEST(fast_impact_tunnels_unless_stopped),
         DT_TEST(non_finite_state_stops), DT_TEST(explosion_leaves_the_domain),
         DT_TEST(findings_independent_of_threads))
