/*
** The probe names parsed (kpi/probe_catalogue.c): what a name asks for, so
** that the run loop's sampler (run/probe_sampling.c) and the catalogue
** agree on one list.
*/
#ifndef DT_KPI_PROBE_CATALOGUE_H
#define DT_KPI_PROBE_CATALOGUE_H

typedef enum dt_probe_kind {
    DT_PROBE_OVERLAP_RATIO,
    DT_PROBE_NORMAL_ELASTIC,
    DT_PROBE_NORMAL_TOTAL,
    DT_PROBE_TANGENTIAL_SPRING,
    DT_PROBE_ROLLING_TORQUE,
    DT_PROBE_KINETIC_ENERGY,
    DT_PROBE_MAX_OVERLAP_RATIO,
    DT_PROBE_CONTACT_COUNT,
    DT_PROBE_PARTICLE_FIELD,   /* particle[K].vx ... .wz */
    DT_PROBE_PARTICLE_OMEGA_DEG
} dt_probe_kind;

/* The fields of particle[K].<field>. */
typedef enum dt_probe_field {
    DT_PROBE_VX, DT_PROBE_VY, DT_PROBE_VZ, DT_PROBE_WX, DT_PROBE_WY, DT_PROBE_WZ,
    DT_PROBE_OMEGA_DEG,
    DT_PROBE_FIELD_COUNT
} dt_probe_field;

/* The kind a name asks for (with the particle index and dt_probe_field in
** *particle and *field), or -1 for a name that is not a probe. */
int dt_probe_parse(const char *name, int *particle, int *field);

#endif
