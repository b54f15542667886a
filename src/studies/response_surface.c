/*
** Quadratic response surfaces (see response_surface.h).
**
** The fit solves the normal equations AᵀA c = Aᵀy by Gaussian elimination
** with partial pivoting: at most 10 unknowns, and the parameters are in
** [0, 1], so the small system is well conditioned unless the points are
** degenerate, which a pivot below a relative 1e-12 reports.
*/
#include "studies/response_surface.h"

#include <math.h>
#include <string.h>

int dt_surface_terms(int dims, int order)
{
    return 1 + (order >= 1 ? dims : 0) + (order >= 2 ? dims * (dims + 1) / 2 : 0);
}

/* The basis at p: 1, then p_0 .. p_{d-1}, then p_i p_j for i <= j. */
static void basis(int dims, int order, const double *p, double *out)
{
    int t = 0;
    out[t++] = 1.0;
    if (order >= 1)
        for (int i = 0; i < dims; i++) out[t++] = p[i];
    if (order >= 2)
        for (int i = 0; i < dims; i++)
            for (int j = i; j < dims; j++) out[t++] = p[i] * p[j];
}

static int solve(int n, double a[DT_SURFACE_MAX_TERMS][DT_SURFACE_MAX_TERMS + 1])
{
    double scale = 0;
    for (int i = 0; i < n; i++) scale = fmax(scale, fabs(a[i][i]));
    for (int col = 0; col < n; col++) {
        int pivot = col;
        for (int r = col + 1; r < n; r++)
            if (fabs(a[r][col]) > fabs(a[pivot][col])) pivot = r;
        if (!(fabs(a[pivot][col]) > 1e-12 * scale)) return -1;
        if (pivot != col)
            for (int k = 0; k <= n; k++) {
                double t = a[col][k];
                a[col][k] = a[pivot][k];
                a[pivot][k] = t;
            }
        for (int r = 0; r < n; r++) {
            if (r == col) continue;
            double f = a[r][col] / a[col][col];
            for (int k = col; k <= n; k++) a[r][k] -= f * a[col][k];
        }
    }
    for (int i = 0; i < n; i++) a[i][n] /= a[i][i];
    return 0;
}

int dt_surface_fit(dt_surface *s, int dims, int order, const double *p, const double *y, int count)
{
    memset(s, 0, sizeof *s);
    s->dims = dims;
    s->order = order;
    s->terms = dt_surface_terms(dims, order);
    if (dims < 1 || dims > DT_SURFACE_MAX_DIMS || order < 0 || order > 2 || count < s->terms) return -1;
    double a[DT_SURFACE_MAX_TERMS][DT_SURFACE_MAX_TERMS + 1] = {{0}};
    double phi[DT_SURFACE_MAX_TERMS];
    for (int k = 0; k < count; k++) {
        basis(dims, order, p + (size_t)k * dims, phi);
        for (int i = 0; i < s->terms; i++) {
            for (int j = 0; j < s->terms; j++) a[i][j] += phi[i] * phi[j];
            a[i][s->terms] += phi[i] * y[k];
        }
    }
    if (solve(s->terms, a)) return -1;
    for (int i = 0; i < s->terms; i++) s->coefficient[i] = a[i][s->terms];
    double mean = 0, total = 0, residual = 0;
    for (int k = 0; k < count; k++) mean += y[k] / count;
    for (int k = 0; k < count; k++) {
        double e = y[k] - dt_surface_value(s, p + (size_t)k * dims);
        residual += e * e;
        total += (y[k] - mean) * (y[k] - mean);
    }
    s->r_squared = total > 0 ? 1.0 - residual / total : 1.0;
    return 0;
}

double dt_surface_value(const dt_surface *s, const double *p)
{
    double phi[DT_SURFACE_MAX_TERMS], v = 0;
    basis(s->dims, s->order, p, phi);
    for (int i = 0; i < s->terms; i++) v += s->coefficient[i] * phi[i];
    return v;
}
