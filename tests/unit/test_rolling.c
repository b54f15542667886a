/*
** Scene C: a sphere rolling on a plane tilted by 10 degrees, against the
** rigid-body solution d(omega)/dt = (5/7)(g/R)(sin(theta) - mu_r cos(theta))
** while mu_r < tan(theta), and no rotation otherwise.
*/
#include "engine/contact_gather.h"
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"

#include <math.h>

typedef struct rolling_result {
    double omega_y;        /* rad/s, 0.5 s after the tilt */
    double max_abs_omega;  /* over the last 0.1 s */
    double mean_moment;    /* |M| averaged over the last 0.1 s, N m */
    double mass;
} rolling_result;

static int run_rolling(double mu_r, dt_integrator_kind integrator, rolling_result *out)
{
    dt_scene scene;
    rolling_scene(&scene, mu_r, 10.0, 0.3, integrator);
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    if (!w) { printf("  %s\n", err.message); return -1; }
    int steps = (int)llround(0.8 / scene.time_step);
    int window = (int)llround(0.1 / scene.time_step);
    *out = (rolling_result){0};
    for (int s = 0; s < steps; s++) {
        if (dt_world_step(w, &err)) { printf("  %s\n", err.message); return -1; }
        if (s >= steps - window) {
            double wy = fabs(w->particles.wy[0]);
            if (wy > out->max_abs_omega) out->max_abs_omega = wy;
            if (w->pw.count && w->pw.touching[0]) {
                const double *M = &w->pw.rolling[0];
                out->mean_moment += sqrt(M[0] * M[0] + M[1] * M[1] + M[2] * M[2]) / window;
            }
        }
    }
    out->omega_y = w->particles.wy[0];
    out->mass = w->particles.mass[0];
    dt_world_destroy(w);
    dt_scene_free(&scene);
    return 0;
}

static double rigid_body_omega(double mu_r)
{
    double theta = 10.0 * M_PI / 180.0;
    return (5.0 / 7.0) * (9.81 / 0.005) * (sin(theta) - mu_r * cos(theta)) * 0.5;
}

static void check_rolls(double mu_r)
{
    const dt_integrator_kind integrators[] = {DT_INTEGRATOR_SYMPLECTIC_EULER, DT_INTEGRATOR_VELOCITY_VERLET};
    for (int k = 0; k < 2; k++) {
        rolling_result r;
        CHECK(run_rolling(mu_r, integrators[k], &r) == 0);
        double expected = rigid_body_omega(mu_r);
        dt_test_report("mu_r %.1f, %s: omega %.6f deg/s, rigid body %.6f deg/s (off %.3f %%)", mu_r,
                       dt_integrator_name(integrators[k]), r.omega_y * 180 / M_PI, expected * 180 / M_PI,
                       100 * (r.omega_y / expected - 1));
        CHECK_REL(r.omega_y, expected, 0.01);
    }
}

static void rolls_without_resistance(void) { check_rolls(0.0); }
static void rolls_with_resistance_below_tan_theta(void) { check_rolls(0.1); }

/* mu_r = 0.2 > tan(10 deg) = 0.176: the rolling moment holds the sphere; it
** balances the friction torque m g sin(theta) (R - delta/2). */
static void held_when_resistance_exceeds_tan_theta(void)
{
    rolling_result r;
    CHECK(run_rolling(0.2, DT_INTEGRATOR_VELOCITY_VERLET, &r) == 0);
    double torque = r.mass * 9.81 * sin(10.0 * M_PI / 180.0) * 0.005;
    dt_test_report("max |omega| over the last 0.1 s: %.3g deg/s; mean |M| %.6g N m, m g sin(theta) R %.6g N m "
                   "(off %.3f %%)", r.max_abs_omega * 180 / M_PI, r.mean_moment, torque,
                   100 * (r.mean_moment / torque - 1));
    CHECK(r.max_abs_omega * 180 / M_PI < 1.0);
    CHECK_REL(r.mean_moment, torque, 0.01);
}

/* A plane sliding under a resting sphere at u = 0.1 m/s along x (a
** conveyor): friction accelerates the sphere and spins it until its contact
** point moves with the plane, v - omega_y R = u. With the friction's
** impulse J, m v = J and I omega_y = -J R, so for a solid sphere
** (I = 2/5 m R^2) v = 2/7 u and omega_y R = -5/7 u: the rigid-body answer,
** whatever mu_s and the contact's stiffness. */
static void moving_plane_drags_a_resting_sphere(void)
{
    dt_scene scene;
    rolling_scene(&scene, 0.0, 0.0, 1e9, DT_INTEGRATOR_VELOCITY_VERLET);
    scene.interactions[0].friction = 0.5;
    /* at rest at its equilibrium overlap (m g = (4/3) E* sqrt(R) d^(3/2)) */
    double r = 0.005, m = 3900.0 * 4.0 / 3.0 * M_PI * r * r * r, e_star = 2.5e8 / (1.0 - 0.25 * 0.25);
    scene.particles[0].position[2] = r - pow(3.0 * m * 9.81 / (4.0 * e_star * sqrt(r)), 2.0 / 3.0);
    const double u = 0.1;
    scene.walls[0].motion_count = 1;
    scene.walls[0].motion[0] = (dt_motion_segment){0.0, 1e9, {u, 0.0, 0.0}};
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w != NULL, "%s", w ? "" : err.message);
    for (int k = 0; k < 3000; k++) CHECK(dt_world_step(w, &err) == 0);  /* 30 ms: slip ends after 6 */
    double v = w->particles.vx[0], omega = w->particles.wy[0];
    dt_test_report("after 30 ms on a plane at %.2f m/s: v_x %.6f m/s (2/7 u = %.6f), omega_y R %.6f m/s "
                   "(-5/7 u = %.6f)", u, v, 2.0 / 7.0 * u, omega * r, -5.0 / 7.0 * u);
    CHECK_REL(v, 2.0 / 7.0 * u, 0.01);
    CHECK_REL(omega * r, -5.0 / 7.0 * u, 0.01);
    dt_world_destroy(w);
    dt_scene_free(&scene);
}

/* The bending rate a wall contact hands the rolling law: w itself, or
** with scaled_wall_rolling (the liggghts convention) LIGGGHTS' rate at the
** contact point, w (R - delta/2) / (R - delta). A sphere 10 um into the
** plane, spinning at 2 rad/s about y. */
static dt_contact_batch wall_lane;

/* 0 and the lane's y rate and overlap, or -1 when the world or its lane
** is not what the test sets up (the lane's x and z rates must be 0). */
static int wall_bending_rate(dt_convention convention, dt_rule_choice scaled, double *rate, double *overlap)
{
    dt_scene scene;
    rolling_scene(&scene, 0.1, 0.0, 1e9, DT_INTEGRATOR_VELOCITY_VERLET);
    scene.convention = convention;
    scene.particles[0].position[2] = 0.005 - 1e-5;
    scene.particles[0].angular_velocity[1] = 2.0;
    scene.convention_rules.scaled_wall_rolling = scaled;
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    int rc = -1;
    if (!w) printf("  %s\n", err.message);
    if (w) {
        dt_row_particle a = dt_load_row_particle(w, 0);
        wall_lane.count = 0;
        if (w->pw.count == 1 && dt_gather_wall(w, &a, 0, true, &wall_lane) && wall_lane.wx[0] == 0.0 &&
            wall_lane.wz[0] == 0.0) {
            *rate = wall_lane.wy[0];
            *overlap = wall_lane.overlap[0];
            rc = 0;
        }
        dt_world_destroy(w);
    }
    dt_scene_free(&scene);
    return rc;
}

static void scaled_wall_rolling_bends_at_the_contact_point(void)
{
    double plain, off, scaled, liggghts, liggghts_off, overlap, unused, r = 0.005;
    CHECK(wall_bending_rate(DT_CONVENTION_EDEM, DT_RULE_OF_CONVENTION, &plain, &overlap) == 0);
    CHECK(wall_bending_rate(DT_CONVENTION_EDEM, DT_RULE_OFF, &off, &unused) == 0);
    CHECK(wall_bending_rate(DT_CONVENTION_EDEM, DT_RULE_ON, &scaled, &unused) == 0);
    CHECK(wall_bending_rate(DT_CONVENTION_LIGGGHTS, DT_RULE_OF_CONVENTION, &liggghts, &unused) == 0);
    CHECK(wall_bending_rate(DT_CONVENTION_LIGGGHTS, DT_RULE_OFF, &liggghts_off, &unused) == 0);
    /* LIGGGHTS' bits: cr * omega * rinv, cr = R - delta/2, rinv = 1 / (R - delta) */
    double expected = (r - 0.5 * overlap) * 2.0 * (1.0 / (r - overlap));
    dt_test_report("overlap %.3g m: bending rate %.17g rad/s, scaled %.17g (w (R - d/2)/(R - d) = %.17g)",
                   overlap, plain, scaled, expected);
    CHECK(plain == 2.0 && off == 2.0 && liggghts_off == 2.0);  /* edem, and either with the rule off */
    CHECK_REL(overlap, 1e-5, 1e-9);
    CHECK(scaled == expected && liggghts == expected);         /* the rule on, and liggghts' own */
    CHECK_REL(scaled, 2.0 * (1.0 + 0.5 * overlap / (r - overlap)), 1e-15);
}

DT_TESTS(DT_TEST(rolls_without_resistance), DT_TEST(rolls_with_resistance_below_tan_theta),
         DT_TEST(held_when_resistance_exceeds_tan_theta), DT_TEST(moving_plane_drags_a_resting_sphere),
         DT_TEST(scaled_wall_rolling_bends_at_the_contact_point))
