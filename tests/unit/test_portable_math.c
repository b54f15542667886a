/*
** dt_log and dt_pow (common/portable_math.h) against references computed
** at 256 bits by mpmath (scripts/portable_math.py reference, stored in
** tests/unit/data/portable_math.txt): the largest error in ulps of the
** exact value, over the ranges the engine uses and the whole range, and
** the special values.
*/
#include "common/portable_math.h"
#include "harness.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The bounds the functions are held to: the last rounding's 0.5 ulp plus
** what the approximation adds (docs/determinism.md). ln x everywhere and
** x^y over the engine's ranges; x^y elsewhere, where near x = 1 a y of up
** to 700 / |ln x| multiplies ln x's error of 2^-68 relative. */
#define MAX_ULPS_ENGINE 0.505
#define MAX_ULPS_ANY 0.52

typedef struct ulp_stats {
    const char *what;
    double bound, max_ulps, worst_x, worst_y;
    int count;
} ulp_stats;

/* The ulp at the exact value hi + lo: a power of two hi with lo pulling the
** value below it is in the binade below. */
static double ulp_at(double hi, double lo)
{
    int e;
    double f = frexp(fabs(hi), &e);  /* |hi| = f 2^e, f in [1/2, 1) */
    if (f == 0.5 && lo != 0.0 && (lo < 0.0) != (hi < 0.0)) e -= 1;
    return ldexp(1.0, e - 53 < -1074 ? -1074 : e - 53);
}

static void record(ulp_stats *s, double got, double x, double y, double hi, double lo)
{
    double ulps = fabs(((got - hi) - lo) / ulp_at(hi, lo));
    if (!(ulps <= s->max_ulps)) s->max_ulps = ulps, s->worst_x = x, s->worst_y = y;
    s->count++;
}

static void report(const ulp_stats *s)
{
    dt_test_report("%s: %d cases, max %.4f ulp (at x = %a, y = %a)", s->what, s->count, s->max_ulps, s->worst_x,
                   s->worst_y);
}

typedef struct reference {
    ulp_stats log_restitution, log_all, pow_overlap, pow_inverse, pow_all;
    int lines;
} reference;

/* Every case of the reference file into the statistics of its ranges. */
static int check_reference_file(reference *r)
{
    const char *source = getenv("DEMTRACE_SOURCE");
    char path[4096];
    snprintf(path, sizeof path, "%s/tests/unit/data/portable_math.txt", source ? source : ".");
    FILE *f = fopen(path, "r");
    if (!f) return -1;
    char line[256], kind[8];
    while (fgets(line, sizeof line, f)) {
        double x, y, hi, lo;
        if (line[0] == '#') continue;
        if (sscanf(line, "%7s %la %la %la %la", kind, &x, &y, &hi, &lo) != 5) break;
        r->lines++;
        if (strcmp(kind, "log") == 0) {
            double got = dt_log(x);
            if (x >= 0.01 && x <= 1.0) record(&r->log_restitution, got, x, y, hi, lo);
            record(&r->log_all, got, x, y, hi, lo);
        } else {
            double got = dt_pow(x, y);
            if (x >= 1e-12 && x <= 1e-2 && y >= 1.5 && y <= 2.0) record(&r->pow_overlap, got, x, y, hi, lo);
            if (x <= 1.0 && y >= 0.5 && y <= 1.0 / 1.5) record(&r->pow_inverse, got, x, y, hi, lo);
            record(&r->pow_all, got, x, y, hi, lo);
        }
    }
    fclose(f);
    return 0;
}

static void within_bound_of_the_references(void)
{
    reference r = {.log_restitution = {"ln x, x in [0.01, 1] (restitution)", MAX_ULPS_ENGINE},
                   .log_all = {"ln x, all (near 1, seams, subnormal, extremes)", MAX_ULPS_ENGINE},
                   .pow_overlap = {"x^y, x in [1e-12, 1e-2], y in [1.5, 2] (overlap^m)", MAX_ULPS_ENGINE},
                   .pow_inverse = {"x^y, x in [1e-24, 1], y in [1/2, 1/1.5] (x^(1/m))", MAX_ULPS_ENGINE},
                   .pow_all = {"x^y, all (any normal result, x near 1 with large y, exact cases)", MAX_ULPS_ANY}};
    CHECK_MSG(check_reference_file(&r) == 0, "cannot read tests/unit/data/portable_math.txt under DEMTRACE_SOURCE");
    const ulp_stats *all[] = {&r.log_restitution, &r.log_all, &r.pow_overlap, &r.pow_inverse, &r.pow_all};
    for (int k = 0; k < 5; k++) report(all[k]);
    CHECK_MSG(r.lines == 6232, "%d reference cases read, the file has 6232", r.lines);
    CHECK(r.log_restitution.count >= 800 && r.pow_overlap.count >= 2000 && r.pow_inverse.count >= 1000);
    for (int k = 0; k < 5; k++)
        CHECK_MSG(all[k]->max_ulps <= all[k]->bound, "%s: %.4f ulp at x = %a, y = %a, above %g", all[k]->what,
                  all[k]->max_ulps, all[k]->worst_x, all[k]->worst_y, all[k]->bound);
}

/* Bits compared, so that -0 and +0 and every NaN count. */
static int same(double a, double b)
{
    return (isnan(a) && isnan(b)) || (a == b && signbit(a) == signbit(b));
}

static void special_values(void)
{
    const struct { double x, want; } logs[] = {
        {1.0, 0.0}, {0.0, -INFINITY}, {-0.0, -INFINITY}, {INFINITY, INFINITY}, {-1.0, NAN}, {-INFINITY, NAN},
        {NAN, NAN}, {2.0, 0x1.62e42fefa39efp-1}, {0x1p-1074, -0x1.74385446d71c3p+9}};
    for (size_t k = 0; k < sizeof logs / sizeof logs[0]; k++)
        CHECK_MSG(same(dt_log(logs[k].x), logs[k].want), "dt_log(%a) = %a, expected %a", logs[k].x,
                  dt_log(logs[k].x), logs[k].want);
    const struct { double x, y, want; } pows[] = {
        {2.5, 0.0, 1.0}, {NAN, 0.0, 1.0}, {1.0, NAN, 1.0}, {1.0, INFINITY, 1.0}, {NAN, 1.5, NAN},
        {2.0, NAN, NAN}, {-1.0, 2.0, NAN}, {-8.0, 1.0 / 3.0, NAN}, {0.0, 1.5, 0.0}, {-0.0, 3.0, 0.0},
        {0.0, -1.5, INFINITY}, {INFINITY, 0.5, INFINITY}, {INFINITY, -0.5, 0.0}, {2.0, 1024.0, INFINITY},
        {2.0, -1075.0, 0.0}, {0.5, INFINITY, 0.0}, {2.0, INFINITY, INFINITY}, {2.0, -INFINITY, 0.0},
        {0.5, -INFINITY, INFINITY}, {1e-300, 1e300, 0.0}, {4.0, 0.5, 2.0}, {8.0, 1.0 / 3.0, 2.0},
        {2.0, -1074.0, 0x1p-1074}, {2.0, 1023.0, 0x1p1023}};
    for (size_t k = 0; k < sizeof pows / sizeof pows[0]; k++)
        CHECK_MSG(same(dt_pow(pows[k].x, pows[k].y), pows[k].want), "dt_pow(%a, %a) = %a, expected %a",
                  pows[k].x, pows[k].y, dt_pow(pows[k].x, pows[k].y), pows[k].want);
}

DT_TESTS(DT_TEST(within_bound_of_the_references), DT_TEST(special_values))
