/*
** Probes: named scalar time series read from a world (see
** include/demtrace/probes.h).
*/
#include "demtrace/probes.h"

#include <stdio.h>
#include <string.h>

static const char *const plain_names[] = {
    "contact.overlap_ratio", "contact.normal_elastic_force",
    "contact.normal_force", "contact.tangential_spring",
    "contact.rolling_torque", "kinetic_energy", "max_overlap_ratio",
    "contact_count",
};

static const char *const particle_fields[] = {
    "vx", "vy", "vz", "wx", "wy", "wz", "omega_deg",
};

bool dt_probe_name_valid(const char *name)
{
    for (size_t k = 0; k < sizeof plain_names / sizeof plain_names[0]; k++)
        if (strcmp(name, plain_names[k]) == 0) return true;
    unsigned index;
    int consumed = 0;
    char field[16];
    if (sscanf(name, "particle[%u].%15s%n", &index, field, &consumed) == 2 &&
        name[consumed] == '\0') {
        for (size_t k = 0; k < sizeof particle_fields / sizeof particle_fields[0]; k++)
            if (strcmp(field, particle_fields[k]) == 0) return true;
    }
    return false;
}
