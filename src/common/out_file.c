/*
** Files the tool writes, whole or not at all (see out_file.h).
*/
#include "common/out_file.h"

#include <errno.h>
#include <stdbool.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int dt_make_folder(const char *dir, dt_error *err)
{
    struct stat st;
    if (mkdir(dir, 0777) == 0) return 0;
    int why = errno;
    if (why == EEXIST && stat(dir, &st) == 0 && S_ISDIR(st.st_mode)) return 0;
    return dt_fail_file(err, dir, "create the folder", why);
}

int dt_out_file_open(dt_out_file *o, const char *path, const char *what, dt_error *err)
{
    memset(o, 0, sizeof *o);
    snprintf(o->doing, sizeof o->doing, "write %s", what);
    if (snprintf(o->path, sizeof o->path, "%s", path) >= (int)sizeof o->path)
        return dt_fail(err, DT_ERR_IO, "%s: cannot %s: the path is too long", path, o->doing);
    if (strcmp(path, "-") == 0) {
        o->f = stdout;
        return 0;
    }
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) return dt_fail_file(err, path, o->doing, EISDIR);
    snprintf(o->temporary, sizeof o->temporary, "%s.partial-%ld", path, (long)getpid());
    o->f = fopen(o->temporary, "w");
    if (!o->f) {
        o->temporary[0] = '\0';
        return dt_fail_file(err, path, o->doing, errno);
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
        return dt_fail_file(err, o->path, o->doing, failed);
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
