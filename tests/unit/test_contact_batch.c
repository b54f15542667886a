/*
** The vectorised contact law (engine/contact_batch.c) against the scalar
** law it is written from (models/contact_law.h), bit for bit.
**
** A full batch runs in the loop's vector body; one lane at a time runs
** its scalar remainder; 7 lanes run a vector body and a remainder of
** another width. Every other round gives all lanes one material pair, so
** that the law's path for a batch of one pair (parameters loaded once) is
** held to the same bits as its path that gathers them per lane. Each must give exactly the bits of dt_contact_law called
** on the lane here, in this file's own scalar build, for every combination
** of the convention rules the law reads (the three conventions and the
** five others a scene's convention_rules can choose), with and without
** rolling resistance, on lanes chosen to take every
** select both ways (sliding and sticking, clamped and not, a zero spring, a
** spring along the normal, pairs with and without rolling, a zero rolling
** friction). The engine's results may then not depend on the vector width,
** on which contacts share a register, or on the machine's instruction set.
*/
#include "engine/contact_batch.h"
#include "engine/world_impl.h"
#include "harness.h"
#include "models/contact_law.h"
#include "models/conventions.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define PAIRS 4  /* material pairs in the table */

/* A small deterministic generator (splitmix64). */
static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state, double lo, double hi)
{
    return lo + (hi - lo) * (double)(next_random(state) >> 11) * 0x1.0p-53;
}

/* Pellet-like pairs: 0 and 1 with rolling resistance (1 with mu_r = 0),
** 2 without, 3 with a large friction; 1 and 3 clamp the normal force. */
static void fill_params(dt_pair_params params[PAIRS])
{
    memset(params, 0, PAIRS * sizeof *params);
    for (int q = 0; q < PAIRS; q++) {
        dt_pair_params *pp = &params[q];
        pp->defined = true;
        pp->model = DT_MODEL_HERTZ_MINDLIN;
        pp->e_star = 1.33e8 * (1.0 + 0.1 * q);
        pp->g_star = 5.3e7 * (1.0 + 0.05 * q);
        pp->damp_normal = 2.0 * 0.9128709291752769 * 0.59;
        pp->damp_tangential = pp->damp_normal;
        pp->root_kt_over_kn = sqrt(4.0 * pp->g_star / pp->e_star);
        pp->friction = q == 3 ? 0.9 : 0.21;
        pp->has_rolling = q != 2;
        pp->clamp_normal = q == 1 || q == 3;
        pp->rolling_friction = q == 0 || q == 3 ? 0.1 : 0.0;
    }
}

/* Lane l's inputs: the geometry of a contact between pellets, its history,
** its material pair. Some lanes are made to hit the selects' edges. */
static void fill_lane(dt_contact_batch *b, int l, uint64_t *state)
{
    double n[3] = {uniform(state, -1, 1), uniform(state, -1, 1), uniform(state, -1, 1)};
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int c = 0; c < 3; c++) n[c] /= len;
    b->nx[l] = n[0]; b->ny[l] = n[1]; b->nz[l] = n[2];
    b->overlap[l] = uniform(state, 1e-7, 2e-4);
    b->r_eff[l] = uniform(state, 2e-3, 6e-3);
    b->m_eff[l] = uniform(state, 1e-3, 2e-2);
    b->arm_i[l] = uniform(state, 4e-3, 6e-3);
    b->arm_j[l] = l % 5 == 0 ? 0.0 : uniform(state, 4e-3, 6e-3);
    /* approach speeds up to 2 m/s: fast separation clamps the normal force */
    double v_scale = l % 3 == 0 ? 2.0 : 0.05;
    b->vx[l] = uniform(state, -v_scale, v_scale);
    b->vy[l] = uniform(state, -v_scale, v_scale);
    b->vz[l] = uniform(state, -v_scale, v_scale);
    b->wx[l] = uniform(state, -50, 50);
    b->wy[l] = uniform(state, -50, 50);
    b->wz[l] = uniform(state, -50, 50);
    /* springs from zero (a new contact) through sticking to far past the limit */
    double s_scale = l % 4 == 0 ? 0.0 : l % 4 == 1 ? 1e-3 : l % 4 == 2 ? 10.0 : 1e3;
    b->sx[l] = uniform(state, -s_scale, s_scale);
    b->sy[l] = uniform(state, -s_scale, s_scale);
    b->sz[l] = uniform(state, -s_scale, s_scale);
    if (l == 7) { b->sx[l] = n[0]; b->sy[l] = n[1]; b->sz[l] = n[2]; }  /* along n: no tangent */
    double m_scale = l % 6 == 0 ? 0.0 : l % 2 ? 1e-6 : 1e-2;
    b->rx[l] = uniform(state, -m_scale, m_scale);
    b->ry[l] = uniform(state, -m_scale, m_scale);
    b->rz[l] = uniform(state, -m_scale, m_scale);
    b->params[l] = (int32_t)(next_random(state) % PAIRS);
    b->contact[l] = l;
}

/* The scalar law on lane l of `in`, in the kernel's form, into lane l of `out`. */
static void scalar_lane(const dt_world *world, const dt_convention_rules *rules, bool rolling,
                        const dt_contact_batch *in, int l, dt_contact_batch *out)
{
    dt_contact_geometry g = {{in->nx[l], in->ny[l], in->nz[l]}, in->overlap[l], in->r_eff[l], in->m_eff[l],
                             {in->vx[l], in->vy[l], in->vz[l]}, {in->wx[l], in->wy[l], in->wz[l]}};
    double spring[3] = {in->sx[l], in->sy[l], in->sz[l]};
    double moment[3] = {0.0, 0.0, 0.0};
    if (rolling) { moment[0] = in->rx[l]; moment[1] = in->ry[l]; moment[2] = in->rz[l]; }
    dt_contact_memory mem = {spring, moment, NULL};
    dt_contact_result r;
    dt_contact_law(&world->params[in->params[l]], rules, &g, mem, world->dt, false, rolling, &r);
    double n_ft[3];
    dt_cross3(g.n, r.f_t, n_ft);
    double f[3], ti[3], tj[3];
    for (int c = 0; c < 3; c++) {
        f[c] = -r.fn_total * g.n[c] + r.f_t[c];
        ti[c] = in->arm_i[l] * n_ft[c] + r.moment[c];
        tj[c] = in->arm_j[l] * n_ft[c] - r.moment[c];
    }
    out->fx[l] = f[0]; out->fy[l] = f[1]; out->fz[l] = f[2];
    out->tix[l] = ti[0]; out->tiy[l] = ti[1]; out->tiz[l] = ti[2];
    out->tjx[l] = tj[0]; out->tjy[l] = tj[1]; out->tjz[l] = tj[2];
    out->fn_elastic[l] = r.fn_elastic;
    out->fn_total[l] = r.fn_total;
    out->slides[l] = r.slides;
    out->clamps[l] = r.clamped;
    out->sx[l] = spring[0]; out->sy[l] = spring[1]; out->sz[l] = spring[2];
    if (rolling) { out->rx[l] = moment[0]; out->ry[l] = moment[1]; out->rz[l] = moment[2]; }
    else { out->rx[l] = in->rx[l]; out->ry[l] = in->ry[l]; out->rz[l] = in->rz[l]; }  /* untouched */
}

/* Every output of lane l, bit for bit; names the first that differs. */
static bool lanes_equal(const dt_contact_batch *a, const dt_contact_batch *b, int l, const char **field)
{
    static const struct { const char *name; size_t offset; } outputs[] = {
#define OUT(f) {#f, offsetof(dt_contact_batch, f)}
        OUT(fx), OUT(fy), OUT(fz), OUT(tix), OUT(tiy), OUT(tiz), OUT(tjx), OUT(tjy), OUT(tjz),
        OUT(fn_elastic), OUT(fn_total), OUT(slides), OUT(clamps),
        OUT(sx), OUT(sy), OUT(sz), OUT(rx), OUT(ry), OUT(rz),
#undef OUT
    };
    for (size_t q = 0; q < sizeof outputs / sizeof outputs[0]; q++) {
        const double *x = (const double *)((const char *)a + outputs[q].offset);
        const double *y = (const double *)((const char *)b + outputs[q].offset);
        if (memcmp(&x[l], &y[l], sizeof(double)) != 0) {
            dt_test_report("%s: %a, scalar law %a", outputs[q].name, y[l], x[l]);
            *field = outputs[q].name;
            return false;
        }
    }
    return true;
}

/* Run `count` lanes from `first` of `in` as one batch through the world's
** kernel, into the same lanes of `out`. */
static void run_lanes(const dt_world *world, const dt_contact_batch *in, int first, int count,
                      dt_contact_batch *out, dt_contact_batch *scratch)
{
    memset(scratch, 0, sizeof *scratch);
    scratch->count = count;
    for (int l = 0; l < count; l++) {
        int s = first + l;
#define COPY(f) scratch->f[l] = in->f[s]
        COPY(contact); COPY(params); COPY(nx); COPY(ny); COPY(nz); COPY(overlap); COPY(r_eff);
        COPY(m_eff); COPY(arm_i); COPY(arm_j); COPY(vx); COPY(vy); COPY(vz); COPY(wx); COPY(wy);
        COPY(wz); COPY(sx); COPY(sy); COPY(sz); COPY(rx); COPY(ry); COPY(rz);
#undef COPY
    }
    dt_batch_law_for(world)(world, NULL, scratch);
    for (int l = 0; l < count; l++) {
        int s = first + l;
#define BACK(f) out->f[s] = scratch->f[l]
        BACK(fx); BACK(fy); BACK(fz); BACK(tix); BACK(tiy); BACK(tiz); BACK(tjx); BACK(tjy); BACK(tjz);
        BACK(fn_elastic); BACK(fn_total); BACK(slides); BACK(clamps);
        BACK(sx); BACK(sy); BACK(sz); BACK(rx); BACK(ry); BACK(rz);
#undef BACK
    }
}

static dt_contact_batch in_lanes, reference, batched, scratch;

static void batch_equals_scalar_law(void)
{
    dt_pair_params params[PAIRS];
    fill_params(params);
    int slid = 0, stuck = 0, clamped = 0, rolling_limited = 0, compared = 0;
    for (int combination = 0; combination < 8; combination++)
        for (int rolling = 0; rolling <= 1; rolling++) {
            dt_world world;
            memset(&world, 0, sizeof world);
            world.rules = (dt_convention_rules){.damping_factor = SQRT_5_6,
                                                .displacement_history = combination & 4,
                                                .limit_includes_damping = combination & 2,
                                                .rotate_rolling = combination & 1};
            world.params = params;
            world.dt = 2e-5;
            world.has_rolling = rolling;
            const dt_convention_rules *rules = &world.rules;
            uint64_t state = 12345u + 7u * (uint64_t)combination + (uint64_t)rolling;
            for (int round = 0; round < 40; round++) {
                memset(&in_lanes, 0, sizeof in_lanes);
                for (int l = 0; l < DT_BATCH_LANES; l++) fill_lane(&in_lanes, l, &state);
                if (round % 2)
                    for (int l = 0; l < DT_BATCH_LANES; l++) in_lanes.params[l] = round / 2 % PAIRS;
                for (int l = 0; l < DT_BATCH_LANES; l++) scalar_lane(&world, rules, rolling, &in_lanes, l, &reference);
                /* all lanes at once, one at a time, and in sevens */
                const int widths[] = {DT_BATCH_LANES, 1, 7};
                for (int wi = 0; wi < 3; wi++) {
                    for (int first = 0; first < DT_BATCH_LANES; first += widths[wi]) {
                        int count = DT_BATCH_LANES - first < widths[wi] ? DT_BATCH_LANES - first : widths[wi];
                        run_lanes(&world, &in_lanes, first, count, &batched, &scratch);
                    }
                    for (int l = 0; l < DT_BATCH_LANES; l++) {
                        const char *field = "";
                        CHECK_MSG(lanes_equal(&reference, &batched, l, &field),
                                  "rules %d%d%d (history, limit, rolling), rolling %d, round %d, batches of %d: lane "
                                  "%d's %s differs from the scalar law", (combination >> 2) & 1, (combination >> 1) & 1,
                                  combination & 1, rolling, round, widths[wi], l, field);
                        compared++;
                    }
                }
                for (int l = 0; l < DT_BATCH_LANES; l++) {
                    if (reference.slides[l] == 1.0) slid++; else stuck++;
                    if (reference.clamps[l] == 1.0) clamped++;
                    double m2 = reference.rx[l] * reference.rx[l] + reference.ry[l] * reference.ry[l] +
                                reference.rz[l] * reference.rz[l];
                    if (rolling && params[in_lanes.params[l]].rolling_friction > 0.0 && m2 > 0.0 &&
                        in_lanes.rx[l] != 0.0)
                        rolling_limited++;
                }
            }
        }
    dt_test_report("%d lanes compared: %d sliding, %d sticking, %d clamped, %d with a rolling moment",
                   compared, slid, stuck, clamped, rolling_limited);
    /* the lanes took every select both ways */
    CHECK(slid > 100 && stuck > 100 && clamped > 20 && rolling_limited > 100);
}

DT_TESTS(DT_TEST(batch_equals_scalar_law))
