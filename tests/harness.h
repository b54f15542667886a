/*
** A small test harness: each test binary lists its cases in a table and
** hands it to dt_test_main(), which runs them (or those named on the command
** line), prints "PASS name" or "FAIL name: where: why" for each, and closes
** with "N passed, N failed". scripts/test.sh adds the counts of all binaries.
**
** CHECK* record a failure and return from the test case.
*/
#ifndef DT_TEST_HARNESS_H
#define DT_TEST_HARNESS_H

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct dt_test_case {
    const char *name;
    void (*run)(void);
} dt_test_case;

extern int dt_test_failed_flag;
extern char dt_test_failure[1024];

void dt_test_fail(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
int dt_test_main(const dt_test_case *cases, int count, int argc, char **argv);
/* Print a measured figure ("  name = value") into the test's log. */
void dt_test_report(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#define DT_TESTS(...)                                                         \
    int main(int argc, char **argv)                                           \
    {                                                                         \
        static const dt_test_case cases[] = {__VA_ARGS__};                    \
        return dt_test_main(cases, (int)(sizeof cases / sizeof cases[0]),     \
                            argc, argv);                                      \
    }
#define DT_TEST(fn) {#fn, fn}

#define CHECK(cond)                                                           \
    do {                                                                      \
        if (!(cond)) {                                                        \
            dt_test_fail(__FILE__, __LINE__, "%s", #cond);                    \
            return;                                                           \
        }                                                                     \
    } while (0)

#define CHECK_MSG(cond, ...)                                                  \
    do {                                                                      \
        if (!(cond)) {                                                        \
            dt_test_fail(__FILE__, __LINE__, __VA_ARGS__);                    \
            return;                                                           \
        }                                                                     \
    } while (0)

/* |actual - expected| <= tol */
#define CHECK_NEAR(actual, expected, tol)                                     \
    do {                                                                      \
        double a_ = (actual), e_ = (expected), t_ = (tol);                    \
        if (!(fabs(a_ - e_) <= t_)) {                                         \
            dt_test_fail(__FILE__, __LINE__, "%s = %.17g, expected %.17g +- %g", \
                         #actual, a_, e_, t_);                                \
            return;                                                           \
        }                                                                     \
    } while (0)

/* |actual - expected| <= rel |expected| */
#define CHECK_REL(actual, expected, rel)                                      \
    do {                                                                      \
        double a_ = (actual), e_ = (expected), r_ = (rel);                    \
        if (!(fabs(a_ - e_) <= r_ * fabs(e_))) {                              \
            dt_test_fail(__FILE__, __LINE__,                                  \
                         "%s = %.17g, expected %.17g within %g relative (off by %.3g)", \
                         #actual, a_, e_, r_, fabs(a_ - e_) / fabs(e_));      \
            return;                                                           \
        }                                                                     \
    } while (0)

#define CHECK_STR(actual, expected)                                           \
    do {                                                                      \
        const char *a_ = (actual), *e_ = (expected);                          \
        if (strcmp(a_, e_) != 0) {                                            \
            dt_test_fail(__FILE__, __LINE__, "%s =\n  \"%s\"\nexpected\n  \"%s\"", \
                         #actual, a_, e_);                                    \
            return;                                                           \
        }                                                                     \
    } while (0)

#endif
