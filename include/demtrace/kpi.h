/*
** demtrace measurements: identical post-processing (docs/measurements.md).
**
** Every measurement here is a pure function of a state view (positions,
** velocities, radii, masses) and bin definitions. Nothing reads the engine's
** world, so the same code measures a demtrace run and positions imported from
** another DEM code: a difference in a KPI is then a difference in the
** simulation, not in the measuring.
**
** Determinism: every loop runs in a fixed order (particles by index, bins by
** index), so a measurement of the same state gives the same bits.
**
** Bins: a grid divides its box into counts[0] x counts[1] x counts[2] equal
** bins; bin (i, j, k) has index i + nx * (j + ny * k), and its faces are at
** min + (max - min) * i / n, so neighbouring bins share their faces exactly.
** A particle's centre belongs to the bin whose half-open range [lo, hi)
** holds it in every axis.
*/
#ifndef DEMTRACE_KPI_H
#define DEMTRACE_KPI_H

#include <stdbool.h>

#include "demtrace/errors.h"

/* The state to measure: structure of arrays, one entry per particle. */
typedef struct dt_state_view {
    int count;
    const double *px, *py, *pz;   /* m */
    const double *vx, *vy, *vz;   /* m/s, may be NULL (then 0) */
    const double *wx, *wy, *wz;   /* rad/s, may be NULL */
    const double *radius;         /* m */
    const double *mass;           /* kg; may be NULL: then from density */
    double density;               /* kg/m^3, used when mass is NULL and for voidage */
} dt_state_view;

/* An axis-aligned box, m. Valid when min < max in every axis. */
typedef struct dt_box {
    double min[3], max[3];
} dt_box;

/* A regular grid of bins over a box. Valid when every count is >= 1. */
typedef struct dt_bin_grid {
    dt_box box;
    int counts[3];  /* bins along x, y, z */
} dt_bin_grid;

/* ---- geometry ---------------------------------------------------------- */

/* Volume of the part of the sphere (centre, radius) inside the box, m^3.
** Exact where one axis or none cuts the sphere (cap formula); otherwise the
** cross-section (an analytic disc-rectangle area) is integrated by adaptive
** Gauss-Legendre quadrature between its kinks, to about 1e-14 of the
** sphere's volume. */
double dt_sphere_box_volume(const double centre[3], double radius, const dt_box *box);

/* True when sphere and box share interior volume (touching does not count). */
bool dt_sphere_box_overlap(const double centre[3], double radius, const dt_box *box);

/* Mass of particle k, kg: mass[k], or density * 4/3 pi R^3 when mass is NULL. */
double dt_state_mass(const dt_state_view *state, int k);

/* Kinetic energy of particle k, J: 1/2 m v^2 + 1/2 I w^2, I = 2/5 m R^2
** (a solid sphere). */
double dt_state_kinetic_energy(const dt_state_view *state, int k);

/* ---- mass in a compartment --------------------------------------------- */

/* Sum of the masses of the particles whose centres lie below z (strictly),
** kg: the mass in the lower compartment when z is the floor. */
int dt_measure_mass_below(const dt_state_view *state, double z, double *mass,
                          dt_error *err);

/* ---- bulk density, voidage and kinetic energy density per bin ---------- */

typedef struct dt_bin_measures {
    dt_bin_grid grid;
    int bin_count;                   /* nx * ny * nz */
    double bin_volume;               /* m^3 */
    double particle_density;         /* rho_p, kg/m^3: the state's density */
    /* per bin, by bin index; owned, released by dt_bin_measures_free */
    double *solid_volume;            /* m^3 of sphere volume inside the bin
                                     ** (partial-volume counting) */
    double *bulk_density;            /* rho_b: mass of that volume / bin volume,
                                     ** kg/m^3; a particle's mass is spread in
                                     ** proportion to its volume */
    double *voidage;                 /* (rho_p - rho_b) / rho_p */
    int *centre_count;               /* particles whose centre is in the bin */
    double *kinetic_energy_density;  /* J/m^3: kinetic energy of the particles
                                     ** whose centre is in the bin / bin volume
                                     ** (a particle is not split for energy) */
    /* means over the bins (all bins have the same volume) */
    double mean_bulk_density;        /* kg/m^3 */
    double mean_voidage;             /* 1 */
    double mean_kinetic_energy_density; /* J/m^3 */
} dt_bin_measures;

/* Measure every bin of the grid. O(N + bins): each particle visits only the
** bins its bounding box overlaps. Needs state->density > 0 (voidage). */
int dt_measure_bins(const dt_state_view *state, const dt_bin_grid *grid,
                    dt_bin_measures *out, dt_error *err);
void dt_bin_measures_free(dt_bin_measures *m);

/* ---- angle of repose (grid-image method) ------------------------------- */

typedef enum dt_heap_side { DT_SIDE_LEFT = 0, DT_SIDE_RIGHT = 1 } dt_heap_side;

/* Where the heap's crest is, which tells which end of a row is its edge. */
typedef enum dt_heap_shape {
    /* crest against the side wall (image column 0), surface sloping down
    ** toward the centre: the material left on a slide (top angle); the edge
    ** of a row is its largest occupied x */
    DT_HEAP_AGAINST_WALL = 0,
    /* crest at the centre (the image's last column), sloping down toward the
    ** wall: one half of the heap in the lower compartment (bottom angle); the
    ** edge of a row is its smallest occupied x */
    DT_HEAP_CENTRED = 1
} dt_heap_shape;

typedef struct dt_repose_params {
    char name[16];          /* "top", "bottom": names the angle in messages */
    dt_heap_shape shape;
    double width;           /* W, m: the right side is the mirror x -> W - x */
    dt_box left_region;     /* the left half-section, m (x from the wall x = 0,
                            ** y the slice, z from the floor the heap rests on);
                            ** the right side uses its mirror image */
    int bins_x, bins_z;     /* image columns (x) and rows (z); one bin in y */
    double window_low;      /* the window of interest, as fractions of the */
    double window_high;     /* heap's height: default 0.2 and 0.8 */
} dt_repose_params;

/* Image cells. */
enum {
    DT_CELL_EMPTY = 0,      /* no particle volume in the bin */
    DT_CELL_DETACHED = 1,   /* occupied, not connected to the heap */
    DT_CELL_HEAP = 2        /* occupied and part of the isolated heap */
};

/* A least-squares line z = intercept + slope * x (box coordinates, m). */
typedef struct dt_line_fit {
    double slope;           /* dz/dx */
    double intercept;       /* m */
    double r_squared;       /* 1 when the points are on a line */
    int points;
} dt_line_fit;

typedef struct dt_repose_side {
    dt_heap_side side;
    int cols, rows;             /* = bins_x, bins_z */
    /* image[row * cols + col], row 0 on the floor, col 0 at the side wall
    ** (x = 0 on the left, x = W on the right): the right side is stored in
    ** its mirrored frame, so both sides read the same way. Owned. */
    unsigned char *image;
    /* the isolated heap, in image cells */
    int heap_col_min, heap_col_max, heap_row_min, heap_row_max;
    double heap_width, heap_height;     /* m */
    double window_z_low, window_z_high; /* m: rows whose centre lies in
                                        ** [low, high] give edge points */
    int full_rows;              /* rows of the window skipped because they run
                                ** into the image's far end (no free surface) */
    /* edge points: per window row, the outermost heap cell. Owned. */
    int edge_count;
    int *edge_col, *edge_row;   /* image cells */
    double *edge_x, *edge_z;    /* bin centres in box coordinates, m */
    dt_line_fit fit;            /* through the edge points, box coordinates */
    double angle_deg;           /* atan |dz/dx|, 0 ... 90 */
} dt_repose_side;

typedef struct dt_repose_result {
    dt_repose_params params;    /* as measured */
    dt_repose_side sides[2];    /* by dt_heap_side */
    double mean_angle_deg;      /* of the two sides */
} dt_repose_result;

/* Defaults of docs/measurements.md and docs/scenes.md at scale S (x stretched by S):
** top: x in [0, 0.25 S], z in [0.5, 0.7], 50 S x 40 bins; bottom: x in
** [0, 0.25 S], z in [0, 0.3], 50 S x 60 bins; both a 0.05 m slice through the
** middle of the 0.2 m depth, window 20-80 %. The bin size (5 mm) is kept
** when scaled, not the bin count: the edge must be resolved at the particle
** scale, and the heights are not scaled. */
dt_repose_params dt_default_top_repose(double scale);
dt_repose_params dt_default_bottom_repose(double scale);

/* The grid-image method, both sides (docs/measurements.md):
** 1. image: a bin is occupied when any sphere's volume intersects it;
** 2. the heap: the cells 4-connected to an occupied cell of the floor row
**    (and, for a heap against the wall, of the wall column), by flood fill;
** 3. height and width of the heap; window rows whose centre lies between
**    window_low and window_high of the height above the heap's base;
** 4. per window row, the outermost heap cell is an edge point; a row whose
**    outermost cell is the image's far end is skipped (no free surface);
** 5. least squares through the edge points' bin centres, residuals in x
**    (each row gives one measured x at a fixed z); angle = atan |dz/dx|.
** Fails (DT_ERR_INPUT) on bad parameters, an image without a heap, or fewer
** than 2 edge points. out is zeroed first; free it even after a failure. */
int dt_measure_repose(const dt_state_view *state, const dt_repose_params *params,
                      dt_repose_result *out, dt_error *err);
void dt_repose_result_free(dt_repose_result *r);

/* The image as text, top row first, as seen in the box (the right side
** mirrored back): '#' heap, 'o' detached, '.' empty, 'E' edge point; one line
** per row, each ending in '\n'. Returns a malloc'd string, NULL when out of
** memory. */
char *dt_repose_render(const dt_repose_side *side);

/* ---- the draw-down KPI set ---------------------------------------------- */

typedef struct dt_drawdown_regions {
    double scale;            /* S */
    double width;            /* W = 0.5 S, m */
    double depth;            /* 0.2 m */
    double floor_z;          /* the slides' plane, 0.5 m */
    dt_bin_grid bulk;        /* kinetic energy and bulk density: x in [0, W],
                             ** y in [0, 0.2], z in [0.51, 0.66], 10 S x 1 x 4 */
    dt_repose_params top, bottom;
} dt_drawdown_regions;

dt_drawdown_regions dt_default_drawdown_regions(double scale);

/* Which KPIs to compute: the bulk ones are taken just before the slides open,
** the mass and the angles at the end. */
enum {
    DT_KPI_MASS_LOWER = 1 << 0,
    DT_KPI_BULK = 1 << 1,
    DT_KPI_REPOSE_TOP = 1 << 2,
    DT_KPI_REPOSE_BOTTOM = 1 << 3,
    DT_KPI_ALL = (1 << 4) - 1
};

typedef struct dt_drawdown_kpis {
    unsigned computed;       /* DT_KPI_* flags of what was measured */
    double mass_lower;       /* kg: centres below floor_z */
    double mass_total;       /* kg: every particle */
    dt_bin_measures bulk;
    dt_repose_result top, bottom;
} dt_drawdown_kpis;

/* Compute the KPIs named in `what`. out is zeroed first; free it even after a
** failure. */
int dt_measure_drawdown(const dt_state_view *state, const dt_drawdown_regions *regions,
                        unsigned what, dt_drawdown_kpis *out, dt_error *err);
void dt_drawdown_kpis_free(dt_drawdown_kpis *k);

#endif
