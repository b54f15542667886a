/*
** Probes read from a world (include/demtrace/probes.h lists them; the
** names are parsed by kpi/probe_catalogue.c), sampled by the run loop.
**
** Contact probes watch "the first live contact of particle 0": its pair with
** the lowest partner id, else its first wall contact. That is the contact of
** scenes A and B (particles 0 and 1) and of scene C (the sphere on the plane).
*/
#include "run/probe_sampling.h"

#include "kpi/probe_catalogue.h"
#include "models/contact_law.h"

#include <math.h>
#include <string.h>

int dt_probe_set_init(dt_probe_set *set, const dt_world *world, dt_error *err)
{
    const dt_output_def *out = &world->scene->output;
    memset(set, 0, sizeof *set);
    for (int k = 0; k < out->kpi_count; k++) {
        int particle = 0, field = 0;
        int kind = dt_probe_parse(out->kpis[k], &particle, &field);
        if (kind < 0)
            return dt_fail(err, DT_ERR_INPUT, "%s: output.kpis[%d]: unknown KPI \"%s\"",
                           world->scene->source_path, k, out->kpis[k]);
        if ((kind == DT_PROBE_PARTICLE_FIELD || kind == DT_PROBE_PARTICLE_OMEGA_DEG) &&
            particle >= world->particles.count)
            return dt_fail(err, DT_ERR_INPUT, "%s: output.kpis[%d]: particle %d does not exist; the scene has %d",
                           world->scene->source_path, k, particle, world->particles.count);
        set->names[set->count] = out->kpis[k];
        set->kind[set->count] = kind;
        set->particle[set->count] = particle;
        set->field[set->count] = field;
        set->count++;
    }
    return 0;
}

/* The watched contact: list and index, or NULL. */
static const dt_contact_list *watched_contact(const dt_world *w, int *index)
{
    const dt_contact_list *pp = &w->pp, *pw = &w->pw;
    if (w->particles.count == 0) return NULL;
    for (int k = pp->start ? pp->start[0] : 0; pp->start && k < pp->start[1]; k++)
        if (pp->touching[k]) { *index = k; return pp; }
    for (int k = pw->start ? pw->start[0] : 0; pw->start && k < pw->start[1]; k++)
        if (pw->touching[k]) { *index = k; return pw; }
    return NULL;
}

static double norm3(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* |S|, the tangential spring force of contact c, N. A displacement history
** (liggghts) holds xi, m, whose force is k_t |xi| with k_t at the overlap of
** the last force evaluation, as the law computed it (a sliding contact's xi
** was rescaled so that this is the Coulomb limit); the probe means the same
** in every convention. */
static double tangential_spring(const dt_world *w, const dt_contact_list *list, int c)
{
    double history = norm3(&list->spring[3 * c]);
    if (!w->rules.displacement_history) return history;
    const dt_particles *p = &w->particles;
    int i = list->i[c], j = list->j[c];
    double r_eff = p->radius[i];
    int other = p->material[i];
    if (list == &w->pp) {
        r_eff = p->radius[i] * p->radius[j] / (p->radius[i] + p->radius[j]);
        other = p->material[j];
    } else if (w->walls[j].material >= 0) {
        other = w->walls[j].material;
    }
    const dt_pair_params *pp = &w->params[p->material[i] * w->material_count + other];
    double root = sqrt(r_eff * list->overlap[c]);
    return dt_tangential_stiffness(pp, root, pp->model == DT_MODEL_EEPA) * history;
}

static double kinetic_energy(const dt_world *w)
{
    const dt_particles *p = &w->particles;
    double e = 0.0;
    for (int k = 0; k < p->count; k++) {
        double v2 = p->vx[k] * p->vx[k] + p->vy[k] * p->vy[k] + p->vz[k] * p->vz[k];
        double w2 = p->wx[k] * p->wx[k] + p->wy[k] * p->wy[k] + p->wz[k] * p->wz[k];
        double inertia = 0.4 * p->mass[k] * p->radius[k] * p->radius[k];
        e += 0.5 * p->mass[k] * v2 + 0.5 * inertia * w2;
    }
    return e;
}

static double max_overlap_ratio(const dt_world *w, double *live)
{
    const dt_contact_list *lists[2] = {&w->pp, &w->pw};
    double worst = 0.0;
    *live = 0;
    for (int l = 0; l < 2; l++)
        for (int k = 0; k < lists[l]->count; k++) {
            if (!lists[l]->touching[k]) continue;
            (*live)++;
            double r = w->particles.radius[lists[l]->i[k]];
            if (lists[l]->overlap[k] / r > worst) worst = lists[l]->overlap[k] / r;
        }
    return worst;
}

static double sample_one(const dt_probe_set *set, int k, const dt_world *w)
{
    int kind = set->kind[k];
    if (kind == DT_PROBE_PARTICLE_FIELD) {
        const dt_particles *p = &w->particles;
        const double *arrays[] = {[DT_PROBE_VX] = p->vx, [DT_PROBE_VY] = p->vy, [DT_PROBE_VZ] = p->vz,
                                  [DT_PROBE_WX] = p->wx, [DT_PROBE_WY] = p->wy, [DT_PROBE_WZ] = p->wz};
        return arrays[set->field[k]][set->particle[k]];
    }
    if (kind == DT_PROBE_PARTICLE_OMEGA_DEG) {
        const dt_particles *p = &w->particles;
        int i = set->particle[k];
        double omega[3] = {p->wx[i], p->wy[i], p->wz[i]};
        return norm3(omega) * 180.0 / M_PI;
    }
    double live;
    switch ((dt_probe_kind)kind) {
    case DT_PROBE_KINETIC_ENERGY: return kinetic_energy(w);
    case DT_PROBE_MAX_OVERLAP_RATIO: return max_overlap_ratio(w, &live);
    case DT_PROBE_CONTACT_COUNT: max_overlap_ratio(w, &live); return live;
    default: break;
    }
    int c;
    const dt_contact_list *list = watched_contact(w, &c);
    if (!list) return 0.0;
    switch ((dt_probe_kind)kind) {
    case DT_PROBE_OVERLAP_RATIO: return list->overlap[c] / w->particles.radius[0];
    case DT_PROBE_NORMAL_ELASTIC: return list->fn_elastic[c];
    case DT_PROBE_NORMAL_TOTAL: return list->fn_total[c];
    case DT_PROBE_TANGENTIAL_SPRING: return tangential_spring(w, list, c);
    case DT_PROBE_ROLLING_TORQUE: return list->rolling ? norm3(&list->rolling[3 * c]) : 0.0;
    default: return NAN;
    }
}

void dt_probe_set_sample(dt_probe_set *set, const dt_world *world)
{
    for (int k = 0; k < set->count; k++) set->values[k] = sample_one(set, k, world);
}
