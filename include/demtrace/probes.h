/*
** demtrace probes: the named scalar time series a scene can ask for in
** "output.kpis" (docs/measurements.md, "Probes").
**
**   contact.overlap_ratio        delta / R_i of the watched contact
**   contact.normal_elastic_force F_n^elastic of the watched contact, N
**   contact.normal_force         total normal force, N
**   contact.tangential_spring    |S|, the tangential elastic force, N (liggghts,
**                                whose history is the displacement xi: k_t |xi|)
**   contact.rolling_torque       |M|, N m
**   particle[K].vx .vy .vz       velocity of particle K, m/s
**   particle[K].wx .wy .wz       angular velocity, rad/s
**   particle[K].omega_deg        |omega| in deg/s
**   kinetic_energy               total translational + rotational, J
**   max_overlap_ratio            max delta / R over live contacts
**   contact_count                live contacts (particle and wall)
**
** The watched contact is the first live contact of particle 0: its pair with
** particle 1 in scenes A and B, its wall contact in scene C.
*/
#ifndef DEMTRACE_PROBES_H
#define DEMTRACE_PROBES_H

#include <stdbool.h>

/* True when `name` is one of the names above (with K a non-negative integer). */
bool dt_probe_name_valid(const char *name);

/* The SI unit of a probe above or of a final KPI ("voidage.before_opening"):
** "N", "m/s", "N m", "1" for a ratio or a count; NULL for a name it does
** not know. Headers and tables write it as "NAME [UNIT]" (docs/cli.md). */
const char *dt_kpi_unit(const char *name);

#endif
