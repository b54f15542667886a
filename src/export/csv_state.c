/*
** A state as CSV for other tools (docs/cli.md, "export --output"): one row per
** particle in id order. %.17g writes every double so that reading it back
** gives the same bits, which is what importing positions into another code
** needs.
*/
#include "demtrace/trace.h"

#include "common/out_file.h"

int dt_trace_export_csv(const dt_world *world, const char *csv_path, dt_error *err)
{
    dt_out_file out;
    if (dt_out_file_open(&out, csv_path, "the state CSV", err)) return -1;
    FILE *f = out.f;
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    fputs("id,x [m],y [m],z [m],vx [m/s],vy [m/s],vz [m/s],wx [rad/s],wy [rad/s],wz [rad/s],radius [m]\n", f);
    for (int k = 0; k < p->count; k++)
        fprintf(f, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, p->px[k],
                p->py[k], p->pz[k], p->vx[k], p->vy[k], p->vz[k], p->wx[k], p->wy[k], p->wz[k],
                p->radius[k]);
    return dt_out_file_commit(&out, err);
}
