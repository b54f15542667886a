/*
** Reports of a study (an audit, a bisect) stored beside its runs, so that a
** trace carries its own conclusions. The table is created when the first
** report is stored; a trace without reports has none (docs/trace-schema.md).
*/
#include "demtrace/trace.h"
#include "trace/identity.h"
#include "trace/lock.h"
#include "trace/store.h"

int dt_trace_store_report(const char *path, const char *kind, const char *text, dt_error *err)
{
    dt_writer_lock lock;
    if (dt_writer_lock_take(&lock, path, err)) return -1;
    dt_store store = {0};
    if (dt_store_open(&store, path, true, err)) {
        dt_writer_lock_release(&lock);
        return -1;
    }
    char created[32];
    dt_utc_now(created, sizeof created);
    int rc = dt_store_exec(&store,
                           "CREATE TABLE IF NOT EXISTS reports ("
                           " id INTEGER PRIMARY KEY, kind TEXT NOT NULL, created TEXT NOT NULL,"
                           " text TEXT NOT NULL)",
                           "creating the reports table", err);
    if (rc == 0)
        rc = dt_store_run(&store, "INSERT INTO reports (kind, created, text) VALUES (?1, ?2, ?3)",
                          "storing a report", err, "ttt", kind, created, text);
    dt_store_close(&store);
    dt_writer_lock_release(&lock);
    return rc;
}
