/*
** What a trace records about the machine and the build a run ran on (docs/trace-schema.md,
** "runs"), and the UTC clock.
*/
#ifndef DT_TRACE_IDENTITY_H
#define DT_TRACE_IDENTITY_H

#include <stdbool.h>
#include <stddef.h>

typedef struct dt_build_identity {
    const char *version;   /* "0.1.0+<source revision>" (dt_build_config.h, dt_revision.h) */
    const char *compiler, *build_type, *flags;  /* from dt_build_config.h */
    char cpu_model[256];                                  /* /proc/cpuinfo, or "unknown" */
} dt_build_identity;

void dt_build_identity_get(dt_build_identity *out);


/* "2025-01-31T12:34:56Z" */
void dt_utc_now(char *out, size_t size);

#endif
