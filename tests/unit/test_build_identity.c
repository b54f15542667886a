/*
** The build identity (include/demtrace/trace.h, "Where two runs' builds
** differ"): each field of a runs row is its own axis (build_compiler two:
** compiler and architecture; build_flags two: floating-point and
** value-neutral flags), the source revision is recorded in the version, and
** the bits are promised across every axis but the floating-point flags.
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

/* The project's floating-point flags (meson.build's fp_args). */
#define FP "-ffp-contract=off -fno-fast-math -fno-associative-math -fno-math-errno -fno-trapping-math"

static void each_field_is_its_own_axis(void)
{
    dt_trace_run_info a = identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "release", FP " -O3", "AMD EPYC");
    CHECK(dt_build_differences(&a, &a) == 0);
    struct { dt_trace_run_info b; unsigned axis; const char *name; bool promised; } cases[] = {
        {identity("0.1.0+abc-dirty", "gcc 12.2.0 for x86_64", "release", FP " -O3", "AMD EPYC"), DT_DIFFERS_SOURCE,
         "source revision", true},
        {identity("0.1.0+abc", "clang 14.0.6 for x86_64", "release", FP " -O3", "AMD EPYC"), DT_DIFFERS_COMPILER,
         "compiler", true},
        {identity("0.1.0+abc", "gcc 12.2.0 for aarch64", "release", FP " -O3", "AMD EPYC"), DT_DIFFERS_ARCH,
         "architecture", true},
        {identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "debug", FP " -O3", "AMD EPYC"), DT_DIFFERS_BUILD_TYPE,
         "build type", true},
        {identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "release", FP " -O0 -march=native -mavx2 -g -Wall", "AMD EPYC"),
         DT_DIFFERS_FLAGS, "other flags", true},
        {identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "release", FP " -O3 -ffast-math", "AMD EPYC"),
         DT_DIFFERS_FP_FLAGS, "floating-point flags", false},
        {identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "release", FP " -O3", "Intel Xeon"), DT_DIFFERS_CPU, "CPU",
         true},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        unsigned d = dt_build_differences(&a, &cases[k].b);
        CHECK_MSG(d == cases[k].axis, "case %zu: %#x, expected %#x", k, d, cases[k].axis);
        char names[128];
        dt_build_differences_list(d, names, sizeof names);
        CHECK_MSG(strcmp(names, cases[k].name) == 0, "case %zu: \"%s\"", k, names);
        /* the bits are promised across every axis but the floating-point flags */
        CHECK_MSG(dt_bits_promised(d) == cases[k].promised, "case %zu", k);
    }
    char names[128];
    dt_build_differences_list(DT_DIFFERS_SOURCE | DT_DIFFERS_CPU, names, sizeof names);
    CHECK_MSG(strcmp(names, "source revision, CPU") == 0, "\"%s\"", names);
    dt_build_differences_list(0, names, sizeof names);
    CHECK(strcmp(names, "nothing") == 0);
    CHECK(!dt_bits_promised(DT_DIFFERS_SOURCE | DT_DIFFERS_FP_FLAGS));
    CHECK(dt_bits_promised(DT_DIFFERS_SOURCE | DT_DIFFERS_COMPILER | DT_DIFFERS_ARCH | DT_DIFFERS_BUILD_TYPE |
                           DT_DIFFERS_FLAGS | DT_DIFFERS_CPU));
}

/* A trace written before the architecture was recorded says "gcc 12.2.0":
** it was made on x86-64. */
static void an_unrecorded_architecture_is_x86_64(void)
{
    dt_trace_run_info old = identity("0.1.0", "gcc 12.2.0", "release", FP, "AMD EPYC");
    dt_trace_run_info x86 = identity("0.1.0", "gcc 12.2.0 for x86_64", "release", FP, "AMD EPYC");
    dt_trace_run_info arm = identity("0.1.0", "gcc 12.2.0 for aarch64", "release", FP, "AMD EPYC");
    CHECK(dt_build_differences(&old, &x86) == 0);
    CHECK(dt_build_differences(&old, &arm) == DT_DIFFERS_ARCH);
    dt_trace_run_info clang = identity("0.1.0", "clang 14.0.6 for aarch64", "release", FP, "AMD EPYC");
    CHECK(dt_build_differences(&old, &clang) == (DT_DIFFERS_COMPILER | DT_DIFFERS_ARCH));
}

/* The flags that are promised and those that are not (docs/determinism.md,
** "What the bits hold across"). */
static void floating_point_flags_are_compared_flag_for_flag(void)
{
    struct { const char *a, *b; unsigned expected; } cases[] = {
        /* the FMA build of golden/README.md: contraction on, and the instructions for it */
        {FP, FP " -ffp-contract=fast -mfma", DT_DIFFERS_FP_FLAGS | DT_DIFFERS_FLAGS},
        {FP, FP " -ffp-contract=fast", DT_DIFFERS_FP_FLAGS},
        {FP, FP " -Ofast", DT_DIFFERS_FP_FLAGS},
        {FP, FP " -funsafe-math-optimizations", DT_DIFFERS_FP_FLAGS},
        {FP, FP " -mfpmath=387", DT_DIFFERS_FP_FLAGS},
        {FP, FP " -mrecip", DT_DIFFERS_FP_FLAGS},
        {FP, FP " -Wp,-DDT_SOMETHING", DT_DIFFERS_FP_FLAGS},  /* not a warning: a definition */
        {FP, FP " -fsanitize=float-cast-overflow", DT_DIFFERS_FP_FLAGS},  /* not known to be neutral */
        {FP, "-ffp-contract=off", DT_DIFFERS_FP_FLAGS},
        {FP " -ffp-contract=fast", FP, DT_DIFFERS_FP_FLAGS},
        /* in order: the last -ffp-contract wins */
        {FP " -ffp-contract=fast -ffp-contract=off", FP " -ffp-contract=off -ffp-contract=fast",
         DT_DIFFERS_FP_FLAGS},
        /* neutral: optimisation, instruction set, debug information, warnings */
        {FP, FP " -O2", DT_DIFFERS_FLAGS},
        {FP, FP " -march=native -mtune=native", DT_DIFFERS_FLAGS},
        {FP, FP " -mavx2 -mfma -mno-avx512f", DT_DIFFERS_FLAGS},
        {FP, FP " -g3 -Wextra", DT_DIFFERS_FLAGS},
        {FP " -march=x86-64-v3", "  " FP "   -march=x86-64-v3 ", 0},  /* spacing is not a flag */
        /* two builds both without the project's floating-point flags: there the instruction set
        ** decides whether a product is contracted, so -mfma is a floating-point difference */
        {FP " -ffp-contract=fast", FP " -ffp-contract=fast -mfma", DT_DIFFERS_FP_FLAGS | DT_DIFFERS_FLAGS},
        {FP " -ffp-contract=fast", FP " -ffp-contract=fast", 0},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        dt_trace_run_info a = identity("0.1.0", "gcc 12.2.0 for x86_64", "release", (char *)cases[k].a, "AMD EPYC");
        dt_trace_run_info b = identity("0.1.0", "gcc 12.2.0 for x86_64", "release", (char *)cases[k].b, "AMD EPYC");
        unsigned d = dt_build_differences(&a, &b), back = dt_build_differences(&b, &a);
        CHECK_MSG(d == cases[k].expected && back == d, "case %zu (\"%s\" / \"%s\"): %#x and %#x, expected %#x", k,
                  cases[k].a, cases[k].b, d, back, cases[k].expected);
    }
    dt_trace_run_info a = identity("0.1.0", "gcc 12.2.0 for x86_64", "release", FP, "AMD EPYC");
    dt_trace_run_info fma = identity("0.1.0+abc", "gcc 12.2.0 for x86_64", "release", FP " -ffp-contract=fast -mfma",
                                     "AMD EPYC");
    unsigned d = dt_build_differences(&a, &fma);
    CHECK(!dt_bits_promised(d));
    char names[128];
    dt_build_differences_list(d, names, sizeof names);
    CHECK_MSG(strcmp(names, "source revision, floating-point flags, other flags") == 0, "\"%s\"", names);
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
    /* the compiler and the architecture it compiled for */
    const char *arch = strstr(here.compiler, " for ");
    CHECK_MSG(arch && arch > here.compiler && arch[5], "compiler \"%s\"", here.compiler);
#if defined(__x86_64__)
    CHECK_MSG(arch && strcmp(arch, " for x86_64") == 0, "compiler \"%s\"", here.compiler);
#endif
}

DT_TESTS(DT_TEST(each_field_is_its_own_axis), DT_TEST(an_unrecorded_architecture_is_x86_64),
         DT_TEST(floating_point_flags_are_compared_flag_for_flag), DT_TEST(this_build_records_its_source_revision))
