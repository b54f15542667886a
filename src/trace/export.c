/*
** A state as CSV for other tools (spec: trace.md, "export"): one row per
** particle in id order. %.17g writes every double so that reading it back
** gives the same bits, which is what importing positions into another code
** needs.
*/
#include "demtrace/trace.h"

#include "engine/world_impl.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

int dt_trace_export_csv(const dt_world *world, const char *csv_path, dt_error *err)
{
    FILE *f = fopen(csv_path, "w");
    if (!f) return dt_fail(err, DT_ERR_IO, "%s: cannot create: %s", csv_path, strerror(errno));
    const dt_particles *p = &world->particles;
    fprintf(f, "id,x,y,z,vx,vy,vz,wx,wy,wz,radius\n");
    for (int k = 0; k < p->count; k++)
        fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, p->px[k],
                p->py[k], p->pz[k], p->vx[k], p->vy[k], p->vz[k], p->wx[k], p->wy[k], p->wz[k],
                p->radius[k]);
    int failed = ferror(f);
    int saved = errno;
    if (fclose(f) != 0 || failed)
        return dt_fail(err, DT_ERR_IO, "%s: cannot write: %s", csv_path, strerror(failed ? saved : errno));
    return 0;
}
