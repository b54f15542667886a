/*
** ln and pow from IEEE-754 basic operations (see portable_math.h).
**
** ln x = e ln 2 - ln r_j + log1p(u),  x = 2^e m,  u = m r_j - 1,
** carried as a double-double (hi + lo, about 2^-68 relative) so that pow
** can multiply it by y without losing the bits a large y would show.
** x^y = exp(y ln x) = 2^k 2^(j/128) exp(r),  y ln x = (128 k + j) ln2/128 + r.
** The tables and the polynomials' error bounds are in
** portable_math_tables.h; the error analysis is in the comments below and
** the measured accuracy in docs/determinism.md.
**
** Exact steps are exact by Sterbenz's lemma (a - b is exact when
** b/2 <= a <= 2b) or by counting bits (a product of a p-bit and a q-bit
** number is exact when p + q <= 53). Dekker's and Knuth's error-free
** transformations below need no FMA.
*/
#include "common/portable_math.h"

#include <float.h>
#include <math.h>   /* INFINITY and NAN only: no libm function is called */
#include <stdint.h>
#include <string.h>

#if FLT_EVAL_METHOD != 0
#error "portable_math.c needs double operations rounded to double (FLT_EVAL_METHOD 0), e.g. SSE2, not x87"
#endif

#include "common/portable_math_tables.h"

#define EXPONENT_BITS 0x7ff0000000000000ull
#define FRACTION_BITS 0x000fffffffffffffull
#define ONE_BITS 0x3ff0000000000000ull
#define LOW_27_BITS 0x0000000007ffffffull
#define SQRT2 0x1.6a09e667f3bcdp0   /* sqrt(2) rounded up: m in [SQRT2 / 2, SQRT2] */
#define ROUND_SHIFT 0x1.8p52          /* (t + ROUND_SHIFT) - ROUND_SHIFT: t to the nearest integer */
#define VELTKAMP 134217729.0          /* 2^27 + 1: splits a double into two 26-bit halves */

static uint64_t bits_of(double x)
{
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return b;
}

static double double_of(uint64_t b)
{
    double x;
    memcpy(&x, &b, sizeof x);
    return x;
}

/* s + err = a + b exactly, when |a| >= |b| or a = 0 (Dekker). */
static inline void fast_two_sum(double a, double b, double *s, double *err)
{
    *s = a + b;
    *err = b - (*s - a);
}

/* s + err = a + b exactly, for any a, b (Knuth). */
static inline void two_sum(double a, double b, double *s, double *err)
{
    double sum = a + b, b_part = sum - a;
    *err = (a - (sum - b_part)) + (b - b_part);
    *s = sum;
}

/* hi + lo = a, each with at most 26 significant bits (Veltkamp); |a| < 2^995. */
static inline void split(double a, double *hi, double *lo)
{
    double t = VELTKAMP * a;
    *hi = t - (t - a);
    *lo = a - *hi;
}

/* p + err = a b exactly, barring underflow (Dekker). */
static inline void two_prod(double a, double b, double *p, double *err)
{
    double a_hi, a_lo, b_hi, b_lo;
    split(a, &a_hi, &a_lo);
    split(b, &b_hi, &b_lo);
    *p = a * b;
    *err = ((a_hi * b_hi - *p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo;
}

/* ln x = hi + lo for finite x > 0, |lo| <= ulp(hi) / 2, with an error of
** about 2^-68 |ln x| (2^-70 and less within 2^-8 of x = 1). Inlined into
** both callers: pow is on the engine's hot path. */
__attribute__((always_inline)) static inline void log_parts(double x, double *hi, double *lo)
{
    uint64_t b = bits_of(x);
    int e = (int)(b >> 52) - 1023;
    if ((b & EXPONENT_BITS) == 0) {  /* subnormal: 2^54 x is normal, and exact */
        b = bits_of(x * 0x1p54);
        e = (int)(b >> 52) - 1023 - 54;
    }
    double m = double_of((b & FRACTION_BITS) | ONE_BITS);  /* [1, 2) */
    if (m > SQRT2) {
        m *= 0.5;
        e += 1;
    }
    /* j = round((m - 1) 128), ties up: every step is exact for m in [0.7, 1.5] */
    int j = (int)((m - 1.0) * 128.0 + 64.5) - 64;
    const struct log_entry *t = &log_table[j - LOG_J_MIN];

    /* u = m r_j - 1 exactly as u_hi + u_lo: m_hi has 26 significant bits
    ** and m_lo 27, r_j 26, so both products are exact; m_hi r_j is within
    ** 2^-7.5 of 1, so subtracting 1 is exact. |u| <= 2^-7.508. */
    double m_hi = double_of(bits_of(m) & ~LOW_27_BITS), m_lo = m - m_hi;
    double u_hi, u_lo;
    two_sum(m_hi * t->r - 1.0, m_lo * t->r, &u_hi, &u_lo);

    /* The leading terms, largest first: e ln2_hi (exact: 11-bit e, 42-bit
    ** ln2_hi); -ln r_j (|.| <= 0.353 < ln 2); u_hi (below |ln r_j| when
    ** j != 0); -u_hi^2 / 2 (exact as -u_sq / 2, u_sq + u_sq_err = u_hi^2).
    ** Each is at most the sum before it, or that sum is 0, so fast_two_sum
    ** keeps every rounding error. */
    double u_sq, u_sq_err;
    two_prod(u_hi, u_hi, &u_sq, &u_sq_err);
    double s1, err1, s2, err2, s3, err3;
    fast_two_sum((double)e * LN2_HI, t->neg_log_r_hi, &s1, &err1);
    fast_two_sum(s1, u_hi, &s2, &err2);
    fast_two_sum(s2, -0.5 * u_sq, &s3, &err3);

    /* log1p(u) - u + u^2/2 = u^3 (1/3 - u/4 + ...), on u_hi; |.| <= 2^-24,
    ** so its rounding errors are below 2^-75. u_lo enters as u_lo (1 - u_hi). */
    const double *c = log1p_coeff, u = u_hi;
    double cubic = u_sq * u * (c[1] + u * (c[2] + u * (c[3] + u * (c[4] + u * (c[5] + u * c[6])))));
    double small = ((double)e * LN2_LO + t->neg_log_r_lo) + (err1 + err2 + err3) +
                   (u_lo - u_hi * u_lo - 0.5 * u_sq_err);
    fast_two_sum(s3, cubic + small, hi, lo);
}

/* exp(z_hi + z_lo) for |z_hi| <= 746, |z_lo| <= 2^-52 |z_hi|: the last
** rounding's 0.5 ulp plus at most 2^-60.4 relative before it (0.006 ulp). */
static double exp_parts(double z_hi, double z_lo)
{
    /* z = n ln2/128 + r. n is within 1/2 + 2^-34.9 of z 128/ln2 and
    ** |n| < 2^17.1, so n step_hi is exact (35 bits) and z_hi - n step_hi is
    ** exact (Sterbenz); |r| <= 2^-8.529 (portable_math_tables.h). */
    double nd = (z_hi * EXP_INV_STEP + ROUND_SHIFT) - ROUND_SHIFT;
    int n = (int)nd;
    double r, r_err;
    two_sum(z_hi - nd * EXP_STEP_HI, z_lo - nd * EXP_STEP_LO, &r, &r_err);

    /* exp(r + r_err) - 1 = q: the Taylor tail (error 2^-72) plus r_err
    ** (exp(r_err) = 1 + r_err to 2^-122); q is rounded once, at r + tail */
    const double *c = expm1_coeff;
    double tail = c[0] + r * (c[1] + r * (c[2] + r * (c[3] + r * c[4])));
    double q = r + (r * r * tail + r_err);

    /* 2^(j/128) (1 + q) with 2^(j/128) = hi + lo: hi + (hi q + lo (1 + q)),
    ** one rounding at the end; the sum lies in [0.99, 2.01]. */
    int j = (int)((unsigned)n & 127u), k = (n - j) / 128;  /* n = 128 k + j, 0 <= j < 128 */
    const struct exp_entry *t = &exp_table[j];
    double v = t->hi + (t->hi * q + (t->lo + t->lo * q));

    /* v 2^k: exact for a normal result; one more rounding below 2^-1022 */
    if (k > 1023) return v * 2.0 * 0x1p1023;
    if (k >= -1021) return v * double_of((uint64_t)(k + 1023) << 52);
    return v * double_of((uint64_t)(k + 64 + 1023) << 52) * 0x1p-64;
}

double dt_log(double x)
{
    if (!(x > 0.0)) return x == 0.0 ? -INFINITY : NAN;
    if (x == INFINITY) return x;
    double hi, lo;
    log_parts(x, &hi, &lo);
    return hi + lo;
}

/* x^y where x is not finite and positive or y is not finite. */
static double pow_special(double x, double y)
{
    if (y == 0.0 || x == 1.0) return 1.0;
    if (x != x || y != y || x < 0.0) return NAN;
    if (x == 0.0) return y > 0.0 ? 0.0 : INFINITY;
    if (x == INFINITY) return y > 0.0 ? INFINITY : 0.0;
    return (x > 1.0) == (y > 0.0) ? INFINITY : 0.0;  /* y = +-inf */
}

double dt_pow(double x, double y)
{
    /* y - y is 0 for finite y only. y = 0 and x = 1 need no case: ln 1 = 0
    ** exactly, and exp(0) = 1 exactly. */
    if (!(x > 0.0 && x < INFINITY && y - y == 0.0)) return pow_special(x, y);
    double l_hi, l_lo;
    log_parts(x, &l_hi, &l_lo);
    /* y ln x = z_hi + z_lo. Beyond these bounds the result overflows or
    ** underflows (exp(709.79) > DBL_MAX, exp(-745.14) < 2^-1075); within
    ** them |y| < 2^63 (|ln x| >= 2^-53 for x != 1), so two_prod cannot overflow. */
    double z_hi = y * l_hi;
    if (z_hi > 709.79) return INFINITY;
    if (z_hi < -745.14) return 0.0;
    double product, product_err;
    two_prod(y, l_hi, &product, &product_err);
    return exp_parts(product, product_err + y * l_lo);
}
