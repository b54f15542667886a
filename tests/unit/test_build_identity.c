/*
** The build identity (include/demtrace/trace.h, "Where two runs' builds
** differ"): each field of a runs row is its own axis, the source revision is
** recorded in the version, and only the source axis is one across which
** the bits are promised.
*/
#include "demtrace/trace.h"
#include "demtrace/version.h"
#include "harness.h"
#include "trace/identity.h"

#include <string.h>

static dt_trace_run_info identity(char *version, char *compiler, char *type, char *flags, char *cpu)
{
    return (dt_trace_run_info){.build_version = version, .build_compiler = compiler, .build_type = type,
                               .build_flags = flags, .cpu_model = cpu};
}

static void each_field_is_its_own_axis(void)
{
    dt_trace_run_info a = identity("0.1.0+abc", "gcc 12.2.0", "release", "-O3", "AMD EPYC");
    CHECK(dt_build_differences(&a, &a) == 0);
    struct { dt_trace_run_info b; unsigned axis; const char *name; } cases[] = {
        {identity("0.1.0+abc-dirty", "gcc 12.2.0", "release", "-O3", "AMD EPYC"), DT_DIFFERS_SOURCE, "source revision"},
        {identity("0.1.0+abc", "clang 14.0.6", "release", "-O3", "AMD EPYC"), DT_DIFFERS_COMPILER, "compiler"},
        {identity("0.1.0+abc", "gcc 12.2.0", "debug", "-O3", "AMD EPYC"), DT_DIFFERS_BUILD_TYPE, "build type"},
        {identity("0.1.0+abc", "gcc 12.2.0", "release", "-O0", "AMD EPYC"), DT_DIFFERS_FLAGS, "flags"},
        {identity("0.1.0+abc", "gcc 12.2.0", "release", "-O3", "Intel Xeon"), DT_DIFFERS_CPU, "CPU"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        unsigned d = dt_build_differences(&a, &cases[k].b);
        CHECK_MSG(d == cases[k].axis, "case %zu: %#x, expected %#x", k, d, cases[k].axis);
        char names[96];
        dt_build_differences_list(d, names, sizeof names);
        CHECK_MSG(strcmp(names, cases[k].name) == 0, "case %zu: \"%s\"", k, names);
        /* the bits are promised across a source revision, and nothing else */
        CHECK(dt_bits_promised(d) == (cases[k].axis == DT_DIFFERS_SOURCE));
    }
    char names[96];
    dt_build_differences_list(DT_DIFFERS_SOURCE | DT_DIFFERS_CPU, names, sizeof names);
    CHECK_MSG(strcmp(names, "source revision, CPU") == 0, "\"%s\"", names);
    dt_build_differences_list(0, names, sizeof names);
    CHECK(strcmp(names, "nothing") == 0);
    CHECK(!dt_bits_promised(DT_DIFFERS_SOURCE | DT_DIFFERS_FLAGS));
}

/* This binary records "<version>+<revision>", the revision being git's
** (12 hex digits, "-dirty" with uncommitted changes) or "unknown". */
static void this_build_records_its_source_revision(void)
{
    dt_build_identity here;
    dt_build_identity_get(&here);
    size_t n = strlen(DEMTRACE_VERSION_STRING);
    CHECK_MSG(strncmp(here.version, DEMTRACE_VERSION_STRING, n) == 0 && here.version[n] == '+', "%s", here.version);
    const char *revision = here.version + n + 1;
    bool unknown = strcmp(revision, "unknown") == 0;
    size_t hex = strspn(revision, "0123456789abcdef");
    CHECK_MSG(unknown || (hex >= 12 && (revision[hex] == '\0' || strcmp(revision + hex, "-dirty") == 0)),
              "revision \"%s\"", revision);
    CHECK(strcmp(dt_version(), DEMTRACE_VERSION_STRING) == 0);
    dt_trace_run_info me = identity((char *)here.version, (char *)here.compiler, (char *)here.build_type,
                                    (char *)here.flags, here.cpu_model);
    CHECK(dt_build_differences_from_this(&me) == 0);
    me.build_version = "0.0.1+0123456789ab";
    CHECK(dt_build_differences_from_this(&me) == DT_DIFFERS_SOURCE);
}

DT_TESTS(DT_TEST(each_field_is_its_own_axis), DT_TEST(this_build_records_its_source_revision))
