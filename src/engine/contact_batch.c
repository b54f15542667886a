/*
** The vector loops over a contact batch (contact_batch.h), each compiled
** for three instruction sets (common/vector_clones.h). The loops hold no
** branches on lane data (the law is written with selects), which is what
** lets the compiler vectorise them.
*/
#include "engine/contact_batch.h"
#include "common/vector_clones.h"

#include <math.h>

#include "models/contact_law.h"
#include "models/vec3.h"

DT_VECTOR_CLONES(extern, dt_batch_pair_geometry, (dt_contact_batch *b), (b))
{
    for (int l = 0; l < b->count; l++) {
        double d[3] = {b->nx[l], b->ny[l], b->nz[l]};
        double ri = b->ri[l], rj = b->rj[l], sum = ri + rj;
        double dist = sqrt(dt_dot3(d, d)), inv_dist = 1.0 / dist;
        double n[3] = {d[0] * inv_dist, d[1] * inv_dist, d[2] * inv_dist};
        double overlap = sum - dist;
        double mi = b->mi[l], mj = b->mj[l];
        double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
        double wi[3] = {b->wx[l], b->wy[l], b->wz[l]}, wj[3] = {b->wjx[l], b->wjy[l], b->wjz[l]};
        double wi_n[3], wj_n[3];
        dt_cross3(wi, n, wi_n);
        dt_cross3(wj, n, wj_n);
        b->nx[l] = n[0]; b->ny[l] = n[1]; b->nz[l] = n[2];
        b->overlap[l] = overlap;
        b->r_eff[l] = ri * rj / sum;
        b->m_eff[l] = mi * mj / (mi + mj);
        b->arm_i[l] = arm_i;
        b->arm_j[l] = arm_j;
        b->vx[l] = b->vx[l] + arm_i * wi_n[0] + arm_j * wj_n[0];
        b->vy[l] = b->vy[l] + arm_i * wi_n[1] + arm_j * wj_n[1];
        b->vz[l] = b->vz[l] + arm_i * wi_n[2] + arm_j * wj_n[2];
        b->wx[l] = wi[0] - wj[0]; b->wy[l] = wi[1] - wj[1]; b->wz[l] = wi[2] - wj[2];
    }
}

/* The law in every lane, for constant (rules, eepa, rolling).
** uniform: every lane has lane 0's material pair, whose parameters are
** then loaded once instead of gathered per lane from the table (a gather
** is a scalar load per lane and field: 1.0 M of the settled bench bed's
** 16.4 M instructions per step, callgrind). */
__attribute__((always_inline)) static inline void batch_law(const dt_world *world, dt_contact_list *list,
                                                            dt_contact_batch *restrict b,
                                                            const dt_convention_rules *rules, const bool eepa,
                                                            const bool rolling, const bool uniform)
{
    /* restrict: the pair table and the batch never overlap, which the
    ** vectoriser must know to gather from the table */
    const dt_pair_params *restrict params = world->params;
    const dt_pair_params *restrict shared = &params[b->params[0]];
    const double dt = world->dt;
    for (int l = 0; l < b->count; l++) {
        dt_contact_geometry g = {
            .n = {b->nx[l], b->ny[l], b->nz[l]},
            .overlap = b->overlap[l], .r_eff = b->r_eff[l], .m_eff = b->m_eff[l],
            .v_rel = {b->vx[l], b->vy[l], b->vz[l]},
            .w_rel = {b->wx[l], b->wy[l], b->wz[l]},
        };
        double spring[3] = {b->sx[l], b->sy[l], b->sz[l]};
        double moment[3] = {0.0, 0.0, 0.0};
        if (rolling) { moment[0] = b->rx[l]; moment[1] = b->ry[l]; moment[2] = b->rz[l]; }
        dt_contact_memory mem = {spring, moment, eepa ? &list->eepa[b->contact[l]] : NULL};
        dt_contact_result r;
        dt_contact_law(uniform ? shared : &params[b->params[l]], rules, &g, mem, dt, eepa, rolling, &r);
        double n_ft[3];
        dt_cross3(g.n, r.f_t, n_ft);
        double arm_i = b->arm_i[l], arm_j = b->arm_j[l];
        b->fx[l] = -r.fn_total * g.n[0] + r.f_t[0];
        b->fy[l] = -r.fn_total * g.n[1] + r.f_t[1];
        b->fz[l] = -r.fn_total * g.n[2] + r.f_t[2];
        b->tix[l] = arm_i * n_ft[0] + r.moment[0];
        b->tiy[l] = arm_i * n_ft[1] + r.moment[1];
        b->tiz[l] = arm_i * n_ft[2] + r.moment[2];
        b->tjx[l] = arm_j * n_ft[0] - r.moment[0];
        b->tjy[l] = arm_j * n_ft[1] - r.moment[1];
        b->tjz[l] = arm_j * n_ft[2] - r.moment[2];
        b->fn_elastic[l] = r.fn_elastic;
        b->fn_total[l] = r.fn_total;
        b->slides[l] = r.slides;
        b->clamps[l] = r.clamped;
        b->sx[l] = spring[0]; b->sy[l] = spring[1]; b->sz[l] = spring[2];
        if (rolling) { b->rx[l] = moment[0]; b->ry[l] = moment[1]; b->rz[l] = moment[2]; }
    }
}

/* Whether every lane has lane 0's material pair (a bed of one material
** against one wall material: every batch). */
__attribute__((always_inline)) static inline bool one_pair(const dt_contact_batch *b)
{
    int32_t first = b->params[0], differ = 0;
    for (int l = 1; l < b->count; l++) differ |= b->params[l] ^ first;
    return differ == 0;
}

#define DT_BATCH_LAW(name, rules, eepa, rolling)                                                \
    DT_VECTOR_CLONES(static, name, (const dt_world *world, dt_contact_list *list,              \
                                    dt_contact_batch *batch), (world, list, batch))             \
    {                                                                                           \
        if (one_pair(batch))                                                                    \
            batch_law(world, list, batch, &rules, eepa, rolling, true);                         \
        else                                                                                    \
            batch_law(world, list, batch, &rules, eepa, rolling, false);                        \
    }
/* The kernels are compiled once per combination of the rules the law reads
** (history H, limit L, rolling R, each 0 or 1), not per convention: a
** convention is one combination (edem and pfc the same one: they differ in
** the damping factor alone, which world.c folds into the pair parameters),
** and a scene's convention_rules may choose any other. The four (eepa,
** rolling) kernels of one combination: */
#define DT_BATCH_LAWS(H, L, R)                                                                  \
    /* damping_factor stays 0: the law never reads it (world.c folds the    \
    ** row's into the pair parameters) */                                   \
    static const dt_convention_rules rules_##H##L##R = {                                       \
        .displacement_history = H, .limit_includes_damping = L, .rotate_rolling = R};          \
    DT_BATCH_LAW(law_##H##L##R##_hertz, rules_##H##L##R, false, false)                         \
    DT_BATCH_LAW(law_##H##L##R##_hertz_rolling, rules_##H##L##R, false, true)                  \
    DT_BATCH_LAW(law_##H##L##R##_eepa, rules_##H##L##R, true, false)                           \
    DT_BATCH_LAW(law_##H##L##R##_eepa_rolling, rules_##H##L##R, true, true)
DT_BATCH_LAWS(0, 0, 0)
DT_BATCH_LAWS(0, 0, 1)
DT_BATCH_LAWS(0, 1, 0)
DT_BATCH_LAWS(0, 1, 1)
DT_BATCH_LAWS(1, 0, 0)
DT_BATCH_LAWS(1, 0, 1)
DT_BATCH_LAWS(1, 1, 0)
DT_BATCH_LAWS(1, 1, 1)

#define DT_LAW_ROW(H, L, R)                                                                     \
    [H][L][R] = {{law_##H##L##R##_hertz, law_##H##L##R##_hertz_rolling},                       \
                 {law_##H##L##R##_eepa, law_##H##L##R##_eepa_rolling}}
/* Indexed by [history][limit][rolling][has_eepa][has_rolling]. */
static const dt_batch_law law_table[2][2][2][2][2] = {
    DT_LAW_ROW(0, 0, 0), DT_LAW_ROW(0, 0, 1), DT_LAW_ROW(0, 1, 0), DT_LAW_ROW(0, 1, 1),
    DT_LAW_ROW(1, 0, 0), DT_LAW_ROW(1, 0, 1), DT_LAW_ROW(1, 1, 0), DT_LAW_ROW(1, 1, 1),
};

dt_batch_law dt_batch_law_for(const dt_world *world)
{
    const dt_convention_rules *r = &world->rules;
    return law_table[r->displacement_history][r->limit_includes_damping][r->rotate_rolling][world->has_eepa]
                    [world->has_rolling];
}
