/*
** Shared by the measurement files (src/kpi/measure*.c): checking a state
** view and placing bins. Not part of the public API.
*/
#ifndef DT_KPI_MEASURE_INTERNAL_H
#define DT_KPI_MEASURE_INTERNAL_H

#include "demtrace/kpi.h"

/* Check that the view can be measured: count >= 0, finite positions and
** radii > 0 present, and, when needs_mass, a mass source (mass array or
** density > 0); the angle of repose needs only the geometry. `what` names
** the measurement in the message ("bins", "angle of repose (top)"). */
int dt_kpi_check_state(const dt_state_view *state, bool needs_mass, const char *what,
                       dt_error *err);

/* Check a grid: counts >= 1 and min < max in every axis. */
int dt_kpi_check_grid(const dt_bin_grid *grid, const char *what, dt_error *err);

/* Face `i` (0 ... n) of n equal bins over [lo, hi], m. Written so that
** neighbouring bins share a face bit for bit and face n is hi. */
static inline double dt_kpi_face(double lo, double hi, int i, int n)
{
    return i == n ? hi : lo + (hi - lo) * (double)i / (double)n;
}

/* The bins [*first, *last] along one axis that [a, b] may overlap: a
** superset by one bin each side (clamped), so that rounding in the division
** never drops a bin; returns false when none can. */
bool dt_kpi_bin_span(double lo, double hi, int n, double a, double b, int *first,
                     int *last);

/* The cell of the repose image at (col, row), box of one bin in the side's
** frame (the right side mirrored: x' = W - x). */
dt_box dt_kpi_repose_bin(const dt_repose_params *params, int col, int row);

/* Fill the image of one side (rows x cols, zeroed by the caller) with
** DT_CELL_DETACHED where any sphere's volume intersects the bin. */
void dt_kpi_repose_image(const dt_state_view *state, const dt_repose_params *params,
                         dt_heap_side side, unsigned char *image);

/* Turn the occupied cells 4-connected to the heap's supports (the floor row,
** and the wall column for a heap against the wall) into DT_CELL_HEAP.
** Returns the number of heap cells, or -1 when out of memory. */
int dt_kpi_isolate_heap(unsigned char *image, int cols, int rows, dt_heap_shape shape);

#endif
