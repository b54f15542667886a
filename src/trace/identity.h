/*
** What a trace records about the machine and the build a run ran on (docs/trace-schema.md,
** "runs"), and the UTC clock.
*/
#ifndef DT_TRACE_IDENTITY_H
#define DT_TRACE_IDENTITY_H

#include <stdbool.h>
#include <stddef.h>

typedef struct dt_build_identity {
    const char *version, *compiler, *build_type, *flags;  /* from dt_build_config.h */
    char cpu_model[256];                                  /* /proc/cpuinfo, or "unknown" */
} dt_build_identity;

void dt_build_identity_get(dt_build_identity *out);

/* True when a run recorded with these strings was built like this binary. */
bool dt_build_identity_same(const char *version, const char *compiler, const char *build_type,
                            const char *flags);

/* "2025-01-31T12:34:56Z" */
void dt_utc_now(char *out, size_t size);

#endif
