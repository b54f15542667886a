/* Small 3-vector helpers for the kernels: plain doubles, no SIMD types, so
** that the arithmetic the compiler emits is exactly the written order.
** Always inlined: the kernels that use them are large enough for the
** compiler's own limits to stop inlining them, and a call per contact for
** three multiplications costs more than the work. */
#ifndef DT_MODELS_VEC3_H
#define DT_MODELS_VEC3_H

#include <math.h>

#define DT_VEC3_INLINE __attribute__((always_inline)) static inline

DT_VEC3_INLINE double dt_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

DT_VEC3_INLINE void dt_cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* v minus its component along the unit vector n. */
DT_VEC3_INLINE void dt_tangential_part(const double v[3], const double n[3], double out[3])
{
    double along = dt_dot3(v, n);
    for (int c = 0; c < 3; c++) out[c] = v[c] - along * n[c];
}

/* Carry a stored vector into the tangent plane of n keeping its length (the
** spec's `rotate`); a vector along n has no tangent direction and becomes 0. */
DT_VEC3_INLINE void dt_rotate_into_plane(double v[3], const double n[3])
{
    double old2 = dt_dot3(v, v);
    if (old2 == 0.0) return;
    double t[3];
    dt_tangential_part(v, n, t);
    double new2 = dt_dot3(t, t);
    double scale = new2 > 0.0 ? sqrt(old2 / new2) : 0.0;
    for (int c = 0; c < 3; c++) v[c] = t[c] * scale;
}

/* Scale v down to length `limit` when longer; returns 1 when it did. */
DT_VEC3_INLINE int dt_limit_length(double v[3], double limit)
{
    double len2 = dt_dot3(v, v);
    if (len2 <= limit * limit) return 0;
    double scale = limit > 0.0 ? limit / sqrt(len2) : 0.0;
    for (int c = 0; c < 3; c++) v[c] *= scale;
    return 1;
}

#endif
