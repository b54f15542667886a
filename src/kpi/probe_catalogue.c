/*
** The probe catalogue (include/demtrace/probes.h): the names a scene may
** ask for in "output.kpis", their units, and the units of the final KPIs.
** Names only: the run loop reads them from a world (run/probe_sampling.c),
** the scene loader checks them (scene/scene_settings.c).
*/
#include "demtrace/probes.h"
#include "kpi/probe_catalogue.h"

#include <stdio.h>
#include <string.h>

/* Each probe with its unit ("1": a ratio or a count). */
static const struct {
    const char *name;
    dt_probe_kind kind;
    const char *unit;
} plain_probes[] = {
    {"contact.overlap_ratio", DT_PROBE_OVERLAP_RATIO, "1"},
    {"contact.normal_elastic_force", DT_PROBE_NORMAL_ELASTIC, "N"},
    {"contact.normal_force", DT_PROBE_NORMAL_TOTAL, "N"},
    {"contact.tangential_spring", DT_PROBE_TANGENTIAL_SPRING, "N"},
    {"contact.rolling_torque", DT_PROBE_ROLLING_TORQUE, "N m"},
    {"kinetic_energy", DT_PROBE_KINETIC_ENERGY, "J"},
    {"max_overlap_ratio", DT_PROBE_MAX_OVERLAP_RATIO, "1"},
    {"contact_count", DT_PROBE_CONTACT_COUNT, "1"},
};

/* particle[K].<field>, in the order of dt_probe_field. */
static const struct {
    const char *field;
    const char *unit;
} particle_fields[] = {
    {"vx", "m/s"}, {"vy", "m/s"}, {"vz", "m/s"}, {"wx", "rad/s"}, {"wy", "rad/s"}, {"wz", "rad/s"},
    {"omega_deg", "deg/s"},
};

/* The draw-down's final KPIs, "<kpi>.<when>" (run/drawdown_kpis.c), by
** their first part. */
static const struct {
    const char *kpi;
    const char *unit;
} final_kpis[] = {
    {"mass_lower_compartment", "kg"}, {"voidage", "1"}, {"kinetic_energy_density", "J/m^3"},
    {"bulk_density", "kg/m^3"}, {"angle_of_repose", "deg"},
};

#define COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))

_Static_assert(COUNT(particle_fields) == DT_PROBE_FIELD_COUNT, "a particle field without its name, or a name without its field");

int dt_probe_parse(const char *name, int *particle, int *field)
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
            return f == DT_PROBE_OMEGA_DEG ? DT_PROBE_PARTICLE_OMEGA_DEG : DT_PROBE_PARTICLE_FIELD;
        }
    }
    return -1;
}

bool dt_probe_name_valid(const char *name)
{
    int particle, field;
    return dt_probe_parse(name, &particle, &field) >= 0;
}

const char *dt_kpi_unit(const char *name)
{
    int particle = 0, field = 0;
    int kind = dt_probe_parse(name, &particle, &field);
    if (kind == DT_PROBE_PARTICLE_FIELD || kind == DT_PROBE_PARTICLE_OMEGA_DEG) return particle_fields[field].unit;
    for (int k = 0; k < COUNT(plain_probes); k++)
        if ((int)plain_probes[k].kind == kind) return plain_probes[k].unit;
    size_t first = strcspn(name, ".");
    for (int k = 0; k < COUNT(final_kpis); k++)
        if (strlen(final_kpis[k].kpi) == first && strncmp(name, final_kpis[k].kpi, first) == 0)
            return final_kpis[k].unit;
    return NULL;
}

