/*
** The one place where errors are formatted (see include/demtrace/errors.h).
*/
#include "demtrace/errors.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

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

/* The folder a path would be created in, as the user would name it. */
static void folder_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(out, size, ".");
    else if (slash == path) snprintf(out, size, "/");
    else snprintf(out, size, "%.*s", (int)(slash - path), path);
}

int dt_fail_file(dt_error *err, const char *path, const char *doing, int errnum)
{
    char folder[1024];
    folder_of(path, folder, sizeof folder);
    char reason[1200];
    struct stat st;
    switch (errnum) {
    case ENOENT:
        /* creating, ENOENT means a folder on the way is missing */
        if (stat(folder, &st) != 0) snprintf(reason, sizeof reason, "the folder %s does not exist", folder);
        else snprintf(reason, sizeof reason, "%s", strerror(errnum));
        break;
    case ENOTDIR: snprintf(reason, sizeof reason, "%s is not a folder", folder); break;
    case EACCES:
    case EPERM: snprintf(reason, sizeof reason, "the folder %s is not writable", folder); break;
    case EROFS: snprintf(reason, sizeof reason, "the folder %s is on a read-only file system", folder); break;
    case EISDIR: snprintf(reason, sizeof reason, "it is a folder"); break;
    case EEXIST: snprintf(reason, sizeof reason, "a file of that name exists"); break;
    case ENOSPC:
    case EDQUOT: snprintf(reason, sizeof reason, "the disk is full"); break;
    default: snprintf(reason, sizeof reason, "%s", strerror(errnum)); break;
    }
    return dt_fail(err, DT_ERR_IO, "%s: cannot %s: %s", path, doing, reason);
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
