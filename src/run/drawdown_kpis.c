/*
** Draw-down KPIs from a world (see drawdown_kpis.h). The procedures are the
** measurement module's (src/kpi); this file only chooses the regions from
** the scene and writes the results, with the parameters and the binary
** images, as JSON details so that a reader can see why an angle is what it
** is.
*/
#include "run/drawdown_kpis.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>

dt_drawdown_regions dt_drawdown_regions_of(const dt_drawdown_def *def)
{
    dt_drawdown_regions r = dt_default_drawdown_regions(def->scale);
    double lift = def->floor_z - r.floor_z;
    r.depth = def->depth;
    r.floor_z = def->floor_z;
    r.width = def->width;
    r.bulk.box.max[1] = def->depth;
    r.bulk.box.min[2] += lift;
    r.bulk.box.max[2] += lift;
    r.bulk.box.max[0] = def->width;
    dt_repose_params *angles[2] = {&r.top, &r.bottom};
    for (int a = 0; a < 2; a++) {
        /* the 0.05 m slice through the middle of the depth (the whole depth
        ** of a box thinner than that) */
        double half = fmin(0.025, 0.5 * def->depth);
        angles[a]->left_region.min[1] = 0.5 * def->depth - half;
        angles[a]->left_region.max[1] = 0.5 * def->depth + half;
        angles[a]->width = def->width;
    }
    r.top.left_region.min[2] += lift;
    r.top.left_region.max[2] += lift;
    return r;
}

dt_state_view dt_world_state_view(const dt_world *world)
{
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    dt_state_view v = {
        .count = p->count,
        .px = p->px, .py = p->py, .pz = p->pz,
        .vx = p->vx, .vy = p->vy, .vz = p->vz,
        .wx = p->wx, .wy = p->wy, .wz = p->wz,
        .radius = p->radius, .mass = p->mass,
        .density = p->count ? dt_world_scene(world)->materials[p->material[0]].density : 0.0,
    };
    return v;
}

uint64_t dt_drawdown_settled_step(const dt_world *world)
{
    return (uint64_t)llround(dt_world_scene(world)->drawdown.settle_time / dt_world_time_step(world));
}

static json_t *repose_side_json(const dt_repose_side *side)
{
    json_t *rows = json_array();
    for (int r = side->rows - 1; r >= 0; r--) {
        char *line = malloc((size_t)side->cols + 1);
        if (!line) break;
        for (int c = 0; c < side->cols; c++) {
            unsigned char cell = side->image[r * side->cols + c];
            line[c] = cell == DT_CELL_HEAP ? '#' : cell == DT_CELL_DETACHED ? 'o' : '.';
        }
        for (int e = 0; e < side->edge_count; e++)
            if (side->edge_row[e] == r) line[side->edge_col[e]] = 'E';
        line[side->cols] = '\0';
        json_array_append_new(rows, json_string(line));
        free(line);
    }
    json_t *edge = json_array();
    for (int e = 0; e < side->edge_count; e++)
        json_array_append_new(edge, json_pack("[f, f]", side->edge_x[e], side->edge_z[e]));
    return json_pack("{s:f, s:f, s:f, s:f, s:f, s:i, s:f, s:f, s:f, s:i, s:o, s:o}",
                     "angle_deg", side->angle_deg, "heap_width", side->heap_width,
                     "heap_height", side->heap_height, "window_z_low", side->window_z_low,
                     "window_z_high", side->window_z_high, "full_rows", side->full_rows,
                     "slope", side->fit.slope, "intercept", side->fit.intercept,
                     "r_squared", side->fit.r_squared, "points", side->fit.points,
                     "edge_points", edge, "image_top_row_first", rows);
}

static json_t *repose_json(const dt_repose_result *r)
{
    const dt_repose_params *p = &r->params;
    json_t *params = json_pack("{s:s, s:[f,f,f], s:[f,f,f], s:i, s:i, s:f, s:f, s:s}", "name", p->name,
                               "region_min", p->left_region.min[0], p->left_region.min[1], p->left_region.min[2],
                               "region_max", p->left_region.max[0], p->left_region.max[1], p->left_region.max[2],
                               "bins_x", p->bins_x, "bins_z", p->bins_z, "window_low", p->window_low,
                               "window_high", p->window_high, "occupancy", "any sphere volume in the bin");
    return json_pack("{s:o, s:o, s:o, s:f}", "parameters", params, "left", repose_side_json(&r->sides[0]),
                     "right", repose_side_json(&r->sides[1]), "mean_deg", r->mean_angle_deg);
}

static int emit(dt_output *out, const dt_world *world, const char *name, double value, json_t *details,
                dt_error *err)
{
    char *text = details ? json_dumps(details, JSON_COMPACT) : NULL;
    int rc = out->final_kpi ? out->final_kpi(out->self, world, name, value, text, err) : 0;
    free(text);
    return rc;
}

int dt_drawdown_report(const dt_world *world, unsigned what, const char *when, dt_output *out, dt_error *err)
{
    dt_state_view view = dt_world_state_view(world);
    uint64_t step = dt_world_step_index(world);
    return dt_drawdown_report_state(&dt_world_scene(world)->drawdown, &view, world, (int64_t)step,
                                    (double)step * dt_world_time_step(world), what, when, out, err);
}

int dt_drawdown_report_state(const dt_drawdown_def *def, const dt_state_view *view, const dt_world *world,
                             int64_t step, double time, unsigned what, const char *when, dt_output *out,
                             dt_error *err)
{
    dt_drawdown_regions regions = dt_drawdown_regions_of(def);
    dt_drawdown_kpis k;
    int rc = dt_measure_drawdown(view, &regions, what, &k, err);
    char name[96];
    json_t *where = json_pack("{s:I, s:f}", "step", (json_int_t)step, "time", time);
    if (rc == 0 && (what & DT_KPI_MASS_LOWER)) {
        snprintf(name, sizeof name, "mass_lower_compartment.%s", when);
        rc = emit(out, world, name, k.mass_lower, where, err);
    }
    if (rc == 0 && (what & DT_KPI_BULK)) {
        const dt_bin_grid *g = &regions.bulk;
        json_t *bins = json_pack("{s:[f,f,f], s:[f,f,f], s:[i,i,i], s:s, s:o}", "min", g->box.min[0],
                                 g->box.min[1], g->box.min[2], "max", g->box.max[0], g->box.max[1],
                                 g->box.max[2], "counts", g->counts[0], g->counts[1], g->counts[2],
                                 "volume_counting", "partial sphere volume per bin", "at", json_incref(where));
        const char *names[3] = {"voidage", "kinetic_energy_density", "bulk_density"};
        const double values[3] = {k.bulk.mean_voidage, k.bulk.mean_kinetic_energy_density,
                                  k.bulk.mean_bulk_density};
        for (int q = 0; q < 3 && rc == 0; q++) {
            snprintf(name, sizeof name, "%s.%s", names[q], when);
            rc = emit(out, world, name, values[q], bins, err);
        }
        json_decref(bins);
    }
    const dt_repose_result *angles[2] = {&k.top, &k.bottom};
    const unsigned flags[2] = {DT_KPI_REPOSE_TOP, DT_KPI_REPOSE_BOTTOM};
    const char *labels[2] = {"top", "bottom"};
    for (int a = 0; a < 2 && rc == 0; a++) {
        if (!(what & flags[a])) continue;
        json_t *details = repose_json(angles[a]);
        const char *side_names[2] = {"left", "right"};
        for (int s = 0; s < 2 && rc == 0; s++) {
            snprintf(name, sizeof name, "angle_of_repose.%s.%s", labels[a], side_names[s]);
            rc = emit(out, world, name, angles[a]->sides[s].angle_deg, NULL, err);
        }
        snprintf(name, sizeof name, "angle_of_repose.%s.mean", labels[a]);
        if (rc == 0) rc = emit(out, world, name, angles[a]->mean_angle_deg, details, err);
        json_decref(details);
    }
    json_decref(where);
    dt_drawdown_kpis_free(&k);
    return rc;
}
