/* Small 3-vector helpers for the kernels: plain doubles, no SIMD types, so
** that the arithmetic the compiler emits is exactly the written order.
** Always inlined: the kernels that use them are large enough for the
** compiler's own limits to stop inlining them, and a call per contact for
** three multiplications costs more than the work. */
#ifndef DT_MODELS_VEC3_H
#define DT_MODELS_VEC3_H

#include <math.h>
#include <stdbool.h>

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

/* The two helpers below are written without branches: every value is
** computed in every case and the case's result is then selected, so that
** the contact law vectorises over a batch of contacts (engine/contact_batch.c). A select
** picks exactly the value the branch would have produced, so the bits are
** those of the branching code; the unselected values (a division by zero,
** say) are discarded, and no floating-point trap is ever enabled. */

/* Carry a stored vector into the tangent plane of n keeping its length (the
** spec's `rotate`); a vector along n has no tangent direction and becomes 0;
** a zero vector stays as it is. */
DT_VEC3_INLINE void dt_rotate_into_plane(double v[3], const double n[3])
{
    double old2 = dt_dot3(v, v);
    double t[3];
    dt_tangential_part(v, n, t);
    double new2 = dt_dot3(t, t);
    double scale = sqrt(old2 / new2);
    scale = new2 > 0.0 ? scale : 0.0;
    bool unchanged = old2 == 0.0;
    for (int c = 0; c < 3; c++) v[c] = unchanged ? v[c] : t[c] * scale;
}

/* Scale v down to length `limit` when longer; returns 1 when it did. */
DT_VEC3_INLINE double dt_limit_length(double v[3], double limit)
{
    double len2 = dt_dot3(v, v);
    bool longer = !(len2 <= limit * limit);
    double scale = limit / sqrt(len2);
    scale = limit > 0.0 ? scale : 0.0;
    for (int c = 0; c < 3; c++) v[c] = longer ? v[c] * scale : v[c];
    return longer ? 1.0 : 0.0;
}

#endif
