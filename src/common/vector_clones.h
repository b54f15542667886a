/*
** DT_VECTOR_CLONES: compile a vector loop for three x86-64 instruction sets
** (the SSE2 baseline, AVX2 = x86-64-v3, AVX-512 = x86-64-v4) and run the
** one chosen once per process: the best the CPU has (what gcc's
** target_clones resolver would pick, by the same __builtin_cpu_supports
** tests), or the one DEMTRACE_VECTOR_ISA=sse2|avx2|avx512 forces. With
** -ffp-contract=off every clone performs the same IEEE operations in the
** same order, so the choice never changes a bit (tests/unit/
** test_contact_batch.c, tests/cli/test_vector_clones.py).
**
** Why not target_clones: its resolver runs while the loader relocates the
** program, before the C library is initialised, where the environment
** cannot be read; so each clone is an ordinary function with gcc's target
** attribute and a dispatcher calls the chosen one. Elsewhere (another
** compiler or architecture) the function is compiled once, as the
** architecture's baseline, and that is the only clone.
**
**     DT_VECTOR_CLONES(static, kick, (double *v, int n), (v, n))
**     {
**         ... the loop ...
**     }
**
** defines kick (static or extern, returning void) and its clones: the body
** that follows becomes an always_inline function inlined into each clone.
*/
#ifndef DT_COMMON_VECTOR_CLONES_H
#define DT_COMMON_VECTOR_CLONES_H

#include "demtrace/errors.h"

#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>

/* The clones, in increasing width. On a build with one clone only
** DT_CLONE_BASELINE exists ("sse2" on x86-64, "generic" elsewhere). */
enum { DT_CLONE_BASELINE = 0, DT_CLONE_AVX2 = 1, DT_CLONE_AVX512 = 2, DT_CLONE_KINDS = 3 };

/* The environment variable that forces a clone. */
#define DT_VECTOR_ISA_VARIABLE "DEMTRACE_VECTOR_ISA"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define DT_VECTOR_CLONE_COUNT 3
#else
#define DT_VECTOR_CLONE_COUNT 1
#endif

/* Reads DEMTRACE_VECTOR_ISA (once per process) and chooses the clone:
** 0, or -1 with the reason (DT_ERR_INPUT: a value that names no clone,
** a clone this build lacks or one this CPU cannot run). A program calls it
** before any engine work to report a bad value (demtrace's main does). On
** a build with three clones the first vector loop otherwise calls it, and
** on an error prints the reason and aborts, since running a clone the CPU
** lacks would be an illegal instruction and ignoring the variable would
** hide that the choice was not made; a build with one clone has nothing
** to choose and reads the variable only here. */
int dt_vector_clone_select(dt_error *err);

/* The clone in use ("sse2", "avx2", "avx512", "generic"), and a line for
** `demtrace --version`: which clone, why, and what the CPU can run. */
const char *dt_vector_clone_name(int clone);
void dt_vector_clone_describe(char *out, size_t size);

/* The chosen clone (DT_CLONE_*), choosing it on the first call. */
extern _Atomic int dt_vector_clone_chosen; /* -1 until chosen */
int dt_vector_clone_choose(void);
static inline int dt_vector_clone(void)
{
    int chosen = atomic_load_explicit(&dt_vector_clone_chosen, memory_order_relaxed);
    return chosen >= 0 ? chosen : dt_vector_clone_choose();
}

#if DT_VECTOR_CLONE_COUNT == 3
#define DT_VECTOR_CLONES(linkage, name, params, args)                                              \
    static inline __attribute__((always_inline)) void name##_body params;                       \
    __attribute__((target("arch=x86-64-v4"))) static void name##_avx512 params { name##_body args; } \
    __attribute__((target("arch=x86-64-v3"))) static void name##_avx2 params { name##_body args; }   \
    static void name##_sse2 params { name##_body args; }                                          \
    linkage void name params                                                                      \
    {                                                                                             \
        switch (dt_vector_clone()) {                                                              \
        case DT_CLONE_AVX512: name##_avx512 args; break;                                          \
        case DT_CLONE_AVX2: name##_avx2 args; break;                                              \
        default: name##_sse2 args; break;                                                         \
        }                                                                                         \
    }                                                                                             \
    static inline __attribute__((always_inline)) void name##_body params
#else
#define DT_VECTOR_CLONES(linkage, name, params, args) linkage void name params
#endif

#endif
