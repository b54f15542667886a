/*
** Angle of repose by the grid-image method (docs/measurements.md), steps 3 to 6:
** the heap's extent, the window of interest, the edge points, the line fit
** and the angle, for the left and right sides by the same code (the right
** side is measured in its mirror image, see measure_repose_image.c).
**
** The fit regresses x on z: each window row gives one edge point whose x is
** what the image measures (to a bin) at the row's fixed z, so the residuals
** belong in x. The line is reported as z = intercept + slope x as well.
*/
#include "measure_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const side_names[2] = {"left", "right"};

static dt_repose_params default_repose(double scale, const char *name, dt_heap_shape shape,
                                       double z_floor, double height, int bins_z)
{
    /* the 5 mm bin width is kept when x is stretched by S (see kpi.h) */
    int bins_x = (int)lround(50.0 * scale);
    dt_repose_params p = {
        .shape = shape,
        .width = 0.5 * scale,
        .left_region = {{0.0, 0.075, z_floor}, {0.25 * scale, 0.125, z_floor + height}},
        .bins_x = bins_x < 1 ? 1 : bins_x,
        .bins_z = bins_z,
        .window_low = 0.2,
        .window_high = 0.8,
    };
    strncpy(p.name, name, sizeof p.name - 1);
    return p;
}

dt_repose_params dt_default_top_repose(double scale)
{
    return default_repose(scale, "top", DT_HEAP_AGAINST_WALL, 0.5, 0.2, 40);
}

dt_repose_params dt_default_bottom_repose(double scale)
{
    return default_repose(scale, "bottom", DT_HEAP_CENTRED, 0.0, 0.3, 60);
}

void dt_repose_result_free(dt_repose_result *r)
{
    if (!r) return;
    for (int s = 0; s < 2; s++) {
        dt_repose_side *side = &r->sides[s];
        free(side->image);
        free(side->edge_col);
        free(side->edge_row);
        free(side->edge_x);
        free(side->edge_z);
    }
    memset(r, 0, sizeof *r);
}

static int check_params(const dt_repose_params *p, dt_error *err)
{
    char what[64];
    snprintf(what, sizeof what, "angle of repose (%s)", p->name);
    const dt_bin_grid grid = {p->left_region, {p->bins_x, 1, p->bins_z}};
    if (dt_kpi_check_grid(&grid, what, err)) return -1;
    if ((size_t)p->bins_x * (size_t)p->bins_z > (size_t)1 << 26)
        return dt_fail(err, DT_ERR_INPUT, "%s: %d x %d bins; expected at most 2^26", what,
                       p->bins_x, p->bins_z);
    if (!(p->width > 0.0))
        return dt_fail(err, DT_ERR_INPUT, "%s: box width %g m; expected > 0", what, p->width);
    if (!(p->window_low >= 0.0 && p->window_low < p->window_high && p->window_high <= 1.0))
        return dt_fail(err, DT_ERR_INPUT,
                       "%s: window %g-%g of the heap height; expected 0 <= low < high <= 1",
                       what, p->window_low, p->window_high);
    return 0;
}

/* Step 3: the heap's bounding cells, width, height and the window. */
static void measure_extent(const dt_repose_params *p, dt_repose_side *s)
{
    s->heap_col_min = s->cols, s->heap_row_min = s->rows;
    s->heap_col_max = -1, s->heap_row_max = -1;
    for (int row = 0; row < s->rows; row++)
        for (int col = 0; col < s->cols; col++) {
            if (s->image[row * s->cols + col] != DT_CELL_HEAP) continue;
            if (col < s->heap_col_min) s->heap_col_min = col;
            if (col > s->heap_col_max) s->heap_col_max = col;
            if (row < s->heap_row_min) s->heap_row_min = row;
            if (row > s->heap_row_max) s->heap_row_max = row;
        }
    const dt_box first = dt_kpi_repose_bin(p, s->heap_col_min, s->heap_row_min);
    const dt_box last = dt_kpi_repose_bin(p, s->heap_col_max, s->heap_row_max);
    s->heap_width = last.max[0] - first.min[0];
    s->heap_height = last.max[2] - first.min[2];
    s->window_z_low = first.min[2] + p->window_low * s->heap_height;
    s->window_z_high = first.min[2] + p->window_high * s->heap_height;
}

/* Step 4: per window row, the outermost heap cell, away from the crest. */
static int find_edges(const dt_repose_params *p, dt_repose_side *s)
{
    const int n = s->heap_row_max - s->heap_row_min + 1;
    s->edge_col = malloc((size_t)n * sizeof *s->edge_col);
    s->edge_row = malloc((size_t)n * sizeof *s->edge_row);
    s->edge_x = malloc((size_t)n * sizeof *s->edge_x);
    s->edge_z = malloc((size_t)n * sizeof *s->edge_z);
    if (!s->edge_col || !s->edge_row || !s->edge_x || !s->edge_z) return -1;
    const bool against_wall = p->shape == DT_HEAP_AGAINST_WALL;
    const int far_end = against_wall ? s->cols - 1 : 0;
    for (int row = s->heap_row_min; row <= s->heap_row_max; row++) {
        const dt_box b = dt_kpi_repose_bin(p, 0, row);
        const double z = 0.5 * (b.min[2] + b.max[2]);
        if (z < s->window_z_low || z > s->window_z_high) continue;
        int edge = -1;
        for (int i = 0; i < s->cols; i++) {
            int col = against_wall ? s->cols - 1 - i : i;
            if (s->image[row * s->cols + col] == DT_CELL_HEAP) {
                edge = col;
                break;
            }
        }
        if (edge < 0) continue;   /* cannot happen: the heap spans its rows */
        if (edge == far_end) {    /* the row runs into the region's end */
            s->full_rows++;
            continue;
        }
        const dt_box e = dt_kpi_repose_bin(p, edge, row);
        const double x = 0.5 * (e.min[0] + e.max[0]);
        s->edge_col[s->edge_count] = edge;
        s->edge_row[s->edge_count] = row;
        s->edge_x[s->edge_count] = s->side == DT_SIDE_LEFT ? x : p->width - x;
        s->edge_z[s->edge_count] = z;
        s->edge_count++;
    }
    return 0;
}

/* Step 5: least squares x = a + b z, reported as z = intercept + slope x. */
static void fit_edges(dt_repose_side *s)
{
    const int n = s->edge_count;
    double mean_x = 0.0, mean_z = 0.0;
    for (int i = 0; i < n; i++) {
        mean_x += s->edge_x[i];
        mean_z += s->edge_z[i];
    }
    mean_x /= n;
    mean_z /= n;
    double sxx = 0.0, szz = 0.0, sxz = 0.0;
    for (int i = 0; i < n; i++) {
        double dx = s->edge_x[i] - mean_x, dz = s->edge_z[i] - mean_z;
        sxx += dx * dx;
        szz += dz * dz;
        sxz += dx * dz;
    }
    const double dx_dz = sxz / szz;   /* szz > 0: the points are in distinct rows */
    s->fit.points = n;
    s->fit.r_squared = sxx > 0.0 ? sxz * sxz / (sxx * szz) : 1.0;
    /* a vertical face (dx_dz = 0) has no z(x) form: slope and intercept 0 */
    s->fit.slope = dx_dz != 0.0 ? 1.0 / dx_dz : 0.0;
    s->fit.intercept = dx_dz != 0.0 ? mean_z - s->fit.slope * mean_x : 0.0;
    s->angle_deg = atan2(1.0, fabs(dx_dz)) * (180.0 / M_PI);
}

static int measure_side(const dt_state_view *state, const dt_repose_params *p,
                        dt_repose_side *s, dt_error *err)
{
    const char *side_name = side_names[s->side];
    s->cols = p->bins_x;
    s->rows = p->bins_z;
    s->image = calloc((size_t)s->cols * (size_t)s->rows, 1);
    if (!s->image) return dt_fail(err, DT_ERR_INTERNAL, "angle of repose: out of memory");
    dt_kpi_repose_image(state, p, s->side, s->image);
    int heap = dt_kpi_isolate_heap(s->image, s->cols, s->rows, p->shape);
    if (heap < 0) return dt_fail(err, DT_ERR_INTERNAL, "angle of repose: out of memory");
    if (heap == 0)
        return dt_fail(err, DT_ERR_INPUT,
                       "angle of repose (%s, %s): no occupied bin on the floor row%s; "
                       "expected a heap resting there",
                       p->name, side_name,
                       p->shape == DT_HEAP_AGAINST_WALL ? " or the wall column" : "");
    measure_extent(p, s);
    if (find_edges(p, s))
        return dt_fail(err, DT_ERR_INTERNAL, "angle of repose: out of memory");
    if (s->edge_count < 2)
        return dt_fail(err, DT_ERR_INPUT,
                       "angle of repose (%s, %s): heap has %d edge row%s in the %g-%g %% "
                       "window; expected at least 2",
                       p->name, side_name, s->edge_count, s->edge_count == 1 ? "" : "s",
                       100.0 * p->window_low, 100.0 * p->window_high);
    fit_edges(s);
    return 0;
}

int dt_measure_repose(const dt_state_view *state, const dt_repose_params *params,
                      dt_repose_result *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    out->params = *params;
    out->params.name[sizeof out->params.name - 1] = '\0';
    char what[64];
    snprintf(what, sizeof what, "angle of repose (%s)", out->params.name);
    if (dt_kpi_check_state(state, false, what, err) || check_params(&out->params, err)) return -1;
    for (int side = DT_SIDE_LEFT; side <= DT_SIDE_RIGHT; side++) {
        out->sides[side].side = (dt_heap_side)side;
        if (measure_side(state, &out->params, &out->sides[side], err)) return -1;
    }
    out->mean_angle_deg = 0.5 * (out->sides[0].angle_deg + out->sides[1].angle_deg);
    return 0;
}
