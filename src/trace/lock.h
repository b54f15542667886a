/*
** One writer per trace (docs/trace-schema.md, "One writer at a time"): an
** exclusive flock(2) on a side file, TRACE.lock, held for as long as a
** writer has the trace open (internal to src/trace).
**
** Why a side file and not SQLite's own locks: SQLite locks a database only
** for the length of a transaction, and a writer commits many times a
** second, so a second writer would slip in between two of them. Why not a
** flock on the database file itself: closing any descriptor of the
** database drops the process's POSIX locks on it, SQLite's among them, and
** on NFS flock is emulated with those very locks. The kernel releases a
** flock when its holder dies, so a killed writer leaves no stale lock
** (only the file, which the next writer takes over and removes).
*/
#ifndef DT_TRACE_LOCK_H
#define DT_TRACE_LOCK_H

#include "demtrace/errors.h"

typedef struct dt_writer_lock {
    int fd;              /* -1 when not held */
    char path[1100];     /* TRACE.lock */
} dt_writer_lock;

/* Take the lock of the trace at `trace_path`, or refuse at once (no
** waiting) when another process holds it:
** "trace.db: another demtrace process is writing this trace (it holds
** trace.db.lock); refusing to write it as well". */
int dt_writer_lock_take(dt_writer_lock *lock, const char *trace_path, dt_error *err);
/* Remove the side file and release; a lock not held is left alone. */
void dt_writer_lock_release(dt_writer_lock *lock);

#endif
