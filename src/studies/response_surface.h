/*
** A polynomial response surface of order 0, 1 or 2 over up to
** DT_SURFACE_MAX_DIMS parameters, fitted by least squares to the runs of a
** study: y(p) ≈ c0 (order 0), + Σ c_i p_i (order 1), + Σ_{i<=j} c_ij p_i p_j
** (order 2). The calibration fits a quadratic to its coarse stage and an
** order 0 or 1 correction to its fine runs (docs/calibrate.md).
**
** The parameters are given normalized to [0, 1] (the caller maps its
** ranges), which keeps the normal equations well conditioned whatever the
** units. A full quadratic needs 1 + P + P(P+1)/2 coefficients: 3, 6 and 10
** for 1, 2 and 3 parameters, hence at least as many runs; a plane 1 + P.
*/
#ifndef DT_STUDIES_RESPONSE_SURFACE_H
#define DT_STUDIES_RESPONSE_SURFACE_H

#define DT_SURFACE_MAX_DIMS 3
#define DT_SURFACE_MAX_TERMS 10

typedef struct dt_surface {
    int dims, order, terms;
    double coefficient[DT_SURFACE_MAX_TERMS];
    double r_squared;     /* of the fit on its own points; 1 when y is constant */
} dt_surface;

/* Terms of a full polynomial of `order` (0, 1, 2) in `dims` parameters. */
int dt_surface_terms(int dims, int order);

/* Fit to `count` points: p[k * dims + i] is parameter i of point k, y[k]
** its value. Returns 0, or -1 when the points do not determine the surface
** (fewer points than terms, or all on a lower-dimensional set). */
int dt_surface_fit(dt_surface *s, int dims, int order, const double *p, const double *y, int count);

double dt_surface_value(const dt_surface *s, const double *p);

#endif
