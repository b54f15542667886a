/*
** The particle-particle contact law against a reference written for this
** test from the spec's formulas (docs/models.md), never from the
** production headers: two unequal spheres of two materials, overlapping
** along an oblique normal, with velocities and spins on every axis.
**
** One step of symplectic Euler evaluates the forces at the initial state,
** so the contact's slot after the step is the law at that state: the force
** on i, both torques, the elastic and total normal force, the tangential
** spring and the rolling moment, for each convention, sticking and sliding,
** below and on the rolling limit. A second evaluation after the normal has
** turned (the spheres moved by hand, every velocity zero) shows how each
** convention carries the spring and the rolling moment into the new plane.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- the reference -------------------------------------------------------- */

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

static double norm(const double a[3]) { return sqrt(dot(a, a)); }

/* v minus its component along the unit n */
static void tangent(const double v[3], const double n[3], double out[3])
{
    double vn = dot(v, n);
    for (int c = 0; c < 3; c++) out[c] = v[c] - vn * n[c];
}

/* The spec's `rotate`: the component along n removed, the old length kept. */
static void carry(double v[3], const double n[3])
{
    double length = norm(v), t[3];
    tangent(v, n, t);
    double scale = norm(t) > 0 ? length / norm(t) : 0.0;
    for (int c = 0; c < 3; c++) v[c] = t[c] * scale;
}

static void cap(double v[3], double limit, bool *capped)
{
    double length = norm(v);
    *capped = length > limit;
    if (*capped)
        for (int c = 0; c < 3; c++) v[c] *= limit / length;
}

typedef struct sphere {
    double x[3], v[3], w[3], radius, density;
    double shear_modulus, poisson;
} sphere;

typedef struct law_case {
    const char *label;
    dt_convention convention;
    double restitution, friction, rolling_friction;
    sphere a, b;
    const dt_eepa_params *eepa;  /* NULL: Hertz-Mindlin */
} law_case;

typedef struct law_result {
    double fn_elastic, fn_total;
    double force_i[3], torque_i[3], torque_j[3], spring[3], rolling[3];
    bool slides, rolling_capped;
} law_result;

/* The law of a fresh contact (no history): spec models.md, Hertz-Mindlin,
** rolling type C and the conventions table. */
static void reference_law(const law_case *k, law_result *out)
{
    const sphere *a = &k->a, *b = &k->b;
    double d[3] = {b->x[0] - a->x[0], b->x[1] - a->x[1], b->x[2] - a->x[2]};
    double dist = norm(d), n[3] = {d[0] / dist, d[1] / dist, d[2] / dist};
    double overlap = a->radius + b->radius - dist;
    double r_eff = a->radius * b->radius / (a->radius + b->radius);
    double ma = a->density * 4.0 / 3.0 * M_PI * pow(a->radius, 3), mb = b->density * 4.0 / 3.0 * M_PI * pow(b->radius, 3);
    double m_eff = ma * mb / (ma + mb);
    double ea = 2 * a->shear_modulus * (1 + a->poisson), eb = 2 * b->shear_modulus * (1 + b->poisson);
    double e_star = 1.0 / ((1 - a->poisson * a->poisson) / ea + (1 - b->poisson * b->poisson) / eb);
    double g_star = 1.0 / ((2 - a->poisson) / a->shear_modulus + (2 - b->poisson) / b->shear_modulus);
    double beta = -log(k->restitution) / sqrt(log(k->restitution) * log(k->restitution) + M_PI * M_PI);
    double c_conv = k->convention == DT_CONVENTION_PFC ? 1.0 : sqrt(5.0 / 6.0);
    bool liggghts = k->convention == DT_CONVENTION_LIGGGHTS;

    double arm_a = a->radius - overlap / 2, arm_b = b->radius - overlap / 2;
    double wa_c[3], wb_c[3], ca[3], cb[3];
    for (int c = 0; c < 3; c++) ca[c] = arm_a * n[c], cb[c] = -arm_b * n[c];
    cross(a->w, ca, wa_c);
    cross(b->w, cb, wb_c);
    double v_rel[3];
    for (int c = 0; c < 3; c++) v_rel[c] = (a->v[c] + wa_c[c]) - (b->v[c] + wb_c[c]);
    double rate = dot(v_rel, n), v_t[3];
    tangent(v_rel, n, v_t);

    double f_el = 4.0 / 3.0 * e_star * sqrt(r_eff) * pow(overlap, 1.5);
    double k_n = 2 * e_star * sqrt(r_eff * overlap), k_t = 8 * g_star * sqrt(r_eff * overlap);
    double f_n = f_el + 2 * c_conv * beta * sqrt(m_eff * k_n) * rate;
    double dt = 1e-7;
    double viscous[3], spring[3];
    for (int c = 0; c < 3; c++) {
        viscous[c] = -2 * c_conv * beta * sqrt(m_eff * k_t) * v_t[c];
        spring[c] = -k_t * v_t[c] * dt;  /* force history and displacement history alike */
    }
    double f_t[3];
    if (liggghts) {
        /* the spring and its damping limited to mu_s |F_n|; sliding: the limited spring alone */
        double limit = k->friction * fabs(f_n);
        out->slides = norm(spring) > limit;
        for (int c = 0; c < 3; c++)
            f_t[c] = out->slides ? spring[c] * limit / norm(spring) : spring[c] + viscous[c];
        /* the trace keeps the displacement, -S / k_t, rescaled when it slides */
        for (int c = 0; c < 3; c++) out->spring[c] = out->slides ? f_t[c] / -k_t : spring[c] / -k_t;
    } else {
        cap(spring, k->friction * f_el, &out->slides);
        for (int c = 0; c < 3; c++) f_t[c] = spring[c] + viscous[c], out->spring[c] = spring[c];
    }
    double w_rel[3] = {a->w[0] - b->w[0], a->w[1] - b->w[1], a->w[2] - b->w[2]}, bend[3];
    tangent(w_rel, n, bend);
    double k_r = k_t * r_eff * r_eff, moment[3];
    for (int c = 0; c < 3; c++) moment[c] = -k_r * bend[c] * dt;
    cap(moment, k->rolling_friction * r_eff * (liggghts ? fabs(f_n) : f_el), &out->rolling_capped);

    double n_ft[3];
    cross(n, f_t, n_ft);
    for (int c = 0; c < 3; c++) {
        out->force_i[c] = -f_n * n[c] + f_t[c];
        out->torque_i[c] = arm_a * n_ft[c] + moment[c];
        out->torque_j[c] = arm_b * n_ft[c] - moment[c];
        out->rolling[c] = moment[c];
    }
    out->fn_elastic = f_el;
    out->fn_total = f_n;
}

/* ---- the engine ----------------------------------------------------------- */

static void add_material(dt_scene *s, const char *name, const sphere *p)
{
    dt_material m = {.shear_modulus = p->shear_modulus, .poisson = p->poisson, .density = p->density,
                     .youngs_modulus = 2 * p->shear_modulus * (1 + p->poisson)};
    snprintf(m.name, sizeof m.name, "%s", name);
    dt_scene_add_material(s, &m);
}

static void build_scene(const law_case *k, dt_scene *s)
{
    dt_scene_init(s);
    snprintf(s->name, sizeof s->name, "pair law");
    s->time_step = 1e-7;
    s->duration = 1e-3;
    s->integrator = DT_INTEGRATOR_SYMPLECTIC_EULER;
    s->convention = k->convention;
    s->skin = 1e-3;
    s->allow_large_time_step = true;
    add_material(s, "a", &k->a);
    add_material(s, "b", &k->b);
    double beta = dt_damping_ratio(k->restitution);
    for (int x = 0; x < 2; x++)
        for (int y = x; y < 2; y++) {
            dt_interaction in = {.material_a = x, .material_b = y,
                                 .model = k->eepa ? DT_MODEL_EEPA : DT_MODEL_HERTZ_MINDLIN,
                                 .restitution = k->restitution, .beta_normal = beta, .beta_tangential = beta,
                                 .friction = k->friction, .has_rolling = true,
                                 .rolling_friction = k->rolling_friction};
            if (k->eepa) in.eepa = *k->eepa;
            dt_scene_add_interaction(s, &in);
        }
    const sphere *spheres[2] = {&k->a, &k->b};
    for (int q = 0; q < 2; q++) {
        dt_particle_def p = {.radius = spheres[q]->radius, .material = q};
        memcpy(p.position, spheres[q]->x, sizeof p.position);
        memcpy(p.velocity, spheres[q]->v, sizeof p.velocity);
        memcpy(p.angular_velocity, spheres[q]->w, sizeof p.angular_velocity);
        dt_scene_add_particle(s, &p);
    }
}

/* The case's scene in *s and its world, or NULL (said) when it cannot be
** made; pair_close frees both. */
static dt_world *pair_world(const law_case *k, dt_scene *s)
{
    build_scene(k, s);
    dt_error err;
    dt_world *w = dt_world_create(s, NULL, &err);
    if (!w) {
        printf("  %s: %s\n", k->label, err.message);
        dt_scene_free(s);
    }
    return w;
}

static void pair_close(dt_world *w, dt_scene *s)
{
    dt_world_destroy(w);
    dt_scene_free(s);
}

/* The engine's result after one step: the pair's slots and history, and
** its force and torques as the particles' totals (a pair has no force slot;
** without gravity each total is that one contact's term). */
static void slot_of(const dt_world *w, law_result *out)
{
    const dt_contact_list *pp = &w->pp;
    const dt_particles *p = &w->particles;
    out->fn_elastic = pp->fn_elastic[0];
    out->fn_total = pp->fn_total[0];
    double f[3] = {p->fx[0], p->fy[0], p->fz[0]};
    double t_i[3] = {p->tx[0], p->ty[0], p->tz[0]}, t_j[3] = {p->tx[1], p->ty[1], p->tz[1]};
    for (int c = 0; c < 3; c++) {
        out->force_i[c] = f[c];
        out->torque_i[c] = t_i[c];
        out->torque_j[c] = t_j[c];
        out->spring[c] = pp->spring[c];
        out->rolling[c] = pp->rolling[c];
    }
}

/* |a - b| within `rel` of the larger vector's length (a vector) */
#define CHECK_VEC(what, a, b, rel)                                                                 \
    do {                                                                                           \
        double d_[3] = {(a)[0] - (b)[0], (a)[1] - (b)[1], (a)[2] - (b)[2]};                        \
        double scale_ = fmax(norm(a), norm(b));                                                    \
        CHECK_MSG(norm(d_) <= (rel) * scale_, "%s %s: engine (%.17g, %.17g, %.17g), reference "   \
                  "(%.17g, %.17g, %.17g)", k->label, what, (a)[0], (a)[1], (a)[2], (b)[0], (b)[1], (b)[2]); \
    } while (0)

static const sphere SPHERE_A = {{0, 0, 0}, {0.3, -0.1, 0.05}, {4, -7, 2}, 6e-3, 3700, 1e8, 0.25};
static const sphere SPHERE_B = {{0, 0, 0}, {-0.2, 0.15, -0.1}, {-3, 5, 9}, 4e-3, 2500, 3e7, 0.3};

/* b placed along the unit (1, 0.3, -0.2) at an overlap of 1e-4 m */
static law_case oblique(const char *label, dt_convention convention, double friction, double rolling_friction)
{
    law_case k = {label, convention, 0.3, friction, rolling_friction, SPHERE_A, SPHERE_B, NULL};
    double u[3] = {1, 0.3, -0.2}, len = norm(u), dist = k.a.radius + k.b.radius - 1e-4;
    for (int c = 0; c < 3; c++) k.b.x[c] = u[c] / len * dist;
    return k;
}

static void law_matches_the_reference(void)
{
    const law_case cases[] = {
        oblique("edem, sticking, rolling below its limit", DT_CONVENTION_EDEM, 0.5, 0.5),
        oblique("edem, sliding, rolling on its limit", DT_CONVENTION_EDEM, 1e-4, 1e-5),
        oblique("pfc, sticking, rolling below its limit", DT_CONVENTION_PFC, 0.5, 0.5),
        oblique("liggghts, sticking, rolling below its limit", DT_CONVENTION_LIGGGHTS, 0.5, 0.5),
        oblique("liggghts, sliding, rolling on its limit", DT_CONVENTION_LIGGGHTS, 1e-4, 1e-5),
    };
    int slid = 0, capped = 0;
    for (size_t q = 0; q < sizeof cases / sizeof cases[0]; q++) {
        const law_case *k = &cases[q];
        law_result ref, got;
        reference_law(k, &ref);
        dt_scene s;
        dt_world *w = pair_world(k, &s);
        CHECK(w != NULL);
        dt_error err;
        CHECK(dt_world_step(w, &err) == 0 && w->pp.count == 1 && w->pp.touching[0]);
        slot_of(w, &got);
        pair_close(w, &s);
        dt_test_report("%s: F_n %.9g N (elastic %.9g), |S| %.6g N, |M| %.6g N m%s%s", k->label, ref.fn_total,
                       ref.fn_elastic, norm(ref.spring), norm(ref.rolling), ref.slides ? ", slides" : "",
                       ref.rolling_capped ? ", rolling capped" : "");
        CHECK_REL(got.fn_elastic, ref.fn_elastic, 1e-13);
        CHECK_REL(got.fn_total, ref.fn_total, 1e-13);
        CHECK_VEC("force on i", got.force_i, ref.force_i, 1e-12);
        CHECK_VEC("torque on i", got.torque_i, ref.torque_i, 1e-12);
        CHECK_VEC("torque on j", got.torque_j, ref.torque_j, 1e-12);
        CHECK_VEC("spring", got.spring, ref.spring, 1e-12);
        CHECK_VEC("rolling moment", got.rolling, ref.rolling, 1e-12);
        slid += ref.slides;
        capped += ref.rolling_capped;
    }
    CHECK(slid == 2 && capped == 2);  /* the cases reach the limits they name */
}

/* Turn the normal by `angle` about the axis (0, 0, 1) through a, keeping
** the overlap, and evaluate again with every velocity zero: no increment,
** no damping, so the spring and the moment are the carried history. edem
** carries both into the new tangent plane keeping their length; liggghts
** projects its displacement without rescaling and does not move M. */
static void history_is_carried_by_convention(void)
{
    const dt_convention conventions[] = {DT_CONVENTION_EDEM, DT_CONVENTION_LIGGGHTS};
    for (int q = 0; q < 2; q++) {
        law_case base = oblique(q ? "liggghts" : "edem", conventions[q], 0.5, 0.5);
        const law_case *k = &base;
        dt_scene s;
        dt_world *w = pair_world(k, &s);
        CHECK(w != NULL);
        dt_error err;
        CHECK(dt_world_step(w, &err) == 0);
        double spring[3], moment[3];
        memcpy(spring, w->pp.spring, sizeof spring);
        memcpy(moment, w->pp.rolling, sizeof moment);
        dt_particles *p = &w->particles;
        double angle = 0.2, x[3] = {p->px[1] - p->px[0], p->py[1] - p->py[0], p->pz[1] - p->pz[0]};
        double turned[3] = {cos(angle) * x[0] - sin(angle) * x[1], sin(angle) * x[0] + cos(angle) * x[1], x[2]};
        p->px[1] = p->px[0] + turned[0];
        p->py[1] = p->py[0] + turned[1];
        p->pz[1] = p->pz[0] + turned[2];
        double *zero[] = {p->vx, p->vy, p->vz, p->wx, p->wy, p->wz};
        for (int a = 0; a < 6; a++) zero[a][0] = zero[a][1] = 0.0;
        CHECK(dt_world_step(w, &err) == 0 && w->pp.touching[0]);
        double n[3] = {turned[0] / norm(turned), turned[1] / norm(turned), turned[2] / norm(turned)};
        double want_spring[3] = {spring[0], spring[1], spring[2]}, want_moment[3];
        memcpy(want_moment, moment, sizeof moment);
        if (conventions[q] == DT_CONVENTION_EDEM) {
            carry(want_spring, n);
            carry(want_moment, n);
        } else {
            tangent(spring, n, want_spring);
        }
        double angle_moved = acos(dot(want_spring, spring) / (norm(spring) * norm(want_spring)));
        dt_test_report("%s: normal turned by %.2f rad; the spring turned by %.4f rad, |S| %.6g -> %.6g", k->label,
                       angle, angle_moved, norm(spring), norm(want_spring));
        CHECK(angle_moved > 0.01);  /* the turn moved the history out of its plane */
        CHECK_VEC("carried spring", w->pp.spring, want_spring, 1e-12);
        CHECK_VEC("carried rolling moment", w->pp.rolling, want_moment, 1e-12);
        pair_close(w, &s);
    }
}

/* EEPA's Coulomb and rolling limits stand on F_n^EEPA - F_min (docs/models.md,
** EEPA), not on F_n^EEPA: with an adhesive card (F_0 -0.5 N,
** gamma* 5 J/m^2, so F_min well below zero) a sliding contact's spring and
** a capped rolling moment sit exactly on mu (F_n^EEPA - F_min) and
** mu_r R* (F_n^EEPA - F_min). Sticking, its spring is Hertz-Mindlin's with
** k_t scaled by k_sf. */
static void eepa_limits_stand_on_the_force_above_f_min(void)
{
    const dt_eepa_params card = {.pull_off_force = -0.5, .plasticity_ratio = 0.3, .loading_exponent = 1.5,
                                 .adhesion_exponent = 1.5, .surface_energy = 5.0,
                                 .tangential_stiffness_factor = 0.4};
    law_case base = oblique("EEPA, sliding, rolling on its limit", DT_CONVENTION_EDEM, 1e-4, 1e-5);
    base.eepa = &card;
    const law_case *k = &base;
    dt_scene s;
    dt_world *w = pair_world(k, &s);
    CHECK(w != NULL);
    dt_error err;
    CHECK(dt_world_step(w, &err) == 0 && w->pp.touching[0]);
    double f_el = w->pp.fn_elastic[0], f_min = w->pp.eepa[0].f_min;
    double r_eff = k->a.radius * k->b.radius / (k->a.radius + k->b.radius);
    dt_test_report("F_n^EEPA %.9g N, F_min %.9g N, |S| %.9g N, |M| %.9g N m", f_el, f_min, norm(w->pp.spring),
                   norm(w->pp.rolling));
    CHECK(f_min < -0.5);
    CHECK_REL(norm(w->pp.spring), k->friction * (f_el - f_min), 1e-12);
    CHECK_REL(norm(w->pp.rolling), k->rolling_friction * r_eff * (f_el - f_min), 1e-12);
    pair_close(w, &s);

    /* sticking: the spring of Hertz-Mindlin's k_t scaled by k_sf */
    base.friction = base.rolling_friction = 0.5;
    law_case hertz = base;
    hertz.eepa = NULL;
    law_result ref;
    reference_law(&hertz, &ref);
    w = pair_world(k, &s);
    CHECK(w != NULL);
    CHECK(dt_world_step(w, &err) == 0 && w->pp.touching[0]);
    double scaled[3] = {card.tangential_stiffness_factor * ref.spring[0],
                        card.tangential_stiffness_factor * ref.spring[1],
                        card.tangential_stiffness_factor * ref.spring[2]};
    CHECK_VEC("EEPA sticking spring", w->pp.spring, scaled, 1e-12);
    pair_close(w, &s);
}

/* The damping coefficient 2 c_conv beta of each convention, to the bit:
** c_conv is sqrt(5/6) correctly rounded (edem, liggghts) or 1 (pfc), beta
** the spec's beta(e). The law test above compares to 1e-13 and would not
** see c_conv off in its last digits; the bulk draw-down would, by chaos. */
static void damping_coefficients_are_exact(void)
{
    const dt_convention conventions[] = {DT_CONVENTION_EDEM, DT_CONVENTION_PFC, DT_CONVENTION_LIGGGHTS};
    for (int q = 0; q < 3; q++) {
        law_case base = oblique(dt_convention_name(conventions[q]), conventions[q], 0.5, 0.5);
        const law_case *k = &base;
        dt_scene s;
        dt_world *w = pair_world(k, &s);
        CHECK(w != NULL);
        double beta = -log(k->restitution) / sqrt(log(k->restitution) * log(k->restitution) + M_PI * M_PI);
        double c_conv = conventions[q] == DT_CONVENTION_PFC ? 1.0 : sqrt(5.0 / 6.0);
        for (int pair = 0; pair < 4; pair++) {
            CHECK_MSG(w->params[pair].damp_normal == 2.0 * c_conv * beta &&
                      w->params[pair].damp_tangential == 2.0 * c_conv * beta,
                      "%s, pair %d: damping %.17g / %.17g, expected 2 c beta = %.17g", k->label, pair,
                      w->params[pair].damp_normal, w->params[pair].damp_tangential, 2.0 * c_conv * beta);
        }
        pair_close(w, &s);
    }
}

DT_TESTS(DT_TEST(law_matches_the_reference), DT_TEST(history_is_carried_by_convention),
         DT_TEST(eepa_limits_stand_on_the_force_above_f_min), DT_TEST(damping_coefficients_are_exact))
