/*
** The writer's lock of a trace (see lock.h).
*/
#include "trace/lock.h"

#include <errno.h>
#include <fcntl.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

/* Does the descriptor still lock the file named `path`? A releasing
** writer removes the file before it lets go, so a process that opened the
** file just before the removal gets a lock on a file no one else can find
** any more, while the next one creates a new file: the lock counts only
** when the name still leads to the locked file. */
static bool still_named(int fd, const char *path)
{
    struct stat held, named;
    return fstat(fd, &held) == 0 && stat(path, &named) == 0 && held.st_dev == named.st_dev &&
           held.st_ino == named.st_ino;
}

int dt_writer_lock_take(dt_writer_lock *lock, const char *trace_path, dt_error *err)
{
    lock->fd = -1;
    int length = snprintf(lock->path, sizeof lock->path, "%s.lock", trace_path);
    if (length < 0 || (size_t)length >= sizeof lock->path)
        return dt_fail(err, DT_ERR_IO, "%s: the path is too long for a trace", trace_path);
    for (;;) {
        int fd = open(lock->path, O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        /* the lock is the first file made beside the trace: its failure is
        ** the trace's folder's, said of the trace */
        if (fd < 0) return dt_fail_file(err, trace_path, "write the trace", errno);
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            int why = errno;
            close(fd);
            if (why == EWOULDBLOCK)
                return dt_fail(err, DT_ERR_IO, "%s: another demtrace process is writing this trace (it "
                               "holds %s); refusing to write it as well", trace_path, lock->path);
            return dt_fail(err, DT_ERR_IO, "%s: cannot lock %s: %s", trace_path, lock->path,
                           strerror(why));
        }
        if (still_named(fd, lock->path)) {
            lock->fd = fd;
            return 0;
        }
        close(fd);
    }
}

void dt_writer_lock_release(dt_writer_lock *lock)
{
    if (lock->fd < 0) return;
    unlink(lock->path);
    close(lock->fd);
    lock->fd = -1;
}
