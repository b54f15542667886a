/*
** The one place where errors are formatted (see include/demtrace/errors.h).
*/
#include "demtrace/errors.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int dt_fail(dt_error *err, dt_error_code code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return -1;
}

int dt_error_prefix(dt_error *err, const char *fmt, ...)
{
    if (!err) return -1;
    char prefix[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(prefix, sizeof prefix, fmt, ap);
    va_end(ap);
    /* prefix + old message, cut to the buffer: move the old text right */
    size_t size = sizeof err->message;
    size_t old = strnlen(err->message, size - 1);
    size_t add = strnlen(prefix, size - 1);
    if (add + old > size - 1) old = size - 1 - add;
    memmove(err->message + add, err->message, old);
    memcpy(err->message, prefix, add);
    err->message[add + old] = '\0';
    return -1;
}

const char *dt_error_code_name(dt_error_code code)
{
    static const char *const names[] = {
        [DT_OK] = "ok", [DT_ERR_INPUT] = "input", [DT_ERR_IO] = "io",
        [DT_ERR_TRACE] = "trace", [DT_ERR_NUMERIC] = "numeric",
        [DT_ERR_TIME_STEP] = "time step", [DT_ERR_MISMATCH] = "mismatch",
        [DT_ERR_INTERNAL] = "internal",
    };
    if ((unsigned)code < sizeof names / sizeof names[0]) return names[code];
    return "unknown";
}
