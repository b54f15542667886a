/*
** Probes: named scalar time series read from a world (see
** include/demtrace/probes.h and probes.h).
**
** Contact probes watch "the first live contact of particle 0": its pair with
** the lowest partner id, else its first wall contact. That is the contact of
** scenes A and B (particles 0 and 1) and of scene C (the sphere on the plane).
*/
#include "kpi/probes.h"
#include "demtrace/probes.h"
#include "models/contact_law.h"
#include "models/conventions.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

typedef enum probe_kind {
    PROBE_OVERLAP_RATIO,
    PROBE_NORMAL_ELASTIC,
    PROBE_NORMAL_TOTAL,
    PROBE_TANGENTIAL_SPRING,
    PROBE_ROLLING_TORQUE,
    PROBE_KINETIC_ENERGY,
    PROBE_MAX_OVERLAP_RATIO,
    PROBE_CONTACT_COUNT,
    PROBE_PARTICLE_FIELD,   /* one array of dt_particles */
    PROBE_PARTICLE_OMEGA_DEG
} probe_kind;

/* Each probe with its unit ("1": a ratio or a count). */
static const struct {
    const char *name;
    probe_kind kind;
    const char *unit;
} plain_probes[] = {
    {"contact.overlap_ratio", PROBE_OVERLAP_RATIO, "1"},
    {"contact.normal_elastic_force", PROBE_NORMAL_ELASTIC, "N"},
    {"contact.normal_force", PROBE_NORMAL_TOTAL, "N"},
    {"contact.tangential_spring", PROBE_TANGENTIAL_SPRING, "N"},
    {"contact.rolling_torque", PROBE_ROLLING_TORQUE, "N m"},
    {"kinetic_energy", PROBE_KINETIC_ENERGY, "J"},
    {"max_overlap_ratio", PROBE_MAX_OVERLAP_RATIO, "1"},
    {"contact_count", PROBE_CONTACT_COUNT, "1"},
};

/* particle[K].<field>: offset of the array in dt_particles, or -1 for the
** derived |omega| in deg/s. */
static const struct {
    const char *field;
    ptrdiff_t offset;
    const char *unit;
} particle_fields[] = {
    {"vx", offsetof(dt_particles, vx), "m/s"}, {"vy", offsetof(dt_particles, vy), "m/s"},
    {"vz", offsetof(dt_particles, vz), "m/s"}, {"wx", offsetof(dt_particles, wx), "rad/s"},
    {"wy", offsetof(dt_particles, wy), "rad/s"}, {"wz", offsetof(dt_particles, wz), "rad/s"},
    {"omega_deg", -1, "deg/s"},
};

/* The draw-down's final KPIs, "<kpi>.<when>" (tools/drawdown_kpis.c), by
** their first part. */
static const struct {
    const char *kpi;
    const char *unit;
} final_kpis[] = {
    {"mass_lower_compartment", "kg"}, {"voidage", "1"}, {"kinetic_energy_density", "J/m^3"},
    {"bulk_density", "kg/m^3"}, {"angle_of_repose", "deg"},
};

#define COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* Parse a name; returns the kind (and the particle index and field slot in
** *particle, *field) or -1. */
static int parse(const char *name, int *particle, int *field)
{
    for (int k = 0; k < COUNT(plain_probes); k++)
        if (strcmp(name, plain_probes[k].name) == 0) return (int)plain_probes[k].kind;
    unsigned index;
    int consumed = 0;
    char text[16];
    if (sscanf(name, "particle[%u].%15s%n", &index, text, &consumed) == 2 && name[consumed] == '\0') {
        for (int f = 0; f < COUNT(particle_fields); f++) {
            if (strcmp(text, particle_fields[f].field) != 0) continue;
            *particle = (int)index;
            *field = f;
            return particle_fields[f].offset < 0 ? PROBE_PARTICLE_OMEGA_DEG : PROBE_PARTICLE_FIELD;
        }
    }
    return -1;
}

bool dt_probe_name_valid(const char *name)
{
    int particle, field;
    return parse(name, &particle, &field) >= 0;
}

const char *dt_kpi_unit(const char *name)
{
    int particle = 0, field = 0;
    int kind = parse(name, &particle, &field);
    if (kind == PROBE_PARTICLE_FIELD || kind == PROBE_PARTICLE_OMEGA_DEG) return particle_fields[field].unit;
    for (int k = 0; k < COUNT(plain_probes); k++)
        if ((int)plain_probes[k].kind == kind) return plain_probes[k].unit;
    size_t first = strcspn(name, ".");
    for (int k = 0; k < COUNT(final_kpis); k++)
        if (strlen(final_kpis[k].kpi) == first && strncmp(name, final_kpis[k].kpi, first) == 0)
            return final_kpis[k].unit;
    return NULL;
}

int dt_probe_set_init(dt_probe_set *set, const dt_world *world, dt_error *err)
{
    const dt_output_def *out = &world->scene->output;
    memset(set, 0, sizeof *set);
    for (int k = 0; k < out->kpi_count; k++) {
        int particle = 0, field = 0;
        int kind = parse(out->kpis[k], &particle, &field);
        if (kind < 0)
            return dt_fail(err, DT_ERR_INPUT, "%s: output.kpis[%d]: unknown KPI \"%s\"",
                           world->scene->source_path, k, out->kpis[k]);
        if ((kind == PROBE_PARTICLE_FIELD || kind == PROBE_PARTICLE_OMEGA_DEG) &&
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
    if (!dt_convention_table[w->scene->convention].displacement_history) return history;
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
    if (kind == PROBE_PARTICLE_FIELD) {
        ptrdiff_t offset = particle_fields[set->field[k]].offset;
        const double *array = *(const double *const *)((const char *)&w->particles + offset);
        return array[set->particle[k]];
    }
    if (kind == PROBE_PARTICLE_OMEGA_DEG) {
        const dt_particles *p = &w->particles;
        int i = set->particle[k];
        double omega[3] = {p->wx[i], p->wy[i], p->wz[i]};
        return norm3(omega) * 180.0 / M_PI;
    }
    double live;
    switch ((probe_kind)kind) {
    case PROBE_KINETIC_ENERGY: return kinetic_energy(w);
    case PROBE_MAX_OVERLAP_RATIO: return max_overlap_ratio(w, &live);
    case PROBE_CONTACT_COUNT: max_overlap_ratio(w, &live); return live;
    default: break;
    }
    int c;
    const dt_contact_list *list = watched_contact(w, &c);
    if (!list) return 0.0;
    switch ((probe_kind)kind) {
    case PROBE_OVERLAP_RATIO: return list->overlap[c] / w->particles.radius[0];
    case PROBE_NORMAL_ELASTIC: return list->fn_elastic[c];
    case PROBE_NORMAL_TOTAL: return list->fn_total[c];
    case PROBE_TANGENTIAL_SPRING: return tangential_spring(w, list, c);
    case PROBE_ROLLING_TORQUE: return list->rolling ? norm3(&list->rolling[3 * c]) : 0.0;
    default: return NAN;
    }
}

void dt_probe_set_sample(dt_probe_set *set, const dt_world *world)
{
    for (int k = 0; k < set->count; k++) set->values[k] = sample_one(set, k, world);
}
