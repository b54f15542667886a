/*
** The fuzzing harnesses' one entry point (libFuzzer's). Each fuzz_*.c
** defines it for one reader; libFuzzer drives it when built with -Dfuzz=true
** (clang), and corpus_driver.c drives it over the committed corpus in the
** ordinary test suite, so that an input that once crashed a reader keeps
** being read by every build, the ASan one included (docs/fuzzing.md).
**
** An entry point returns 0 whatever the reader answered: refusing bad input
** with a message is the reader's job; only a crash, a leak, undefined
** behaviour or a broken promise (checked with fuzz_require) is a finding.
*/
#ifndef DT_TESTS_FUZZ_H
#define DT_TESTS_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* A promise of the reader that the input broke: report it and abort, which
** both libFuzzer and the corpus driver record as a crash. */
#define fuzz_require(cond, ...)                                               \
    do {                                                                      \
        if (!(cond)) {                                                        \
            fprintf(stderr, "%s:%d: %s: ", __FILE__, __LINE__, #cond);        \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
            abort();                                                          \
        }                                                                     \
    } while (0)

#endif
