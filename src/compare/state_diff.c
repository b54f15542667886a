/*
** Field-by-field comparison of two worlds (see state_diff.h): what differs,
** where first, by how much, and the norms of the differences.
*/
#include "compare/state_diff.h"

#include <math.h>
#include <string.h>

uint64_t dt_ulp_distance(double a, double b)
{
    if (isnan(a) || isnan(b)) return UINT64_MAX;
    /* Map the sign-magnitude bits onto a monotonic integer line: negative
    ** values count down from 0, so -0 and +0 meet at 0. */
    int64_t ia, ib;
    memcpy(&ia, &a, sizeof ia);
    memcpy(&ib, &b, sizeof ib);
    if (ia < 0) ia = INT64_MIN - ia;
    if (ib < 0) ib = INT64_MIN - ib;
    return ia >= ib ? (uint64_t)ia - (uint64_t)ib : (uint64_t)ib - (uint64_t)ia;
}

static bool same_bits(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static dt_value_diff value_diff(dt_item_kind kind, int index, const char *field, double a, double b)
{
    double larger = fmax(fabs(a), fabs(b));
    double abs_diff = fabs(a - b);
    return (dt_value_diff){.kind = kind, .index = index, .field = field, .a = a, .b = b,
                           .abs_diff = abs_diff, .rel_diff = larger > 0 ? abs_diff / larger : 0,
                           .ulps = dt_ulp_distance(a, b)};
}

/* Record one differing value; returns 1 so callers can count items. */
static int note(dt_diff_group *g, dt_value_diff d)
{
    g->values++;
    if (g->listed < DT_DIFF_LIST) g->first[g->listed++] = d;
    if (g->values == 1 || !(d.abs_diff <= g->largest.abs_diff)) g->largest = d;
    return 1;
}

static const char *const particle_fields[3][3] = {
    {"x", "y", "z"}, {"vx", "vy", "vz"}, {"wx", "wy", "wz"},
};

static void particle_arrays(const dt_particles *p, const double *out[3][3])
{
    const double *arrays[3][3] = {{p->px, p->py, p->pz}, {p->vx, p->vy, p->vz},
                                  {p->wx, p->wy, p->wz}};
    memcpy(out, arrays, sizeof arrays);
}

void dt_state_norms(const dt_world *a, const dt_world *b, dt_state_diff *out)
{
    const double *fa[3][3], *fb[3][3];
    particle_arrays(&a->particles, fa);
    particle_arrays(&b->particles, fb);
    int n = a->particles.count < b->particles.count ? a->particles.count : b->particles.count;
    double max[3] = {0, 0, 0}, sum[3] = {0, 0, 0};
    for (int k = 0; k < n; k++)
        for (int g = 0; g < 3; g++) {
            double d2 = 0;
            for (int c = 0; c < 3; c++) {
                double d = fa[g][c][k] - fb[g][c][k];
                d2 += d * d;
            }
            sum[g] += d2;
            double d = sqrt(d2);
            if (!(d <= max[g])) max[g] = d;  /* a NaN wins */
        }
    double count = n > 0 ? (double)n : 1;
    out->particles = n;
    out->position_max = max[0], out->position_rms = sqrt(sum[0] / count);
    out->velocity_max = max[1], out->velocity_rms = sqrt(sum[1] / count);
    out->rotation_max = max[2], out->rotation_rms = sqrt(sum[2] / count);
}

static void compare_particles(const dt_world *a, const dt_world *b, dt_state_diff *out)
{
    const double *fa[3][3], *fb[3][3];
    particle_arrays(&a->particles, fa);
    particle_arrays(&b->particles, fb);
    for (int k = 0; k < out->particles; k++)
        for (int g = 0; g < 3; g++) {
            int differs = 0;
            for (int c = 0; c < 3; c++)
                if (!same_bits(fa[g][c][k], fb[g][c][k]))
                    differs |= note(&out->group[g], value_diff(DT_ITEM_PARTICLE, k, particle_fields[g][c],
                                                               fa[g][c][k], fb[g][c][k]));
            out->group[g].items += differs;
        }
}

static void compare_walls(const dt_world *a, const dt_world *b, dt_state_diff *out)
{
    static const char *const names[6] = {"point.x", "point.y", "point.z",
                                         "velocity.x", "velocity.y", "velocity.z"};
    int n = a->wall_count < b->wall_count ? a->wall_count : b->wall_count;
    dt_diff_group *g = &out->group[DT_HASH_WALLS];
    for (int w = 0; w < n; w++) {
        int differs = 0;
        for (int c = 0; c < 6; c++) {
            double va = c < 3 ? a->walls[w].point[c] : a->walls[w].velocity[c - 3];
            double vb = c < 3 ? b->walls[w].point[c] : b->walls[w].velocity[c - 3];
            if (!same_bits(va, vb)) differs |= note(g, value_diff(DT_ITEM_WALL, w, names[c], va, vb));
        }
        g->items += differs;
    }
}

/* The history values of contact k, in canonical order, with their names. */
#define HISTORY_MAX 15
static int history(const dt_contact_list *l, int k, bool rolling, bool eepa, double *values,
                   const char **names)
{
    static const char *const spring[3] = {"spring.x", "spring.y", "spring.z"};
    static const char *const roll[3] = {"rolling.x", "rolling.y", "rolling.z"};
    static const char *const eepa_names[6] = {"eepa.delta_e", "eepa.delta_p^m", "eepa.delta_prev",
                                              "eepa.f_min", "eepa.k_a", "eepa.branch"};
    int n = 0;
    for (int c = 0; c < 3; c++) names[n] = spring[c], values[n++] = l->spring[3 * k + c];
    if (rolling)
        for (int c = 0; c < 3; c++) names[n] = roll[c], values[n++] = l->rolling[3 * k + c];
    if (eepa) {
        const dt_eepa_state *e = &l->eepa[k];
        double v[6] = {e->delta_e, e->delta_p_m, e->delta_prev, e->f_min, e->k_a, (double)e->branch};
        for (int c = 0; c < 6; c++) names[n] = eepa_names[c], values[n++] = v[c];
    }
    return n;
}

static int next_live(const dt_contact_list *l, int k)
{
    while (k < l->count && !l->touching[k]) k++;
    return k;
}

static void keep_only(dt_contact_key *list, int *listed, long *count, const dt_contact_list *l, int k,
                      bool wall)
{
    (*count)++;
    if (*listed < DT_DIFF_LIST) list[(*listed)++] = (dt_contact_key){l->i[k], l->j[k], wall};
}

/* Merge-join of two (i, j)-sorted lists over their live contacts. */
static void compare_list(const dt_world *a, const dt_world *b, const dt_contact_list *la,
                         const dt_contact_list *lb, bool wall, dt_state_diff *out)
{
    bool rolling = a->has_rolling && b->has_rolling, eepa = a->has_eepa && b->has_eepa;
    dt_diff_group *g = &out->group[DT_HASH_CONTACTS];
    int ka = next_live(la, 0), kb = next_live(lb, 0);
    while (ka < la->count || kb < lb->count) {
        int order;
        if (ka >= la->count) order = 1;
        else if (kb >= lb->count) order = -1;
        else if (la->i[ka] != lb->i[kb]) order = la->i[ka] < lb->i[kb] ? -1 : 1;
        else order = la->j[ka] == lb->j[kb] ? 0 : (la->j[ka] < lb->j[kb] ? -1 : 1);
        if (order < 0) {
            keep_only(out->first_only_a, &out->listed_only_a, &out->only_a, la, ka, wall);
            out->contacts_a++;
            ka = next_live(la, ka + 1);
            continue;
        }
        if (order > 0) {
            keep_only(out->first_only_b, &out->listed_only_b, &out->only_b, lb, kb, wall);
            out->contacts_b++;
            kb = next_live(lb, kb + 1);
            continue;
        }
        double va[HISTORY_MAX], vb[HISTORY_MAX];
        const char *names[HISTORY_MAX], *unused[HISTORY_MAX];
        int n = history(la, ka, rolling, eepa, va, names);
        history(lb, kb, rolling, eepa, vb, unused);
        int differs = 0;
        for (int c = 0; c < n; c++) {
            if (same_bits(va[c], vb[c])) continue;
            dt_value_diff d = value_diff(DT_ITEM_CONTACT, la->i[ka], names[c], va[c], vb[c]);
            d.contact = (dt_contact_key){la->i[ka], la->j[ka], wall};
            differs |= note(g, d);
        }
        g->items += differs;
        out->contacts_a++, out->contacts_b++;
        ka = next_live(la, ka + 1);
        kb = next_live(lb, kb + 1);
    }
}

void dt_state_diff_compute(const dt_world *a, const dt_world *b, dt_state_diff *out)
{
    memset(out, 0, sizeof *out);
    out->step_a = a->step, out->step_b = b->step;
    out->time_a = (double)a->step * a->dt, out->time_b = (double)b->step * b->dt;
    dt_state_norms(a, b, out);
    compare_particles(a, b, out);
    compare_walls(a, b, out);
    compare_list(a, b, &a->pp, &b->pp, false, out);
    compare_list(a, b, &a->pw, &b->pw, true, out);
}

bool dt_state_diff_any(const dt_state_diff *d)
{
    for (int g = 0; g < DT_HASH_GROUPS; g++)
        if (d->group[g].values) return true;
    return d->only_a || d->only_b;
}
