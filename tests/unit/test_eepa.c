/*
** EEPA: the branches, their switches, the history and the contact's life
** (docs/models.md, EEPA), driven by prescribed overlap paths and by scene A.
*/
#include "common/portable_math.h"
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "models/eepa.h"
#include "models/hertz_mindlin.h"

#include <math.h>
#include <string.h>

/* The ore's EEPA card at G = 5 MPa, nu = 0.3 between two R = 0.5 m spheres. */
static dt_pair_params eepa_card(double f0, double lambda, double gamma, double m, double chi)
{
    double E = 2 * 5e6 * 1.3;
    dt_pair_params pp = {.defined = true, .model = DT_MODEL_EEPA};
    pp.e_star = 1.0 / (2 * (1 - 0.09) / E);
    pp.g_star = 1.0 / (2 * (2 - 0.3) / 5e6);
    pp.eepa_f0 = f0;
    pp.eepa_lambda = lambda;
    pp.eepa_m = m;
    pp.eepa_chi = chi;
    pp.eepa_gamma = gamma;
    pp.eepa_ksf = 0.4;
    pp.eepa_lambda_pow = dt_pow(lambda, 1.0 / m);  /* as the world computes it */
    return pp;
}

typedef struct path_stats {
    double max_jump;        /* largest |F(k+1) - F(k)|, N */
    double max_step_force;  /* largest |k_n| * step over the path, N */
    int switches;           /* branch changes seen */
    int branches_seen;      /* bit set of branches */
    double min_force, max_force;
} path_stats;

/* Walk the overlap through `legs` targets in steps of `step` m. */
static path_stats walk(const dt_pair_params *pp, const double *legs, int count, double step)
{
    dt_eepa_state s;
    memset(&s, 0, sizeof s);
    path_stats st = {0, 0, 0, 0, INFINITY, -INFINITY};
    double delta = step, k_n, f_min;
    double prev = dt_eepa_normal(pp, 0.25, delta, &s, &k_n, &f_min);
    int branch = s.branch;
    for (int leg = 0; leg < count; leg++) {
        double dir = legs[leg] > delta ? 1 : -1;
        while ((legs[leg] - delta) * dir > 0.5 * step) {
            delta += dir * step;
            double f = dt_eepa_normal(pp, 0.25, delta, &s, &k_n, &f_min);
            if (!isfinite(f)) { st.max_jump = INFINITY; return st; }
            if (fabs(f - prev) > st.max_jump) st.max_jump = fabs(f - prev);
            if (fabs(k_n) * step > st.max_step_force) st.max_step_force = fabs(k_n) * step;
            if (s.branch != branch) st.switches++;
            branch = s.branch;
            st.branches_seen |= 1 << s.branch;
            if (f < st.min_force) st.min_force = f;
            if (f > st.max_force) st.max_force = f;
            prev = f;
        }
    }
    return st;
}

/* load, unload into adhesion, reload from adhesion past the old maximum,
** unload again: every switch of the three branches. The force may change
** per step by no more than the stiest branch's k_n times the step (with a
** factor 2 of margin): no jump anywhere. */
static void force_continuous_across_branch_switches(void)
{
    const double gammas[] = {0.0, 50.0};
    for (int g = 0; g < 2; g++) {
        dt_pair_params pp = eepa_card(-1250.0, 0.2, gammas[g], 1.5, 1.5);
        const double legs[] = {0.02, 0.002, 0.012, 0.03, 0.0005};
        path_stats st = walk(&pp, legs, 5, 1e-6);
        dt_test_report("gamma %.0f: max jump %.4g N per step, max k_n step %.4g N, %d switches, branches %#x, "
                       "force in [%.6g, %.6g] N", gammas[g], st.max_jump, st.max_step_force, st.switches,
                       st.branches_seen, st.min_force, st.max_force);
        CHECK(st.branches_seen == 7);
        CHECK(st.switches >= 4);
        CHECK(st.max_jump <= 2.0 * st.max_step_force);
    }
}

/* With lambda_p = 0, F_0 = 0 and gamma = 0 the EEPA normal force is the Hertz
** force (to rounding: d^1.5 is computed as sqrt(d) d instead of sqrt(R d) d). */
static void equals_hertz_without_plasticity_or_adhesion(void)
{
    dt_pair_params pp = eepa_card(0.0, 0.0, 0.0, 1.5, 1.5);
    dt_eepa_state s;
    memset(&s, 0, sizeof s);
    double worst = 0.0;
    const double deltas[] = {1e-6, 1e-4, 0.01, 0.03, 0.005, 0.02, 1e-5};
    for (int k = 0; k < 7; k++) {
        double kn_e, kn_h, f_min;
        double fe = dt_eepa_normal(&pp, 0.25, deltas[k], &s, &kn_e, &f_min);
        double fh = dt_hertz_normal(&pp, sqrt(0.25 * deltas[k]), deltas[k], &kn_h);
        double off = fabs(fe / fh - 1);
        if (off > worst) worst = off;
        CHECK_REL(kn_e, kn_h, 1e-14);
        CHECK(f_min == 0.0);
        CHECK(s.branch == DT_EEPA_LOADING);
    }
    dt_test_report("largest relative difference from Hertz: %.3g", worst);
    CHECK(worst <= 1e-14);
}

/* Whole collisions: EEPA (lambda 0, F_0 0, gamma 0, k_sf 1) and Hertz-Mindlin
** give the same rebound and peak overlap in scene A. */
static void scene_a_eepa_matches_hertz(void)
{
    double rebound[2], peak[2];
    for (int model = 0; model < 2; model++) {
        collision_setup s = collision_defaults();
        s.model = model ? DT_MODEL_EEPA : DT_MODEL_HERTZ_MINDLIN;
        s.restitution = 0.1;
        s.convention = DT_CONVENTION_PFC;  /* no clamp: the two laws see the same force */
        s.eepa = ore_eepa(0.0);
        s.eepa.plasticity_ratio = 0.0;
        s.eepa.tangential_stiffness_factor = 1.0;
        dt_scene scene;
        collision_scene(&scene, &s);
        dt_error err;
        dt_world *w = dt_world_create(&scene, NULL, &err);
        CHECK_MSG(w, "%s", err.message);
        peak[model] = 0;
        for (int k = 0; k < 4000; k++) {
            CHECK(dt_world_step(w, &err) == 0);
            if (w->pp.count && w->pp.overlap[0] > peak[model]) peak[model] = w->pp.overlap[0];
        }
        rebound[model] = w->particles.vx[1];
        dt_world_destroy(w);
        dt_scene_free(&scene);
    }
    dt_test_report("rebound Hertz %.15g, EEPA %.15g; peak overlap %.15g / %.15g", rebound[0], rebound[1],
                   peak[0], peak[1]);
    CHECK_REL(rebound[1], rebound[0], 1e-12);
    CHECK_REL(peak[1], peak[0], 1e-12);
}

/* Scene A with F_0 = -1250 N: at first contact the elastic force is the
** constant attraction F_0 (plus the tiny k_1 delta^1.5 of the first step);
** the contact breaks when delta returns to 0 and leaves no history. Without
** damping (e = 1) the spheres have the energy to part despite the pull. */
static void pull_off_force_at_first_contact_and_break(void)
{
    collision_setup s = collision_defaults();
    s.model = DT_MODEL_EEPA;
    s.restitution = 1.0;
    s.eepa = ore_eepa(-1250.0);
    dt_scene scene;
    collision_scene(&scene, &s);
    dt_error err;
    dt_world *w = dt_world_create(&scene, NULL, &err);
    CHECK_MSG(w, "%s", err.message);
    double first = NAN, first_delta = NAN;
    bool was_touching = false, broke = false;
    for (int k = 0; k < 8000 && !broke; k++) {
        CHECK(dt_world_step(w, &err) == 0);
        bool touching = w->pp.count && w->pp.touching[0];
        if (touching && isnan(first)) {
            first = w->pp.fn_elastic[0];
            first_delta = w->pp.overlap[0];
        }
        if (was_touching && !touching) broke = true;
        was_touching = touching;
    }
    double k1 = (4.0 / 3.0) * (1.0 / (2 * 0.91 / 13e6)) * sqrt(0.25);
    dt_test_report("first contact: delta %.4g m, F_elastic %.9g N (F_0 + k1 d^1.5 = %.9g N); broke: %d",
                   first_delta, first, -1250.0 + k1 * pow(first_delta, 1.5), broke);
    CHECK_REL(first, -1250.0 + k1 * pow(first_delta, 1.5), 1e-12);
    CHECK_NEAR(first, -1250.0, 10.0);
    CHECK(broke);
    double dx = w->particles.px[1] - w->particles.px[0];
    CHECK(dx >= 1.0);  /* broken exactly when the overlap returned to 0 */
    const dt_eepa_state *e = &w->pp.eepa[0];
    CHECK(e->delta_e == 0.0 && e->delta_p_m == 0.0 && w->pp.spring[0] == 0.0);
    dt_world_destroy(w);
    dt_scene_free(&scene);
}

/* A surface energy large enough that F_0 - 3/2 pi gamma a falls below F_lim:
** F_min = (F_0 + F_lim)/2, the adhesion branch stays finite. */
static void large_surface_energy_takes_f_lim_branch(void)
{
    dt_pair_params pp = eepa_card(-0.0025, 0.2, 1e6, 1.5, 1.5);
    dt_eepa_state s;
    memset(&s, 0, sizeof s);
    double k_n, f_min;
    dt_eepa_normal(&pp, 0.25, 0.01, &s, &k_n, &f_min);
    double k1 = (4.0 / 3.0) * pp.e_star * sqrt(0.25), k2 = k1 / 0.8;
    double f_lim = -0.0025 - k2 * s.delta_p_m;
    dt_test_report("F_lim %.9g N, F_min %.9g N, k_a %.6g", f_lim, s.f_min, s.k_a);
    CHECK_REL(s.f_min, 0.5 * (-0.0025 + f_lim), 1e-12);
    const double legs[] = {0.01, 3e-6};
    path_stats st = walk(&pp, legs, 2, 1e-6);
    CHECK(isfinite(st.max_jump) && isfinite(st.min_force));
    CHECK(st.branches_seen & (1 << DT_EEPA_ADHESION));
    CHECK(st.min_force >= s.f_min - 1e-9 * fabs(s.f_min));
}

/* ---- the spec's EEPA, written for this test (models.md, EEPA) ---------- */

typedef struct spec_eepa {
    double k1, k2, f0, lambda, m, chi, gamma, r_eff;
    double delta_e, delta_p_m, delta_prev, f_min, k_a;
    int branch;               /* 0 none yet, 1 k_1, 2 k_2, 3 adhesion */
    bool surface_branch_seen; /* F_min = F_0 - 3/2 pi gamma a was taken */
    bool lim_branch_seen;     /* F_min = (F_0 + F_lim) / 2 was taken */
} spec_eepa;

static void spec_adhesion_branch(spec_eepa *e)
{
    double a = sqrt(2.0 * e->delta_e * e->r_eff);
    double f_lim = e->f0 - e->k2 * pow(e->delta_e, e->m);
    double surface = e->f0 - 1.5 * M_PI * e->gamma * a;
    e->f_min = surface > f_lim ? surface : (e->f0 + f_lim) / 2.0;
    e->surface_branch_seen |= surface > f_lim;
    e->lim_branch_seen |= !(surface > f_lim);
    if (e->f_min == e->f0) {
        e->k_a = 0.0;
        return;
    }
    double delta_min = pow(pow(e->delta_e, e->m) - (e->f0 - e->f_min) / e->k2, 1.0 / e->m);
    e->k_a = (e->f0 - e->f_min) / pow(delta_min, e->chi);
}

static double spec_eepa_step(spec_eepa *e, double delta)
{
    if (e->branch == 3 && delta > e->delta_prev)  /* 1. reload from the adhesion branch */
        e->delta_p_m = pow(e->delta_prev, e->m) + e->k_a * pow(e->delta_prev, e->chi) / e->k2;
    double loading = e->k1 * pow(delta, e->m);  /* 2. the force and its branch */
    double unloading = e->k2 * (pow(delta, e->m) - e->delta_p_m);
    double adhesion = -e->k_a * pow(delta, e->chi);
    double inner = fmax(unloading, adhesion);
    e->branch = loading <= inner ? 1 : unloading >= adhesion ? 2 : 3;
    double force = e->f0 + fmin(loading, inner);
    if (e->branch == 1) {  /* 3. virgin loading moves the envelope */
        e->delta_e = pow(e->lambda, 1.0 / e->m) * delta;
        e->delta_p_m = pow(e->delta_e, e->m);
        spec_adhesion_branch(e);
    }
    e->delta_prev = delta;
    return force;
}

/* A load-unload-reload cycle with F_0 != 0 and gamma* > 0, against the
** spec's procedure above, step by step: load, unload into adhesion, reload
** below the old maximum (a new k_2 branch), unload, reload past the
** maximum (virgin loading again, a new envelope), unload until the contact
** breaks. Both F_min branches are taken (a modest and a large gamma*). The
** force and F_min agree to 1e-11 relative (pow against sqrt(d) d). */
static void cycle_matches_the_spec(void)
{
    const struct { double f0, lambda, gamma, m, chi; } cards[] = {
        {-40.0, 0.4, 30.0, 1.5, 1.5}, {-40.0, 0.4, 1e6, 1.5, 1.5}, {-5.0, 0.3, 10.0, 1.7, 1.3}};
    const double legs[] = {0.02, 0.004, 0.014, 0.003, 0.03, 1e-6};
    bool surface = false, lim = false;
    for (int c = 0; c < 3; c++) {
        dt_pair_params pp = eepa_card(cards[c].f0, cards[c].lambda, cards[c].gamma, cards[c].m, cards[c].chi);
        double k1 = 4.0 / 3.0 * pp.e_star * sqrt(0.25);
        spec_eepa e = {.k1 = k1, .k2 = k1 / (1.0 - cards[c].lambda), .f0 = cards[c].f0, .lambda = cards[c].lambda,
                       .m = cards[c].m, .chi = cards[c].chi, .gamma = cards[c].gamma, .r_eff = 0.25};
        dt_eepa_state s;
        memset(&s, 0, sizeof s);
        double delta = 0.0, worst = 0.0, lowest = 0.0;
        int steps = 0, adhesion_steps = 0;
        for (int leg = 0; leg < 6; leg++) {
            double dir = legs[leg] > delta ? 1 : -1;
            while ((legs[leg] - delta) * dir > 0.5e-6) {
                delta += dir * 1e-6;
                double k_n, f_min, got = dt_eepa_normal(&pp, 0.25, delta, &s, &k_n, &f_min);
                double want = spec_eepa_step(&e, delta);
                double off = fabs(got - want) / fmax(fabs(want), fabs(cards[c].f0));
                CHECK_MSG(off <= 1e-11 && fabs(f_min - e.f_min) <= 1e-11 * fabs(e.f_min),
                          "card %d, step %d (d = %.6g m): force %.17g N, spec %.17g N; F_min %.17g, spec %.17g",
                          c, steps, delta, got, want, f_min, e.f_min);
                worst = fmax(worst, off);
                lowest = fmin(lowest, want);
                adhesion_steps += e.branch == 3;
                steps++;
            }
        }
        dt_test_report("card %d (F_0 %g, lambda_p %g, gamma %g, m %g, chi %g): %d steps, %d on the adhesion "
                       "branch, lowest force %.6g N, largest difference %.2e", c, cards[c].f0, cards[c].lambda,
                       cards[c].gamma, cards[c].m, cards[c].chi, steps, adhesion_steps, lowest, worst);
        CHECK(adhesion_steps > 100 && lowest < cards[c].f0);
        surface |= e.surface_branch_seen;
        lim |= e.lim_branch_seen;
    }
    CHECK(surface && lim);
}

DT_TESTS(DT_TEST(cycle_matches_the_spec), DT_TEST(force_continuous_across_branch_switches),
         DT_TEST(equals_hertz_without_plasticity_or_adhesion),
         DT_TEST(scene_a_eepa_matches_hertz),
         DT_TEST(pull_off_force_at_first_contact_and_break),
         DT_TEST(large_surface_energy_takes_f_lim_branch))
