/*
** Loose packing generator (see generate.h).
**
** The overlap test looks only at the 27 grid cells around a candidate: cells
** are at least one diameter wide, so no sphere farther away can overlap.
** The grid is capped at a few cells per sphere so that a huge, sparse region
** does not allocate a huge empty grid; cells then simply hold more spheres.
** Spheres may touch (distance == diameter) but never overlap.
*/
#include "scene/generate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/scene_internal.h"

static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

void dt_rng_seed(dt_rng *rng, uint64_t seed)
{
    /* splitmix64 never yields four zero words, the one state xoshiro
    ** cannot leave. */
    for (int k = 0; k < 4; k++) rng->s[k] = splitmix64(&seed);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

uint64_t dt_rng_next(dt_rng *rng)
{
    uint64_t *s = rng->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double dt_rng_unit(dt_rng *rng)
{
    return (double)(dt_rng_next(rng) >> 11) * 0x1.0p-53;
}

/* The grid over the region of admissible centres. */
typedef struct grid {
    double lo[3], span[3], cell[3];
    long dims[3];
    long cells;
    int *head;   /* [cells] first sphere in the cell, -1 when empty */
    int *next;   /* [count] next sphere in the same cell, -1 at the end */
} grid;

static const char axis_name[3] = {'x', 'y', 'z'};

static int grid_init(grid *g, const dt_loose_spec *spec, dt_error *err)
{
    const double diameter = 2 * spec->radius;
    const long max_cells = 4L * spec->count + 64;
    double size = diameter;
    for (int a = 0; a < 3; a++) {
        g->lo[a] = spec->min[a] + spec->radius;
        g->span[a] = (spec->max[a] - spec->radius) - g->lo[a];
    }
    /* Counted in doubles until capped: a tiny radius in a large region would
    ** overflow any integer. */
    double n[3];
    for (;;) {
        double cells = 1;
        for (int a = 0; a < 3; a++) {
            n[a] = floor(g->span[a] / size);
            if (!(n[a] >= 1)) n[a] = 1;
            cells *= n[a];
        }
        if (cells <= (double)max_cells) break;
        size *= 1.25;
    }
    for (int a = 0; a < 3; a++) g->dims[a] = (long)n[a];
    g->cells = g->dims[0] * g->dims[1] * g->dims[2];
    /* Dividing the span into whole cells keeps every cell >= size wide. */
    for (int a = 0; a < 3; a++)
        g->cell[a] = g->span[a] > 0 ? g->span[a] / (double)g->dims[a] : 1;
    g->head = malloc((size_t)g->cells * sizeof *g->head);
    g->next = malloc((size_t)spec->count * sizeof *g->next);
    if (!g->head || !g->next) {
        free(g->head);
        free(g->next);
        return dt_fail(err, DT_ERR_INTERNAL,
                       "out of memory for a grid of %ld cells", g->cells);
    }
    for (long k = 0; k < g->cells; k++) g->head[k] = -1;
    return 0;
}

static long cell_coordinate(const grid *g, int a, double x)
{
    long c = (long)((x - g->lo[a]) / g->cell[a]);
    return c < 0 ? 0 : (c >= g->dims[a] ? g->dims[a] - 1 : c);
}

static long cell_of(const grid *g, const double x[3])
{
    long cx = cell_coordinate(g, 0, x[0]);
    long cy = cell_coordinate(g, 1, x[1]);
    long cz = cell_coordinate(g, 2, x[2]);
    return (cz * g->dims[1] + cy) * g->dims[0] + cx;
}

static bool overlaps_any(const grid *g, const double *xyz, const double x[3],
                         double diameter_sq)
{
    long c[3];
    for (int a = 0; a < 3; a++) c[a] = cell_coordinate(g, a, x[a]);
    for (long z = c[2] - 1; z <= c[2] + 1; z++) {
        if (z < 0 || z >= g->dims[2]) continue;
        for (long y = c[1] - 1; y <= c[1] + 1; y++) {
            if (y < 0 || y >= g->dims[1]) continue;
            for (long xc = c[0] - 1; xc <= c[0] + 1; xc++) {
                if (xc < 0 || xc >= g->dims[0]) continue;
                long cell = (z * g->dims[1] + y) * g->dims[0] + xc;
                for (int j = g->head[cell]; j >= 0; j = g->next[j]) {
                    double dx = x[0] - xyz[3 * j];
                    double dy = x[1] - xyz[3 * j + 1];
                    double dz = x[2] - xyz[3 * j + 2];
                    if (dx * dx + dy * dy + dz * dz < diameter_sq) return true;
                }
            }
        }
    }
    return false;
}

int dt_loose_check(const dt_loose_spec *spec, dt_error *err)
{
    char text[32];
    if (spec->count < 1)
        return dt_fail(err, DT_ERR_INPUT, "expected a count >= 1, got %d",
                       spec->count);
    if (!(spec->radius > 0) || !isfinite(spec->radius))
        return dt_fail(err, DT_ERR_INPUT, "expected a radius > 0, got %g",
                       spec->radius);
    double volume = 1;
    for (int a = 0; a < 3; a++) {
        double extent = spec->max[a] - spec->min[a];
        if (!isfinite(extent) || !(extent >= 2 * spec->radius)) {
            snprintf(text, sizeof text, "%.6g", extent);
            return dt_fail(err, DT_ERR_INPUT,
                           "expected a region at least 2 x radius = %.6g wide on "
                           "every axis, got %s on %c",
                           2 * spec->radius, text, axis_name[a]);
        }
        volume *= extent;
    }
    double fraction = spec->count * (4.0 / 3.0) * M_PI * spec->radius *
                      spec->radius * spec->radius / volume;
    if (fraction > DT_LOOSE_MAX_FRACTION)
        return dt_fail(err, DT_ERR_INPUT,
                       "expected a region that can hold %d spheres of radius "
                       "%.6g loosely (solid fraction at most %.2f), got a solid "
                       "fraction of %.3f",
                       spec->count, spec->radius, DT_LOOSE_MAX_FRACTION, fraction);
    return 0;
}

/* Place the spheres: xyz[3 k] is sphere k in placement order. */
static int place(const dt_loose_spec *spec, grid *g, double *xyz, dt_error *err)
{
    const double diameter = 2 * spec->radius;
    const double diameter_sq = diameter * diameter;
    const double budget = (double)DT_LOOSE_ATTEMPTS_PER_SPHERE * spec->count;
    dt_rng rng;
    dt_rng_seed(&rng, spec->seed);
    int placed = 0, in_a_row = 0;
    double attempts = 0;
    while (placed < spec->count) {
        double x[3];
        for (int a = 0; a < 3; a++) x[a] = g->lo[a] + dt_rng_unit(&rng) * g->span[a];
        attempts += 1;
        if (overlaps_any(g, xyz, x, diameter_sq)) {
            if (++in_a_row >= DT_LOOSE_MAX_REJECTS || attempts >= budget) {
                double fraction = placed * (4.0 / 3.0) * M_PI * spec->radius *
                                  spec->radius * spec->radius;
                for (int a = 0; a < 3; a++) fraction /= spec->max[a] - spec->min[a];
                char why[64];
                if (in_a_row >= DT_LOOSE_MAX_REJECTS)
                    snprintf(why, sizeof why, "%d rejected attempts in a row",
                             DT_LOOSE_MAX_REJECTS);
                else
                    snprintf(why, sizeof why, "%d attempts per sphere",
                             DT_LOOSE_ATTEMPTS_PER_SPHERE);
                return dt_fail(err, DT_ERR_INPUT,
                               "gave up after %s with %d of %d spheres placed "
                               "(solid fraction %.3f); expected fewer particles "
                               "or a larger region",
                               why, placed, spec->count, fraction);
            }
            continue;
        }
        in_a_row = 0;
        memcpy(&xyz[3 * placed], x, sizeof x);
        long cell = cell_of(g, x);
        g->next[placed] = g->head[cell];
        g->head[cell] = placed;
        placed++;
    }
    return 0;
}

/* Counting sort by cell, stable in placement order: the scene's order. */
static int emit(const dt_loose_spec *spec, const grid *g, const double *xyz,
                dt_scene *scene, dt_error *err)
{
    int n = spec->count;
    long *start = calloc((size_t)g->cells + 1, sizeof *start);
    dt_particle_def *out = malloc((size_t)n * sizeof *out);
    long *cell = malloc((size_t)n * sizeof *cell);
    int status = 0;
    if (!start || !out || !cell) {
        status = dt_fail(err, DT_ERR_INTERNAL, "out of memory for %d particles", n);
        goto done;
    }
    for (int k = 0; k < n; k++) {
        cell[k] = cell_of(g, &xyz[3 * k]);
        start[cell[k] + 1]++;
    }
    for (long c = 0; c < g->cells; c++) start[c + 1] += start[c];
    for (int k = 0; k < n; k++) {
        dt_particle_def *p = &out[start[cell[k]]++];
        memset(p, 0, sizeof *p);
        memcpy(p->position, &xyz[3 * k], sizeof p->position);
        p->radius = spec->radius;
        p->material = spec->material;
        p->fixed_rotation = spec->fixed_rotation;
    }
    if (dt_scene_append_particles(scene, out, n) < 0)
        status = dt_fail(err, DT_ERR_INTERNAL, "out of memory for %d particles", n);
done:
    free(start);
    free(out);
    free(cell);
    return status;
}

int dt_generate_loose(const dt_loose_spec *spec, dt_scene *scene, dt_error *err)
{
    if (dt_loose_check(spec, err) < 0) return -1;
    grid g;
    if (grid_init(&g, spec, err) < 0) return -1;
    double *xyz = malloc((size_t)spec->count * 3 * sizeof *xyz);
    int status;
    if (!xyz)
        status = dt_fail(err, DT_ERR_INTERNAL, "out of memory for %d particles",
                         spec->count);
    else if ((status = place(spec, &g, xyz, err)) == 0)
        status = emit(spec, &g, xyz, scene, err);
    free(xyz);
    free(g.head);
    free(g.next);
    return status;
}
