/*
** The calibration's quadratic response surface: an exact quadratic is
** recovered from a grid, a noisy one is fitted in the least-squares sense,
** and points that cannot determine a quadratic are refused.
*/
#include "harness.h"
#include "studies/response_surface.h"

#include <math.h>

/* y = 2 - p0 + 3 p1 + 0.5 p0^2 - 4 p0 p1 + 1.5 p1^2 on a 4 x 4 grid. */
static double quadratic(const double *p)
{
    return 2 - p[0] + 3 * p[1] + 0.5 * p[0] * p[0] - 4 * p[0] * p[1] + 1.5 * p[1] * p[1];
}

static void recovers_an_exact_quadratic_in_two_parameters(void)
{
    double p[32], y[16];
    for (int k = 0; k < 16; k++) {
        p[2 * k] = (k % 4) / 3.0;
        p[2 * k + 1] = (k / 4) / 3.0;
        y[k] = quadratic(p + 2 * k);
    }
    dt_surface s;
    CHECK(dt_surface_fit(&s, 2, 2, p, y, 16) == 0);
    CHECK(s.terms == 6);
    const double expected[6] = {2, -1, 3, 0.5, -4, 1.5};  /* 1, p0, p1, p0^2, p0 p1, p1^2 */
    for (int t = 0; t < 6; t++) CHECK_NEAR(s.coefficient[t], expected[t], 1e-12);
    CHECK_NEAR(s.r_squared, 1.0, 1e-12);
    const double between[2] = {0.37, 0.81};
    CHECK_NEAR(dt_surface_value(&s, between), quadratic(between), 1e-12);
}

/* Five points of a line with errors: the fitted parabola satisfies the
** normal equations summed here by hand, its residuals sum to zero (the
** constant term is fitted) and its R^2 is below 1. */
static void fits_noisy_points_by_least_squares(void)
{
    const double p[5] = {0, 0.25, 0.5, 0.75, 1};
    const double y[5] = {0.1, 0.15, 0.6, 0.65, 1.1};
    dt_surface s;
    CHECK(dt_surface_fit(&s, 1, 2, p, y, 5) == 0);
    double residual_sum = 0;
    for (int k = 0; k < 5; k++) residual_sum += y[k] - dt_surface_value(&s, &p[k]);
    CHECK_NEAR(residual_sum, 0.0, 1e-12);
    CHECK(s.r_squared > 0.9 && s.r_squared < 1.0);
    /* the normal equations by hand: sums of p^k and p^k y */
    double a[3][4] = {{0}};
    for (int k = 0; k < 5; k++) {
        double phi[3] = {1, p[k], p[k] * p[k]};
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) a[i][j] += phi[i] * phi[j];
            a[i][3] += phi[i] * y[k];
        }
    }
    for (int i = 0; i < 3; i++) {
        double lhs = 0;
        for (int j = 0; j < 3; j++) lhs += a[i][j] * s.coefficient[j];
        CHECK_NEAR(lhs, a[i][3], 1e-12);
    }
}

static void refuses_points_that_do_not_determine_it(void)
{
    dt_surface s;
    const double two[2] = {0, 1}, y2[2] = {1, 2};
    CHECK(dt_surface_fit(&s, 1, 2, two, y2, 2) == -1);     /* 2 points, 3 terms */
    CHECK(dt_surface_fit(&s, 1, 1, two, y2, 2) == 0);      /* a line through them */
    CHECK_NEAR(s.coefficient[0], 1.0, 1e-15);
    CHECK_NEAR(s.coefficient[1], 1.0, 1e-15);
    /* six points of a 2-D quadratic all on the line p1 = p0 */
    double line[12], y[6];
    for (int k = 0; k < 6; k++) line[2 * k] = line[2 * k + 1] = k / 5.0, y[k] = k;
    CHECK(dt_surface_fit(&s, 2, 2, line, y, 6) == -1);
    CHECK(dt_surface_fit(&s, 2, 1, line, y, 6) == -1);     /* nor a plane */
    CHECK(dt_surface_fit(&s, 2, 0, line, y, 6) == 0);      /* but their mean */
    CHECK_NEAR(s.coefficient[0], 2.5, 1e-15);
    CHECK(dt_surface_fit(&s, 4, 2, line, y, 6) == -1);     /* more parameters than it takes */
}

DT_TESTS(DT_TEST(recovers_an_exact_quadratic_in_two_parameters), DT_TEST(fits_noisy_points_by_least_squares),
         DT_TEST(refuses_points_that_do_not_determine_it))
