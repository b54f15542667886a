/*
** Files the tool writes, whole or not at all (see out_file.h).
*/
#include "engine/out_file.h"

#include <errno.h>
#include <stdbool.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The folder a path would be created in, as the user would name it. */
static void folder_of(const char *path, char *out, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash) snprintf(out, size, ".");
    else if (slash == path) snprintf(out, size, "/");
    else snprintf(out, size, "%.*s", (int)(slash - path), path);
}

/* Why creating or writing a file at `path` failed with `errnum`, said of
** the path the user gave (the file itself may have been a temporary). */
static void explain(const char *path, int errnum, char *out, size_t size)
{
    char folder[1024];
    folder_of(path, folder, sizeof folder);
    struct stat st;
    switch (errnum) {
    case ENOENT:
        /* creating, ENOENT means a folder on the way is missing */
        if (stat(folder, &st) != 0) {
            snprintf(out, size, "the folder %s does not exist", folder);
            return;
        }
        break;
    case ENOTDIR: snprintf(out, size, "%s is not a folder", folder); return;
    case EACCES:
    case EPERM: snprintf(out, size, "the folder %s is not writable", folder); return;
    case EROFS: snprintf(out, size, "the folder %s is on a read-only file system", folder); return;
    case EISDIR: snprintf(out, size, "it is a folder"); return;
    case EEXIST: snprintf(out, size, "a file of that name exists"); return;
    case ENOSPC:
    case EDQUOT: snprintf(out, size, "the disk is full"); return;
    }
    snprintf(out, size, "%s", strerror(errnum));
}

int dt_fail_write(dt_error *err, const char *path, const char *what, int errnum)
{
    char reason[1200];
    explain(path, errnum, reason, sizeof reason);
    return dt_fail(err, DT_ERR_IO, "%s: cannot write %s: %s", path, what, reason);
}

int dt_make_folder(const char *dir, dt_error *err)
{
    struct stat st;
    if (mkdir(dir, 0777) == 0) return 0;
    int why = errno;
    if (why == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) return 0;
    char reason[1200];
    explain(dir, why, reason, sizeof reason);
    return dt_fail(err, DT_ERR_IO, "%s: cannot create the folder: %s", dir, reason);
}

int dt_out_file_open(dt_out_file *o, const char *path, const char *what, dt_error *err)
{
    memset(o, 0, sizeof *o);
    o->what = what;
    if (snprintf(o->path, sizeof o->path, "%s", path) >= (int)sizeof o->path)
        return dt_fail(err, DT_ERR_IO, "%s: cannot write %s: the path is too long", path, what);
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        return 0;
    }
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return dt_fail_write(err, path, what, EISDIR);
    snprintf(o->temporary, sizeof o->temporary, "%s.partial-%ld", path, (long)getpid());
    o->f = fopen(o->temporary, "w");
    if (!o->f) {
        o->temporary[0] = '\0';
        return dt_fail_write(err, path, what, errno);
    }
    return 0;
}

int dt_out_file_commit(dt_out_file *o, dt_error *err)
{
    bool to_stdout = o->f == stdout;
    /* a stream's error flag keeps no errno of its own */
    int failed = ferror(o->f) ? EIO : 0;
    if (!failed && fflush(o->f) != 0) failed = errno;
    /* on disk before it takes the name, so a crash leaves the old file or
    ** the whole new one */
    if (!failed && !to_stdout && fsync(fileno(o->f)) != 0) failed = errno;
    if (!to_stdout && fclose(o->f) != 0 && !failed) failed = errno;
    o->f = NULL;
    if (!failed && !to_stdout && rename(o->temporary, o->path) != 0) failed = errno;
    if (failed) {
        if (o->temporary[0]) unlink(o->temporary);
        return dt_fail_write(err, o->path, o->what, failed);
    }
    return 0;
}

void dt_out_file_abandon(dt_out_file *o)
{
    if (!o->f) return;
    if (o->f != stdout) {
        fclose(o->f);
        unlink(o->temporary);
    }
    o->f = NULL;
}
