/*
** The trace database: opening, creating, validating, and the one way SQL
** is run (internal to src/trace; schema: docs/trace-schema.md).
**
** Every SQLite failure goes through dt_store_fail(), which writes
** "FILE: what was being done: sqlite message[ (system error)]", so every
** message names the file and the operation. Statements are run through one
** binding helper, dt_store_query(), whose format string names the types:
**   i int64   u uint64 (stored as the signed int64 of the same bits)
**   d double  t text (NULL: SQL NULL)  b blob (pointer, size_t size)
**
** 64-bit hashes and step numbers are stored as INTEGER, the signed
** reinterpretation of their bits: SQLite has no unsigned 64-bit type, and
** a hash above 2^63 would otherwise become a lossy REAL.
*/
#ifndef DT_TRACE_STORE_H
#define DT_TRACE_STORE_H

#include <sqlite3.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/errors.h"

typedef struct dt_store {
    sqlite3 *db;
    char path[1024];
    bool in_transaction;
} dt_store;

/* Create a new trace (schema, meta, WAL). Refuses an existing file unless
** overwrite. */
int dt_store_create(dt_store *s, const char *path, bool overwrite, dt_error *err);
/* Open an existing trace, checked: SQLite, this schema version, intact. */
int dt_store_open(dt_store *s, const char *path, bool writable, dt_error *err);
/* The same, read-only, without SQLite's integrity check: for verify, which
** runs the full check itself and reports what it finds as a verdict. */
int dt_store_open_unchecked(dt_store *s, const char *path, dt_error *err);
/* The trace's state hashes are this build's version (meta
** state_hash_version; a trace without it has version 1): else -1 with a
** message saying so, for the commands that compare hashes. */
int dt_store_check_hash_version(dt_store *s, dt_error *err);
/* PRAGMA integrity_check (full) or quick_check: 0 "ok", else -1 with
** "FILE: checking the trace's integrity: the first finding". */
int dt_store_check_integrity(dt_store *s, bool full, dt_error *err);
void dt_store_close(dt_store *s);

/* "FILE: doing: message"; the code follows the SQLite result. Returns -1. */
int dt_store_fail(const dt_store *s, int rc, const char *doing, dt_error *err);

int dt_store_exec(dt_store *s, const char *sql, const char *doing, dt_error *err);
int dt_store_prepare(dt_store *s, sqlite3_stmt **st, const char *sql, dt_error *err);
/* Reset st, bind the arguments of `types`, step once: 1 a row, 0 done, -1
** error. */
int dt_store_query(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err,
                   const char *types, ...);
int dt_store_vquery(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err,
                    const char *types, va_list ap);
/* Prepare, bind, step once and finalize: for statements run once. */
int dt_store_run(dt_store *s, const char *sql, const char *doing, dt_error *err,
                 const char *types, ...);
/* Prepare, bind, step once and finalize, reading the row's first `count`
** columns as integers into out (zeros when there is no row): 1 a row,
** 0 none, -1 error. For the one-row queries of counts and settings. */
int dt_store_row_int64s(dt_store *s, const char *sql, const char *doing, dt_error *err, int64_t *out,
                        int count, const char *types, ...);
/* The next row of a query started by dt_store_query: 1, 0 or -1. */
int dt_store_next(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err);

/* Every row of a query started by dt_store_query (`row` is what it
** returned), each decoded into the next item of a growing array; then the
** statement is finalized. decode fills one item (0, or -1 with err set).
** On success *items and *count own the array (NULL and 0 without rows); on
** failure (decode, read, out of memory) release_item, when not NULL, is
** called on each item decoded so far, the array is freed and -1 returned. */
typedef int (*dt_store_decoder)(sqlite3_stmt *st, void *item, void *context, dt_error *err);
int dt_store_collect(dt_store *s, sqlite3_stmt *st, int row, const char *doing, size_t item_size,
                     dt_store_decoder decode, void *context, void (*release_item)(void *item),
                     void **items, size_t *count, dt_error *err);

int dt_store_begin(dt_store *s, dt_error *err);
int dt_store_commit(dt_store *s, dt_error *err);
void dt_store_rollback(dt_store *s);

static inline int64_t dt_store_i64(uint64_t u)
{
    int64_t i;
    __builtin_memcpy(&i, &u, sizeof i);
    return i;
}

static inline uint64_t dt_store_u64(int64_t i)
{
    return (uint64_t)i;
}

/* Column text, or "" when NULL; and a malloc'd copy (NULL for NULL). */
const char *dt_store_text(sqlite3_stmt *st, int column);
char *dt_store_strdup(sqlite3_stmt *st, int column);

#endif
