/* The test harness's runner (see harness.h). */
#include "harness.h"

#include <stdarg.h>

int dt_test_failed_flag;
char dt_test_failure[1024];

void dt_test_fail(const char *file, int line, const char *fmt, ...)
{
    int n = snprintf(dt_test_failure, sizeof dt_test_failure, "%s:%d: ", file, line);
    va_list ap;
    va_start(ap, fmt);
    if (n >= 0 && (size_t)n < sizeof dt_test_failure)
        vsnprintf(dt_test_failure + n, sizeof dt_test_failure - (size_t)n, fmt, ap);
    va_end(ap);
    dt_test_failed_flag = 1;
}

void dt_test_report(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("  ", stdout);
    vprintf(fmt, ap);
    fputc('\n', stdout);
    va_end(ap);
    fflush(stdout);
}

static int selected(const char *name, int argc, char **argv)
{
    if (argc <= 1) return 1;
    for (int a = 1; a < argc; a++)
        if (strcmp(argv[a], name) == 0) return 1;
    return 0;
}

int dt_test_main(const dt_test_case *cases, int count, int argc, char **argv)
{
    int passed = 0, failed = 0;
    for (int c = 0; c < count; c++) {
        if (!selected(cases[c].name, argc, argv)) continue;
        dt_test_failed_flag = 0;
        dt_test_failure[0] = '\0';
        printf("RUN  %s\n", cases[c].name);
        fflush(stdout);
        cases[c].run();
        if (dt_test_failed_flag) {
            printf("FAIL %s: %s\n", cases[c].name, dt_test_failure);
            failed++;
        } else {
            printf("PASS %s\n", cases[c].name);
            passed++;
        }
        fflush(stdout);
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
