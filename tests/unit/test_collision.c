/*
** Scenes A and B at the contact level against the Hertz solution: peak
** overlap, contact duration, rebound speed (energy conservation at e = 1),
** realized restitution, stiffness ordering, and the oblique collision's
** tangential force.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"

#include <math.h>

typedef struct collision_result {
    double peak_overlap;     /* m */
    double duration;         /* s, zero crossings interpolated linearly */
    double rebound_speed[2]; /* |v_x| of each sphere after separation, m/s */
    double peak_tangential;  /* max |S|, N */
    double first_contact_force; /* elastic normal force at the first contact step, N */
    double peak_friction_use;   /* max |F_t| / (mu_s |F_n|), F_n with damping */
    int steps;
} collision_result;

/* Normal overlap along the line of centres (scene A) or from the distance
** (scene B). */
static double overlap_of(const dt_world *w)
{
    const dt_particles *p = &w->particles;
    double dx = p->px[1] - p->px[0], dy = p->py[1] - p->py[0], dz = p->pz[1] - p->pz[0];
    return 1.0 - sqrt(dx * dx + dy * dy + dz * dz);
}

static int run_collision(const collision_setup *setup, collision_result *out)
{
    dt_scene scene;
    collision_scene(&scene, setup);
    dt_error err = {0};
    dt_world *w = dt_world_create(&scene, NULL, &err);
    if (!w) {
        printf("  world: %s\n", err.message);
        dt_scene_free(&scene);
        return -1;
    }
    *out = (collision_result){0};
    double prev = overlap_of(w), t_prev = 0.0, t_start = -1.0, t_end = -1.0;
    bool first = true;
    for (int s = 0; s < 20000; s++) {
        if (dt_world_step(w, &err)) { printf("  step: %s\n", err.message); break; }
        double d = overlap_of(w), t = dt_world_time(w);
        if (d > out->peak_overlap) out->peak_overlap = d;
        if (prev <= 0.0 && d > 0.0 && t_start < 0) t_start = t_prev + (t - t_prev) * (-prev) / (d - prev);
        if (prev > 0.0 && d <= 0.0 && t_end < 0) t_end = t_prev + (t - t_prev) * prev / (prev - d);
        if (w->pp.count > 0 && w->pp.touching[0]) {
            if (first) { out->first_contact_force = w->pp.fn_elastic[0]; first = false; }
            const double *S = &w->pp.spring[0];
            double mag = sqrt(S[0] * S[0] + S[1] * S[1] + S[2] * S[2]);
            if (mag > out->peak_tangential) out->peak_tangential = mag;
            /* F_t = slot force + F_n n, n the unit vector from 0 to 1 */
            const dt_particles *p = &w->particles;
            double n[3] = {p->px[1] - p->px[0], p->py[1] - p->py[0], p->pz[1] - p->pz[0]};
            double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), ft2 = 0.0;
            for (int c = 0; c < 3; c++) {
                double ft = w->pp.force[c] + w->pp.fn_total[0] * n[c] / len;
                ft2 += ft * ft;
            }
            double use = sqrt(ft2) / (setup->friction * fabs(w->pp.fn_total[0]));
            if (setup->friction > 0 && w->pp.fn_total[0] != 0 && use > out->peak_friction_use)
                out->peak_friction_use = use;
        }
        prev = d;
        t_prev = t;
        out->steps = s + 1;
        if (t_end > 0 && d < -0.01) break;
    }
    out->duration = t_end - t_start;
    out->rebound_speed[0] = fabs(w->particles.vx[0]);
    out->rebound_speed[1] = fabs(w->particles.vx[1]);
    dt_world_destroy(w);
    dt_scene_free(&scene);
    return t_end > 0 ? 0 : -1;
}

/* Hertz solution for the two spheres of scene A. */
static void hertz_solution(double shear_modulus, double *peak, double *duration)
{
    double nu = 0.3, E = 2.0 * shear_modulus * (1.0 + nu);
    double e_star = 1.0 / (2.0 * (1.0 - nu * nu) / E);
    double mass = 1000.0 * 4.0 / 3.0 * M_PI * 0.125;
    double m_star = mass / 2.0, r_star = 0.25, v = 2.0;
    *peak = pow(15.0 * m_star * v * v / (16.0 * e_star * sqrt(r_star)), 0.4);
    /* t_c = 2 (delta_max / v) int_0^1 dx / sqrt(1 - x^(5/2)), the integral = (2/5) B(2/5, 1/2) */
    double integral = 0.4 * tgamma(0.4) * tgamma(0.5) / tgamma(0.9);
    *duration = 2.0 * integral * *peak / v;
}

static void check_elastic(dt_integrator_kind integrator)
{
    collision_setup s = collision_defaults();
    s.integrator = integrator;
    collision_result r;
    CHECK(run_collision(&s, &r) == 0);
    double peak, duration;
    hertz_solution(5e6, &peak, &duration);
    dt_test_report("%s: peak overlap %.9g m (Hertz %.9g, off %.2e), duration %.9g s (Hertz %.9g, off %.2e), "
                   "rebound %.12f / %.12f m/s",
                   dt_integrator_name(integrator), r.peak_overlap, peak, fabs(r.peak_overlap / peak - 1),
                   r.duration, duration, fabs(r.duration / duration - 1), r.rebound_speed[0], r.rebound_speed[1]);
    CHECK_REL(r.peak_overlap, peak, 1e-3);
    CHECK_REL(r.duration, duration, 1e-3);
    CHECK_REL(r.rebound_speed[0], 1.0, 1e-6);
    CHECK_REL(r.rebound_speed[1], 1.0, 1e-6);
}

static void hertz_elastic_velocity_verlet(void) { check_elastic(DT_INTEGRATOR_VELOCITY_VERLET); }
static void hertz_elastic_symplectic_euler(void) { check_elastic(DT_INTEGRATOR_SYMPLECTIC_EULER); }

/* Explicit Euler is not symplectic: an undamped contact gains energy. The
** gain is measured and bounded, so that a change in it shows. */
static void hertz_elastic_explicit_euler_drift(void)
{
    collision_setup s = collision_defaults();
    s.integrator = DT_INTEGRATOR_EXPLICIT_EULER;
    collision_result r;
    CHECK(run_collision(&s, &r) == 0);
    double gain = r.rebound_speed[0] * r.rebound_speed[0] - 1.0;
    dt_test_report("explicit_euler: rebound %.12f m/s, kinetic energy gain %.3e relative", r.rebound_speed[0], gain);
    /* measured: 1.011e-2 at dt = 5e-5 s */
    CHECK(gain > 0.5e-2);
    CHECK(gain < 2e-2);
}

/* Realized restitution of the damped Hertz contact.
**
** Without a clamp on the total normal force (the liggghts convention) the
** damping formula 2 sqrt(5/6) beta sqrt(m* k_n) reproduces the input e to
** within 1 % (pfc's factor 1 instead of sqrt(5/6) damps more). The edem convention clamps the total normal force at >= 0:
** late in the rebound the viscous term would pull the spheres together, the
** clamp removes that pull, less energy is dissipated and the realized e is
** higher than the input, by far at low e. Those measured values (0.1728 for
** e = 0.01, 0.2526 for e = 0.1) are asserted so that a change shows. */
static double rebound_of(double restitution, dt_convention convention, collision_result *r)
{
    collision_setup s = collision_defaults();
    s.restitution = restitution;
    s.convention = convention;
    if (run_collision(&s, r) != 0) return NAN;
    return 0.5 * (r->rebound_speed[0] + r->rebound_speed[1]);
}

static void realized_restitution_unclamped(void)
{
    const double levels[] = {0.01, 0.1, 1.0};
    for (int k = 0; k < 3; k++) {
        collision_result r;
        double realized = rebound_of(levels[k], DT_CONVENTION_LIGGGHTS, &r);
        dt_test_report("unclamped, e = %.2f: realized %.6f (off %.2f %%)", levels[k], realized,
                       100 * (realized / levels[k] - 1));
        CHECK_REL(realized, levels[k], 0.05);
    }
}

static void realized_restitution_edem_clamped(void)
{
    const double levels[] = {0.01, 0.1, 1.0};
    const double measured[] = {0.17275, 0.25262, 1.0};
    double realized[3];
    for (int k = 0; k < 3; k++) {
        collision_result r;
        realized[k] = rebound_of(levels[k], DT_CONVENTION_EDEM, &r);
        dt_test_report("edem, e = %.2f: realized %.6f, peak overlap %.6g m, duration %.6g s",
                       levels[k], realized[k], r.peak_overlap, r.duration);
        CHECK_REL(realized[k], measured[k], 1e-3);
    }
    CHECK(realized[0] < realized[1] && realized[1] < realized[2]);
}

static void softer_contact_overlaps_more_and_longer(void)
{
    collision_result soft, stiff;
    collision_setup s = collision_defaults();
    s.restitution = 0.01;
    s.shear_modulus = 0.5e6;
    CHECK(run_collision(&s, &soft) == 0);
    s.shear_modulus = 5e6;
    CHECK(run_collision(&s, &stiff) == 0);
    dt_test_report("G 0.5 MPa: peak %.6g m, duration %.6g s; G 5 MPa: peak %.6g m, duration %.6g s",
                   soft.peak_overlap, soft.duration, stiff.peak_overlap, stiff.duration);
    /* Hertz scaling: delta ~ E*^(-2/5), t_c ~ E*^(-2/5): a factor 10^(2/5) = 2.51 */
    CHECK_REL(soft.peak_overlap / stiff.peak_overlap, pow(10.0, 0.4), 0.02);
    CHECK_REL(soft.duration / stiff.duration, pow(10.0, 0.4), 0.02);
}

/* Scene B: the spheres graze (offset 0.99 m, sum of radii 1 m). */
static void oblique_collision_scales_with_friction(void)
{
    const double mu[] = {0.1, 0.3, 0.5};
    collision_result r[3];
    for (int k = 0; k < 3; k++) {
        collision_setup s = collision_defaults();
        s.offset = 0.99;
        s.friction = mu[k];
        CHECK(run_collision(&s, &r[k]) == 0);
        dt_test_report("mu_s = %.1f: duration %.6g s, peak |S| %.6g N, peak/mu %.6g N",
                       mu[k], r[k].duration, r[k].peak_tangential, r[k].peak_tangential / mu[k]);
    }
    /* measured: the duration grows by 1.3 % from mu_s 0.1 to 0.5 (the tangential
    ** force deflects the paths slightly); the peak spring / mu_s stays within 0.6 % */
    for (int k = 1; k < 3; k++) {
        CHECK_REL(r[k].duration, r[0].duration, 0.02);
        CHECK_REL(r[k].peak_tangential / mu[k], r[0].peak_tangential / mu[0], 0.01);
    }
}

/* The liggghts convention limits the tangential force, damping included,
** at mu_s |F_n| with F_n including damping: a grazing contact slides, and
** its tangential force then sits exactly on that limit, for each mu_s. */
static void liggghts_coulomb_limit_is_mu_times_normal_force(void)
{
    const double mu[] = {0.1, 0.3};
    for (int k = 0; k < 2; k++) {
        collision_setup s = collision_defaults();
        s.offset = 0.99;
        s.friction = mu[k];
        s.convention = DT_CONVENTION_LIGGGHTS;
        collision_result r;
        CHECK(run_collision(&s, &r) == 0);
        dt_test_report("liggghts, mu_s = %.1f: peak |F_t| / (mu_s |F_n|) = %.15f", mu[k], r.peak_friction_use);
        CHECK_REL(r.peak_friction_use, 1.0, 1e-12);
    }
}

DT_TESTS(DT_TEST(hertz_elastic_velocity_verlet), DT_TEST(hertz_elastic_symplectic_euler),
         DT_TEST(hertz_elastic_explicit_euler_drift), DT_TEST(realized_restitution_unclamped),
         DT_TEST(realized_restitution_edem_clamped),
         DT_TEST(softer_contact_overlaps_more_and_longer),
         DT_TEST(oblique_collision_scales_with_friction),
         DT_TEST(liggghts_coulomb_limit_is_mu_times_normal_force))
