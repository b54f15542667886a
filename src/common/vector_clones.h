/*
** DT_VECTOR_CLONES: compile a function for three x86-64 instruction sets
** (the SSE2 baseline, AVX2 and AVX-512) and pick the best the machine has
** once, at load time. For the engine's vector loops; with -ffp-contract=off
** every clone performs the same IEEE operations in the same order, so the
** choice never changes a bit (tests/unit/test_contact_batch.c). Elsewhere
** (another compiler or architecture) the function is compiled once.
*/
#ifndef DT_COMMON_VECTOR_CLONES_H
#define DT_COMMON_VECTOR_CLONES_H

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define DT_VECTOR_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define DT_VECTOR_CLONES
#endif

#endif
