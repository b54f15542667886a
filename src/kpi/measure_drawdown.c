/*
** The draw-down KPI set (docs/measurements.md): mass in the lower
** compartment, bulk density / voidage / kinetic energy density in the bulk
** region of the upper compartment, and the top and bottom angles of repose,
** with the regions of the spec at scale S.
**
** Scaling: x is stretched by S, heights are not. The bins keep their size
** (0.05 m columns for the bulk, 5 mm for the images) and their number grows
** with S, so a per-bin value means the same at every scale and the image
** still resolves the edge at the particle scale.
*/
#include "measure_internal.h"

#include <math.h>
#include <string.h>

dt_drawdown_regions dt_default_drawdown_regions(double scale)
{
    int bulk_x = (int)lround(10.0 * scale);
    dt_drawdown_regions r = {
        .scale = scale,
        .width = 0.5 * scale,
        .depth = 0.2,
        .floor_z = 0.5,
        /* about 1 cm clear of the floor and of the free surface at S = 1 */
        .bulk = {{{0.0, 0.0, 0.51}, {0.5 * scale, 0.2, 0.66}}, {bulk_x < 1 ? 1 : bulk_x, 1, 4}},
        .top = dt_default_top_repose(scale),
        .bottom = dt_default_bottom_repose(scale),
    };
    return r;
}

void dt_drawdown_kpis_free(dt_drawdown_kpis *k)
{
    if (!k) return;
    dt_bin_measures_free(&k->bulk);
    dt_repose_result_free(&k->top);
    dt_repose_result_free(&k->bottom);
    memset(k, 0, sizeof *k);
}

int dt_measure_drawdown(const dt_state_view *state, const dt_drawdown_regions *regions,
                        unsigned what, dt_drawdown_kpis *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    if (what & DT_KPI_MASS_LOWER) {
        if (dt_measure_mass_below(state, regions->floor_z, &out->mass_lower, err)) return -1;
        if (dt_measure_mass_below(state, INFINITY, &out->mass_total, err)) return -1;
        out->computed |= DT_KPI_MASS_LOWER;
    }
    if (what & DT_KPI_BULK) {
        if (dt_measure_bins(state, &regions->bulk, &out->bulk, err)) return -1;
        out->computed |= DT_KPI_BULK;
    }
    if (what & DT_KPI_REPOSE_TOP) {
        if (dt_measure_repose(state, &regions->top, &out->top, err)) return -1;
        out->computed |= DT_KPI_REPOSE_TOP;
    }
    if (what & DT_KPI_REPOSE_BOTTOM) {
        if (dt_measure_repose(state, &regions->bottom, &out->bottom, err)) return -1;
        out->computed |= DT_KPI_REPOSE_BOTTOM;
    }
    return 0;
}
