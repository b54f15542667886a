/*
** Bulk density, voidage and kinetic energy density per bin (docs/measurements.md,
** "Voidage and kinetic energy density").
**
** Bulk density counts the part of each sphere inside each bin (partial-volume
** counting): a particle's mass is spread over the bins in proportion to the
** volume of it each one holds, so the bins of a tiling add up to the mass in
** their union. Kinetic energy is not split: a particle's whole energy goes to
** the bin holding its centre (energy density is a per-particle average, and
** splitting a rotating sphere's energy by volume would have no meaning).
**
** Cost is O(N + bins): each particle visits only the bins its bounding box
** overlaps, and the sums run in particle order, so the result is
** deterministic.
*/
#include "measure_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void dt_bin_measures_free(dt_bin_measures *m)
{
    if (!m) return;
    free(m->solid_volume);
    free(m->bulk_density);
    free(m->voidage);
    free(m->centre_count);
    free(m->kinetic_energy_density);
    memset(m, 0, sizeof *m);
}

/* Bin of a centre along one axis, or -1 outside [lo, hi). */
static int centre_bin(double lo, double hi, int n, double p)
{
    if (!(p >= lo && p < hi)) return -1;
    int i = (int)floor((p - lo) * (double)n / (hi - lo));
    if (i >= n) i = n - 1;
    /* the faces are dt_kpi_face(): move by one where rounding disagrees */
    if (i > 0 && p < dt_kpi_face(lo, hi, i, n)) i--;
    else if (i + 1 < n && p >= dt_kpi_face(lo, hi, i + 1, n)) i++;
    return i;
}

static dt_box bin_box(const dt_bin_grid *g, int i, int j, int k)
{
    const int idx[3] = {i, j, k};
    dt_box b;
    for (int a = 0; a < 3; a++) {
        b.min[a] = dt_kpi_face(g->box.min[a], g->box.max[a], idx[a], g->counts[a]);
        b.max[a] = dt_kpi_face(g->box.min[a], g->box.max[a], idx[a] + 1, g->counts[a]);
    }
    return b;
}

/* Spread particle k's volume and mass over the bins it overlaps. */
static void add_particle_volume(const dt_state_view *s, int k, dt_bin_measures *m,
                                double *mass_in_bin)
{
    const dt_bin_grid *g = &m->grid;
    const double c[3] = {s->px[k], s->py[k], s->pz[k]};
    const double r = s->radius[k];
    int first[3], last[3];
    for (int a = 0; a < 3; a++)
        if (!dt_kpi_bin_span(g->box.min[a], g->box.max[a], g->counts[a], c[a] - r,
                             c[a] + r, &first[a], &last[a]))
            return;
    const double sphere = 4.0 / 3.0 * M_PI * r * r * r;
    const double mass_per_volume = dt_state_mass(s, k) / sphere;   /* kg/m^3 */
    for (int bk = first[2]; bk <= last[2]; bk++)
        for (int bj = first[1]; bj <= last[1]; bj++)
            for (int bi = first[0]; bi <= last[0]; bi++) {
                dt_box b = bin_box(g, bi, bj, bk);
                double v = dt_sphere_box_volume(c, r, &b);
                if (v <= 0.0) continue;
                int index = bi + g->counts[0] * (bj + g->counts[1] * bk);
                m->solid_volume[index] += v;
                mass_in_bin[index] += v * mass_per_volume;
            }
}

int dt_measure_bins(const dt_state_view *state, const dt_bin_grid *grid,
                    dt_bin_measures *out, dt_error *err)
{
    memset(out, 0, sizeof *out);
    if (dt_kpi_check_state(state, true, "bins", err) || dt_kpi_check_grid(grid, "bins", err))
        return -1;
    if (!(state->density > 0.0))
        return dt_fail(err, DT_ERR_INPUT,
                       "bins: particle density %g kg/m^3; expected > 0 (voidage needs it)",
                       state->density);
    out->grid = *grid;
    const int nx = grid->counts[0], ny = grid->counts[1], nz = grid->counts[2];
    const size_t n = (size_t)nx * (size_t)ny * (size_t)nz;
    if (n > (size_t)1 << 28)
        return dt_fail(err, DT_ERR_INPUT, "bins: grid of %d x %d x %d bins; expected at most 2^28",
                       nx, ny, nz);
    out->bin_count = (int)n;
    out->particle_density = state->density;
    out->solid_volume = calloc(n, sizeof(double));
    out->bulk_density = calloc(n, sizeof(double));
    out->voidage = calloc(n, sizeof(double));
    out->centre_count = calloc(n, sizeof(int));
    out->kinetic_energy_density = calloc(n, sizeof(double));
    if (!out->solid_volume || !out->bulk_density || !out->voidage || !out->centre_count ||
        !out->kinetic_energy_density) {
        dt_bin_measures_free(out);
        return dt_fail(err, DT_ERR_INTERNAL, "bins: out of memory for %zu bins", n);
    }
    const dt_box *box = &grid->box;
    out->bin_volume = (box->max[0] - box->min[0]) * (box->max[1] - box->min[1]) *
                      (box->max[2] - box->min[2]) / (double)n;

    /* bulk_density holds the mass first, kinetic_energy_density the energy */
    for (int k = 0; k < state->count; k++) {
        add_particle_volume(state, k, out, out->bulk_density);
        int i = centre_bin(box->min[0], box->max[0], nx, state->px[k]);
        int j = centre_bin(box->min[1], box->max[1], ny, state->py[k]);
        int l = centre_bin(box->min[2], box->max[2], nz, state->pz[k]);
        if (i < 0 || j < 0 || l < 0) continue;
        int index = i + nx * (j + ny * l);
        out->centre_count[index]++;
        out->kinetic_energy_density[index] += dt_state_kinetic_energy(state, k);
    }
    double sum_density = 0.0, sum_voidage = 0.0, sum_energy = 0.0;
    for (size_t b = 0; b < n; b++) {
        out->bulk_density[b] /= out->bin_volume;
        out->kinetic_energy_density[b] /= out->bin_volume;
        out->voidage[b] = (state->density - out->bulk_density[b]) / state->density;
        sum_density += out->bulk_density[b];
        sum_voidage += out->voidage[b];
        sum_energy += out->kinetic_energy_density[b];
    }
    out->mean_bulk_density = sum_density / (double)n;
    out->mean_voidage = sum_voidage / (double)n;
    out->mean_kinetic_energy_density = sum_energy / (double)n;
    return 0;
}
