/*
** The two peer dialects of the deck writer (deck_internal.h): LIGGGHTS 3.8
** (pair_style gran, material properties per atom type, mesh walls for the
** rectangles) and LAMMPS (pair_style granular, one pair_coeff per type
** pair, primitive walls only). docs/peers.md gives the mapping of each
** parameter and why.
*/
#include "common/out_file.h"
#include "peers/deck_internal.h"
#include "demtrace/convert.h"

#include <math.h>
#include <string.h>

/* ---- LIGGGHTS ---------------------------------------------------------- */

/* LIGGGHTS takes a restitution per type pair and damps with beta(e) and
** sqrt(5/6) (normal_model_hertz.h): a scene's beta is passed as the e that
** gives it. A pair that never touches gets e = 1 and mu = 0. */
static double pair_restitution(const dt_interaction *in)
{
    if (!in) return 1.0;
    return in->beta_normal == dt_damping_ratio(in->restitution) ? in->restitution
                                                                 : dt_restitution_of_beta(in->beta_normal);
}

/* limitForce on is LIGGGHTS' clamp of the total normal force at >= 0
** (normal_model_hertz.h); it is a setting of the whole pair style, so
** liggghts_check refuses a scene where only some pairs clamp. */
static const char *liggghts_model(const dt_deck *d)
{
    static const char *const text[2][2] = {
        {"model hertz tangential history", "model hertz tangential history limitForce on"},
        {"model hertz tangential history rolling_friction epsd2",
         "model hertz tangential history rolling_friction epsd2 limitForce on"}};
    return text[d->rolling][d->clamp];
}

/* LIGGGHTS 3.8 refuses a coefficientRestitution outside (0.05, 1]
** (global_properties.cpp). */
static int liggghts_check(const dt_deck *d, dt_error *err)
{
    for (int a = 1; a <= d->type_count; a++)
        for (int b = a; b <= d->type_count; b++) {
            const dt_interaction *in = d->pair[a][b];
            if (in && in->clamp_normal_force != d->clamp)
                return dt_fail(err, DT_ERR_INPUT, "%s: the %s-%s interaction does not clamp the normal force "
                               "while another does; LIGGGHTS' limitForce holds for every pair, expected "
                               "clamp_normal_force the same in every interaction", d->scene->source_path,
                               d->scene->materials[d->material_of_type[a]].name,
                               d->scene->materials[d->material_of_type[b]].name);
            double e = pair_restitution(in);
            if (!(e > 0.05))
                return dt_fail(err, DT_ERR_INPUT, "%s: the %s-%s restitution %.6g is outside LIGGGHTS 3.8's "
                               "range (0.05, 1]; expected e > 0.05", d->scene->source_path,
                               d->scene->materials[d->material_of_type[a]].name,
                               d->scene->materials[d->material_of_type[b]].name, e);
        }
    return 0;
}

static void liggghts_header(const dt_deck *d, FILE *f)
{
    (void)d;
    fputs("atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\n"
          "units si\n", f);
}

static void type_matrix(const dt_deck *d, FILE *f, const char *fix, const char *property, int which)
{
    fprintf(f, "fix %s all property/global %s peratomtypepair %d", fix, property, d->type_count);
    for (int a = 1; a <= d->type_count; a++)
        for (int b = 1; b <= d->type_count; b++) {
            const dt_interaction *in = d->pair[a][b];
            double v = which == 0 ? pair_restitution(in) : !in ? 0.0 : which == 1 ? in->friction
                                                                 : in->has_rolling ? in->rolling_friction : 0.0;
            fprintf(f, " %.17g", v);
        }
    fputc('\n', f);
}

static int liggghts_interactions(const dt_deck *d, FILE *f, dt_error *err)
{
    (void)err;
    const dt_scene *s = d->scene;
    fputs("fix m1 all property/global youngsModulus peratomtype", f);
    for (int t = 1; t <= d->type_count; t++) fprintf(f, " %.17g", s->materials[d->material_of_type[t]].youngs_modulus);
    fputs("\nfix m2 all property/global poissonsRatio peratomtype", f);
    for (int t = 1; t <= d->type_count; t++) fprintf(f, " %.17g", s->materials[d->material_of_type[t]].poisson);
    fputc('\n', f);
    type_matrix(d, f, "m3", "coefficientRestitution", 0);
    type_matrix(d, f, "m4", "coefficientFriction", 1);
    if (d->rolling) type_matrix(d, f, "m5", "coefficientRollingFriction", 2);
    fprintf(f, "pair_style gran %s\npair_coeff * *\n\n", liggghts_model(d));
    return 0;
}

/* A rectangle as an ASCII STL of two triangles. */
static int write_stl(const dt_deck *d, const dt_wall_def *w, dt_error *err)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.stl", d->dir, w->name);
    dt_out_file out;
    if (dt_out_file_open(&out, path, "the wall's mesh", err)) return -1;
    FILE *f = out.f;
    const double *n = w->normal, *u = w->axis_u;
    double v[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
    double corner[4][3];
    static const int su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
    for (int k = 0; k < 4; k++)
        for (int c = 0; c < 3; c++) corner[k][c] = w->point[c] + su[k] * w->half_u * u[c] + sv[k] * w->half_v * v[c];
    static const int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
    fprintf(f, "solid %s\n", w->name);
    for (int t = 0; t < 2; t++) {
        fprintf(f, "  facet normal %.17g %.17g %.17g\n    outer loop\n", n[0], n[1], n[2]);
        for (int k = 0; k < 3; k++) {
            const double *p = corner[tri[t][k]];
            fprintf(f, "      vertex %.17g %.17g %.17g\n", p[0], p[1], p[2]);
        }
        fputs("    endloop\n  endfacet\n", f);
    }
    fprintf(f, "endsolid %s\n", w->name);
    return dt_out_file_commit(&out, err);
}

static int liggghts_walls(const dt_deck *d, FILE *f, dt_error *err)
{
    const dt_scene *s = d->scene;
    int meshes = 0;
    for (int k = 0; k < s->wall_count; k++) {
        const dt_wall_def *w = &s->walls[k];
        int axis;
        if (w->kind == DT_WALL_PLANE) {
            const char *name = dt_deck_axis(w->normal, &axis);
            /* a primitive plane acts on both sides; the particles are on the free side */
            fprintf(f, "fix %s all wall/gran %s primitive type %d %splane %.17g\n", w->name, liggghts_model(d),
                    dt_deck_wall_type(d, w), name, w->point[axis]);
            continue;
        }
        if (write_stl(d, w, err) < 0) return -1;
        fprintf(f, "fix %s all mesh/surface file %s.stl type %d\n", w->name, w->name, dt_deck_wall_type(d, w));
        meshes++;
    }
    if (meshes) {
        fprintf(f, "fix rectangles all wall/gran %s mesh n_meshes %d meshes", liggghts_model(d), meshes);
        for (int k = 0; k < s->wall_count; k++)
            if (s->walls[k].kind == DT_WALL_RECTANGLE) fprintf(f, " %s", s->walls[k].name);
        fputc('\n', f);
    }
    return 0;
}

/* Moving rectangles: fix move/mesh for the chunks in which they move. */
static void liggghts_chunk(const dt_deck *d, FILE *f, int chunk, long long first_step)
{
    const dt_scene *s = d->scene;
    for (int k = 0; k < s->wall_count; k++) {
        const dt_wall_def *w = &s->walls[k];
        if (w->kind != DT_WALL_RECTANGLE || w->motion_count == 0) continue;
        double v[3], before[3] = {0, 0, 0};
        dt_deck_wall_velocity(d, w, first_step, v);
        if (chunk > 0) dt_deck_wall_velocity(d, w, dt_deck_previous_first(d, chunk), before);
        if (memcmp(v, before, sizeof v) == 0) continue;
        if (before[0] || before[1] || before[2]) fprintf(f, "unfix move_%s\n", w->name);
        if (v[0] || v[1] || v[2])
            fprintf(f, "fix move_%s all move/mesh mesh %s linear %.17g %.17g %.17g\n", w->name, w->name, v[0], v[1],
                    v[2]);
    }
}

/* ---- LAMMPS ------------------------------------------------------------ */

/* Tsuji's alpha(e) (LAMMPS pair granular, damping tsuji). */
static double tsuji_alpha(double e)
{
    static const double c[7] = {1.2728, -4.2783, 11.087, -22.348, 27.467, -18.022, 4.8218};
    double a = 0.0;
    for (int k = 6; k >= 0; k--) a = a * e + c[k];
    return a;
}

/* LAMMPS damps with eta_n = alpha sqrt(m* k) with k = (4/3) E* a; demtrace's
** edem and liggghts conventions with 2 sqrt(5/6) beta sqrt(m* 2 E* a). They
** agree when alpha = sqrt(5) beta: the e whose Tsuji alpha that is (alpha
** decreases on [0, 1]; bisection). -1 when alpha(0) is not enough. */
static double tsuji_restitution(double beta)
{
    double target = sqrt(5.0) * beta;
    if (target > tsuji_alpha(0.0)) return -1.0;
    double lo = 0.0, hi = 1.0;
    for (int k = 0; k < 200; k++) {
        double mid = 0.5 * (lo + hi);
        if (tsuji_alpha(mid) > target) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

typedef struct lammps_model {
    double e_mod, poisson, friction, x_tangential, tsuji_e, k_roll, mu_r;
    bool damped, rolling, clamp;
} lammps_model;

static int lammps_model_of(const dt_deck *d, lammps_model *out, dt_error *err)
{
    const dt_scene *s = d->scene;
    const dt_material *m = &s->materials[d->material_of_type[1]];
    const dt_interaction *in = d->pair[1][1];
    if (!in) return dt_fail(err, DT_ERR_INPUT, "%s: no interaction for %s with itself", s->source_path, m->name);
    double e_star = m->youngs_modulus / (2.0 * (1.0 - m->poisson * m->poisson));
    double g_star = m->shear_modulus / (2.0 * (2.0 - m->poisson));
    *out = (lammps_model){.e_mod = m->youngs_modulus, .poisson = m->poisson, .friction = in->friction,
                          /* eta_t = x eta_n with x = sqrt(k_t / k_n) = sqrt(4 G* / E*) */
                          .x_tangential = sqrt(4.0 * g_star / e_star), .damped = in->beta_normal > 0.0,
                          .rolling = in->has_rolling, .mu_r = in->rolling_friction,
                          .clamp = in->clamp_normal_force};
    if (out->damped) {
        out->tsuji_e = tsuji_restitution(in->beta_normal);
        if (out->tsuji_e < 0)
            return dt_fail(err, DT_ERR_INPUT, "%s: interactions: beta %.6g needs a Tsuji alpha of sqrt(5) beta = "
                           "%.6g, above alpha(e = 0) = %.6g, the most LAMMPS' damping tsuji gives; no damping of "
                           "LAMMPS 2021 reproduces it (expected beta <= %.6g, e >= %.6g)", s->source_path,
                           in->beta_normal, sqrt(5.0) * in->beta_normal, tsuji_alpha(0.0),
                           tsuji_alpha(0.0) / sqrt(5.0), dt_restitution_of_beta(tsuji_alpha(0.0) / sqrt(5.0)));
    }
    if (out->rolling) {
        /* sds has a constant k_roll; type C has k_t R*^2 = 8 G* a R*^2: take a
        ** of particle 0 resting on a wall (or a like particle) under its weight */
        const dt_particle_def *p = &s->particles[0];
        double g = s->gravity_count ? sqrt(s->gravity[0].g[0] * s->gravity[0].g[0] +
                                           s->gravity[0].g[1] * s->gravity[0].g[1] +
                                           s->gravity[0].g[2] * s->gravity[0].g[2]) : 0.0;
        if (g == 0.0)
            return dt_fail(err, DT_ERR_INPUT, "%s: rolling resistance needs gravity for LAMMPS: its rolling sds "
                           "stiffness is fixed at the type C stiffness of a particle resting under its weight",
                           s->source_path);
        double r_eff = s->wall_count ? p->radius : 0.5 * p->radius;
        double mass = 4.0 / 3.0 * M_PI * p->radius * p->radius * p->radius * m->density;
        double overlap = pow(3.0 * mass * g / (4.0 * e_star * sqrt(r_eff)), 2.0 / 3.0);
        out->k_roll = 8.0 * g_star * sqrt(r_eff * overlap);
    }
    return 0;
}

static int lammps_check(const dt_deck *d, dt_error *err)
{
    const dt_scene *s = d->scene;
    if (d->type_count != 1)
        return dt_fail(err, DT_ERR_INPUT, "%s: %d materials; the LAMMPS deck takes one material for particles and "
                       "walls (pair_coeff mixing of hertz/material is not mapped), expected one",
                       s->source_path, d->type_count);
    for (int k = 0; k < s->wall_count; k++)
        if (s->walls[k].kind == DT_WALL_RECTANGLE)
            return dt_fail(err, DT_ERR_INPUT, "%s: wall %s is a rectangle; the LAMMPS deck has plane walls only "
                           "(use --code liggghts, which has mesh walls)", s->source_path, s->walls[k].name);
    lammps_model m;
    return lammps_model_of(d, &m, err);
}

static void lammps_header(const dt_deck *d, FILE *f)
{
    (void)d;
    fputs("atom_style sphere\nboundary f f f\nnewton off\ncomm_modify vel yes\nunits si\n", f);
}

static void lammps_model_text(const lammps_model *m, FILE *f)
{
    if (m->damped)
        fprintf(f, "hertz/material %.17g %.17g %.17g tangential mindlin NULL %.17g %.17g damping tsuji", m->e_mod,
                m->tsuji_e, m->poisson, m->x_tangential, m->friction);
    else  /* e = 1: velocity damping with eta = 0 is no damping at all */
        fprintf(f, "hertz/material %.17g 0 %.17g tangential mindlin NULL 0 %.17g damping velocity", m->e_mod,
                m->poisson, m->friction);
    if (m->rolling) fprintf(f, " rolling sds %.17g 0 %.17g", m->k_roll, m->mu_r);
    /* LAMMPS' clamp of the total normal force at >= 0 (pair granular) */
    if (m->clamp) fputs(" limit_damping", f);
}

static int lammps_interactions(const dt_deck *d, FILE *f, dt_error *err)
{
    lammps_model m;
    if (lammps_model_of(d, &m, err) < 0) return -1;
    fputs("pair_style granular\npair_coeff * * ", f);
    lammps_model_text(&m, f);
    fputs("\n\n", f);
    return 0;
}

static int lammps_walls(const dt_deck *d, FILE *f, dt_error *err)
{
    lammps_model m;
    if (lammps_model_of(d, &m, err) < 0) return -1;
    for (int k = 0; k < d->scene->wall_count; k++) {
        const dt_wall_def *w = &d->scene->walls[k];
        int axis;
        const char *name = dt_deck_axis(w->normal, &axis);
        fprintf(f, "fix %s all wall/gran granular ", w->name);
        lammps_model_text(&m, f);
        /* the solid is behind the normal: a lower wall for +axis, an upper for -axis */
        if (w->normal[axis] > 0) fprintf(f, " %splane %.17g NULL\n", name, w->point[axis]);
        else fprintf(f, " %splane NULL %.17g\n", name, w->point[axis]);
    }
    return 0;
}

const dt_deck_dialect dt_deck_dialects[DT_PEER_COUNT] = {
    [DT_PEER_LIGGGHTS] = {"liggghts", "liggghts -in in.deck", liggghts_check, liggghts_header, "format",
                          liggghts_interactions, liggghts_walls, liggghts_chunk},
    [DT_PEER_LAMMPS] = {"lammps", "lmp -in in.deck", lammps_check, lammps_header, "format line", lammps_interactions,
                        lammps_walls, NULL},
};
