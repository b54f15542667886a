/*
** Which vector clone runs (vector_clones.h): chosen once per process from
** DEMTRACE_VECTOR_ISA and what the CPU can run. What the CPU can run is
** gcc's own test, __builtin_cpu_supports("x86-64-v3" / "x86-64-v4"), the
** one its target_clones resolver makes; nothing here reads CPUID itself.
*/
#include "common/vector_clones.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

_Atomic int dt_vector_clone_chosen = -1;

static pthread_once_t once = PTHREAD_ONCE_INIT;
static int choice = DT_CLONE_BASELINE;
static bool forced;
static dt_error failure; /* code DT_OK when the variable was good */

#if defined(__x86_64__)
static const char *const names[DT_CLONE_KINDS] = {"sse2", "avx2", "avx512"};
static const char *const levels[DT_CLONE_KINDS] = {"x86-64", "x86-64-v3 (AVX2, FMA, BMI2)",
                                                   "x86-64-v4 (AVX-512 F, BW, CD, DQ, VL)"};
#else
static const char *const names[DT_CLONE_KINDS] = {"generic", "avx2", "avx512"};
static const char *const levels[DT_CLONE_KINDS] = {"the baseline", "x86-64-v3", "x86-64-v4"};
#endif

const char *dt_vector_clone_name(int clone)
{
    return clone >= 0 && clone < DT_CLONE_KINDS ? names[clone] : "unknown";
}

/* Whether this CPU runs clone k's instructions. */
static bool cpu_runs(int k)
{
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
    __builtin_cpu_init();
    if (k == DT_CLONE_AVX512) return __builtin_cpu_supports("x86-64-v4");
    if (k == DT_CLONE_AVX2) return __builtin_cpu_supports("x86-64-v3");
#endif
    return k == DT_CLONE_BASELINE;
}

/* The clones this build has and this CPU runs, "sse2, avx2, avx512". */
static void runnable(char *out, size_t size)
{
    out[0] = '\0';
    for (int k = 0; k < DT_VECTOR_CLONE_COUNT; k++) {
        if (!cpu_runs(k)) continue;
        size_t used = strlen(out);
        snprintf(out + used, size - used, "%s%s", used ? ", " : "", names[k]);
    }
}

static void choose(void)
{
    for (int k = 0; k < DT_VECTOR_CLONE_COUNT; k++)
        if (cpu_runs(k)) choice = k;
    const char *value = getenv(DT_VECTOR_ISA_VARIABLE);
    if (!value || !value[0]) return;
    int wanted = -1;
    for (int k = 0; k < DT_CLONE_KINDS; k++)
        if (strcmp(value, names[k]) == 0) wanted = k;
    char can[96];
    runnable(can, sizeof can);
    if (wanted < 0) {
        dt_fail(&failure, DT_ERR_INPUT, "%s=%s: expected %s", DT_VECTOR_ISA_VARIABLE, value,
                DT_VECTOR_CLONE_COUNT == 3 ? "sse2, avx2 or avx512" : names[0]);
    } else if (wanted >= DT_VECTOR_CLONE_COUNT) {
        dt_fail(&failure, DT_ERR_INPUT, "%s=%s: this build has only the %s clone (the clones are built by "
                "gcc for x86-64)", DT_VECTOR_ISA_VARIABLE, value, names[0]);
    } else if (!cpu_runs(wanted)) {
        dt_fail(&failure, DT_ERR_INPUT, "%s=%s: this CPU cannot run the %s clone, which needs %s; it "
                "runs %s", DT_VECTOR_ISA_VARIABLE, value, value, levels[wanted], can);
    } else {
        choice = wanted;
        forced = true;
    }
}

int dt_vector_clone_select(dt_error *err)
{
    pthread_once(&once, choose);
    if (failure.code != DT_OK) {
        if (err) *err = failure;
        return -1;
    }
    atomic_store_explicit(&dt_vector_clone_chosen, choice, memory_order_relaxed);
    return 0;
}

int dt_vector_clone_choose(void)
{
    dt_error err;
    if (dt_vector_clone_select(&err)) {
        fprintf(stderr, "%s\n", err.message);
        abort();
    }
    return choice;
}

void dt_vector_clone_describe(char *out, size_t size)
{
    dt_error err;
    if (dt_vector_clone_select(&err)) {
        snprintf(out, size, "none: %s", err.message);
        return;
    }
    char can[96];
    runnable(can, sizeof can);
    if (DT_VECTOR_CLONE_COUNT == 1)
        snprintf(out, size, "%s (the only clone of this build)", names[choice]);
    else if (forced)
        snprintf(out, size, "%s (forced by %s; this CPU runs %s)", names[choice], DT_VECTOR_ISA_VARIABLE, can);
    else
        snprintf(out, size, "%s (the widest this CPU runs, of %s; %s=sse2|avx2|avx512 forces one)",
                 names[choice], can, DT_VECTOR_ISA_VARIABLE);
}
