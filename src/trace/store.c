/*
** The trace database (see store.h): the schema, creating and opening with
** every check a reader needs before it trusts a file, and the helpers all
** SQL goes through.
**
** Invariants:
**   - A file is only read as a trace after its schema version (PRAGMA
**     user_version and meta.schema_version, which must agree) is this
**     demtrace's and PRAGMA quick_check says "ok"; nothing is written to a
**     file before those checks pass, so refusing a file never changes it.
**   - Traces are in WAL mode with synchronous=NORMAL: a killed writer loses
**     at most its open transaction, never what was committed.
*/
#include "trace/store.h"
#include "trace/canonical.h"

#include "demtrace/trace.h"
#include "dt_build_config.h"
#include "trace/identity.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* Schema version 1 (docs/trace-schema.md documents every column). */
static const char schema_sql[] =
    "CREATE TABLE meta ("
    " key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "CREATE TABLE runs ("
    " id INTEGER PRIMARY KEY, scene_name TEXT NOT NULL, case_name TEXT NOT NULL,"
    " scene_source TEXT NOT NULL, scene_text TEXT, seed INTEGER NOT NULL,"
    " integrator TEXT NOT NULL, convention TEXT NOT NULL, threads INTEGER NOT NULL,"
    " mode TEXT NOT NULL CHECK (mode IN ('det', 'nondet')),"
    " time_step REAL NOT NULL, duration REAL NOT NULL,"
    " particle_count INTEGER NOT NULL, wall_count INTEGER NOT NULL,"
    " hash_stride INTEGER NOT NULL, snapshot_every INTEGER NOT NULL,"
    " build_version TEXT NOT NULL, build_compiler TEXT NOT NULL, build_type TEXT NOT NULL,"
    " build_flags TEXT NOT NULL, cpu_model TEXT NOT NULL, command_line TEXT NOT NULL,"
    " started_utc TEXT NOT NULL, ended_utc TEXT, status TEXT NOT NULL,"
    " resumed INTEGER NOT NULL DEFAULT 0);"
    "CREATE TABLE steps ("
    " run INTEGER NOT NULL REFERENCES runs(id), step INTEGER NOT NULL, time REAL NOT NULL,"
    " state_hash INTEGER NOT NULL, positions_hash INTEGER NOT NULL,"
    " velocities_hash INTEGER NOT NULL, rotations_hash INTEGER NOT NULL,"
    " walls_hash INTEGER NOT NULL, contacts_hash INTEGER NOT NULL,"
    " PRIMARY KEY (run, step)) WITHOUT ROWID;"
    "CREATE TABLE snapshots ("
    " run INTEGER NOT NULL REFERENCES runs(id), step INTEGER NOT NULL, time REAL NOT NULL,"
    " format INTEGER NOT NULL, raw_size INTEGER NOT NULL, data BLOB NOT NULL,"
    " PRIMARY KEY (run, step));"
    "CREATE TABLE kpi_series ("
    " run INTEGER NOT NULL REFERENCES runs(id), step INTEGER NOT NULL, time REAL NOT NULL,"
    " name TEXT NOT NULL, value REAL,"
    " PRIMARY KEY (run, name, step)) WITHOUT ROWID;"
    "CREATE TABLE kpi_final ("
    " run INTEGER NOT NULL REFERENCES runs(id), name TEXT NOT NULL, value REAL,"
    " details TEXT, PRIMARY KEY (run, name));"
    "CREATE TABLE events ("
    " id INTEGER PRIMARY KEY, run INTEGER NOT NULL REFERENCES runs(id),"
    " step INTEGER NOT NULL, time REAL NOT NULL, kind TEXT NOT NULL, message TEXT NOT NULL);"
    "CREATE INDEX events_by_step ON events (run, step);"
    "CREATE TABLE stats ("
    " run INTEGER NOT NULL REFERENCES runs(id), name TEXT NOT NULL, value NUMERIC,"
    " PRIMARY KEY (run, name));";

static dt_error_code code_of(int rc)
{
    switch (rc & 0xff) {
    case SQLITE_FULL: case SQLITE_IOERR: case SQLITE_READONLY: case SQLITE_CANTOPEN:
    case SQLITE_PERM: case SQLITE_BUSY: case SQLITE_LOCKED:
        return DT_ERR_IO;
    case SQLITE_NOMEM:
        return DT_ERR_INTERNAL;
    default:
        return DT_ERR_TRACE;
    }
}

int dt_store_fail(const dt_store *s, int rc, const char *doing, dt_error *err)
{
    const char *message = s->db ? sqlite3_errmsg(s->db) : sqlite3_errstr(rc);
    int system = s->db ? sqlite3_system_errno(s->db) : 0;
    bool os = (rc & 0xff) == SQLITE_IOERR || (rc & 0xff) == SQLITE_FULL ||
              (rc & 0xff) == SQLITE_CANTOPEN;
    if (os && system)
        return dt_fail(err, code_of(rc), "%s: %s: %s (%s)", s->path, doing, message, strerror(system));
    return dt_fail(err, code_of(rc), "%s: %s: %s", s->path, doing, message);
}

int dt_store_exec(dt_store *s, const char *sql, const char *doing, dt_error *err)
{
    int rc = sqlite3_exec(s->db, sql, NULL, NULL, NULL);
    return rc == SQLITE_OK ? 0 : dt_store_fail(s, rc, doing, err);
}

int dt_store_prepare(dt_store *s, sqlite3_stmt **st, const char *sql, dt_error *err)
{
    int rc = sqlite3_prepare_v2(s->db, sql, -1, st, NULL);
    return rc == SQLITE_OK ? 0 : dt_store_fail(s, rc, "preparing a statement", err);
}

int dt_store_next(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err)
{
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) return 1;
    if (rc == SQLITE_DONE) return 0;
    /* the statement's error is the connection's last one */
    return dt_store_fail(s, rc, doing, err);
}

int dt_store_collect(dt_store *s, sqlite3_stmt *st, int row, const char *doing, size_t item_size,
                     dt_store_decoder decode, void *context, void (*release_item)(void *item),
                     void **items, size_t *count, dt_error *err)
{
    unsigned char *list = NULL;
    size_t n = 0, capacity = 0;
    for (; row > 0; row = dt_store_next(s, st, doing, err)) {
        if (n == capacity) {
            capacity = capacity ? 2 * capacity : 64;
            unsigned char *grown = realloc(list, item_size * capacity);
            if (!grown) { row = dt_fail(err, DT_ERR_INTERNAL, "out of memory"); break; }
            list = grown;
        }
        if (decode(st, list + n * item_size, context, err)) { row = -1; break; }
        n++;
    }
    sqlite3_finalize(st);
    if (row < 0) {
        if (release_item)
            for (size_t k = 0; k < n; k++) release_item(list + k * item_size);
        free(list);
        return -1;
    }
    *items = list;
    *count = n;
    return 0;
}

int dt_store_vquery(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err,
                    const char *types, va_list ap)
{
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
    int rc = SQLITE_OK;
    for (int k = 0; types[k] && rc == SQLITE_OK; k++) {
        int at = k + 1;
        switch (types[k]) {
        case 'i': rc = sqlite3_bind_int64(st, at, va_arg(ap, int64_t)); break;
        case 'u': rc = sqlite3_bind_int64(st, at, dt_store_i64(va_arg(ap, uint64_t))); break;
        case 'd': rc = sqlite3_bind_double(st, at, va_arg(ap, double)); break;
        case 't': {
            const char *text = va_arg(ap, const char *);
            rc = text ? sqlite3_bind_text(st, at, text, -1, SQLITE_TRANSIENT) : sqlite3_bind_null(st, at);
            break;
        }
        case 'b': {
            const void *data = va_arg(ap, const void *);
            size_t size = va_arg(ap, size_t);
            rc = sqlite3_bind_blob64(st, at, data, size, SQLITE_STATIC);
            break;
        }
        default: rc = SQLITE_MISUSE; break;
        }
    }
    if (rc != SQLITE_OK) return dt_store_fail(s, rc, doing, err);
    return dt_store_next(s, st, doing, err);
}

int dt_store_query(dt_store *s, sqlite3_stmt *st, const char *doing, dt_error *err,
                   const char *types, ...)
{
    va_list ap;
    va_start(ap, types);
    int row = dt_store_vquery(s, st, doing, err, types, ap);
    va_end(ap);
    return row;
}

int dt_store_run(dt_store *s, const char *sql, const char *doing, dt_error *err,
                 const char *types, ...)
{
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, sql, err)) return -1;
    va_list ap;
    va_start(ap, types);
    int row = dt_store_vquery(s, st, doing, err, types, ap);
    va_end(ap);
    sqlite3_finalize(st);
    return row < 0 ? -1 : 0;
}

int dt_store_row_int64s(dt_store *s, const char *sql, const char *doing, dt_error *err, int64_t *out,
                        int count, const char *types, ...)
{
    for (int c = 0; c < count; c++) out[c] = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, sql, err)) return -1;
    va_list ap;
    va_start(ap, types);
    int row = dt_store_vquery(s, st, doing, err, types, ap);
    va_end(ap);
    for (int c = 0; row > 0 && c < count; c++) out[c] = sqlite3_column_int64(st, c);
    sqlite3_finalize(st);
    return row;
}

int dt_store_begin(dt_store *s, dt_error *err)
{
    if (s->in_transaction) return 0;
    if (dt_store_exec(s, "BEGIN IMMEDIATE", "starting a transaction", err)) return -1;
    s->in_transaction = true;
    return 0;
}

int dt_store_commit(dt_store *s, dt_error *err)
{
    if (!s->in_transaction) return 0;
    int rc = sqlite3_exec(s->db, "COMMIT", NULL, NULL, NULL);
    if (rc != SQLITE_OK) {
        dt_store_fail(s, rc, "committing", err);
        dt_store_rollback(s);
        return -1;
    }
    s->in_transaction = false;
    return 0;
}

void dt_store_rollback(dt_store *s)
{
    if (s->db && sqlite3_get_autocommit(s->db) == 0) sqlite3_exec(s->db, "ROLLBACK", NULL, NULL, NULL);
    s->in_transaction = false;
}

const char *dt_store_text(sqlite3_stmt *st, int column)
{
    const unsigned char *text = sqlite3_column_text(st, column);
    return text ? (const char *)text : "";
}

char *dt_store_strdup(sqlite3_stmt *st, int column)
{
    const unsigned char *text = sqlite3_column_text(st, column);
    return text ? strdup((const char *)text) : NULL;
}

static int connect(dt_store *s, const char *path, int flags, dt_error *err)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    int rc = sqlite3_open_v2(path, &s->db, flags | SQLITE_OPEN_EXRESCODE, NULL);
    if (rc != SQLITE_OK) {
        dt_store_fail(s, rc, "opening the trace", err);
        dt_store_close(s);
        return -1;
    }
    sqlite3_busy_timeout(s->db, 5000);
    return 0;
}

/* One integer from a one-row pragma or query. */
static int query_int(dt_store *s, const char *sql, const char *doing, int64_t *out, dt_error *err)
{
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(s->db, sql, -1, &st, NULL);
    if (rc != SQLITE_OK) return dt_store_fail(s, rc, doing, err);
    int row = dt_store_next(s, st, doing, err);
    if (row > 0) *out = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    if (row == 0) *out = 0;
    return row < 0 ? -1 : 0;
}

/* This demtrace's version without the patch number ("0.1"), for messages. */
static void version_major_minor(char *out, size_t size)
{
    snprintf(out, size, "%s", DT_VERSION);
    char *dot = strchr(out, '.');
    if (dot && (dot = strchr(dot + 1, '.'))) *dot = '\0';
}

static int check_schema(dt_store *s, dt_error *err)
{
    char version[32];
    version_major_minor(version, sizeof version);
    int64_t user_version, has_meta;
    if (query_int(s, "PRAGMA user_version", "opening the trace", &user_version, err)) return -1;
    if (query_int(s, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'meta'",
                  "opening the trace", &has_meta, err))
        return -1;
    if (user_version == 0 && !has_meta)
        return dt_fail(err, DT_ERR_TRACE, "%s: not a demtrace trace (an SQLite database without "
                       "a schema version); expected a trace written by demtrace %s", s->path, version);
    if (user_version != DT_TRACE_SCHEMA_VERSION)
        return dt_fail(err, DT_ERR_TRACE, "%s: schema version %lld, this demtrace reads version %d; "
                       "expected a trace written by demtrace %s", s->path, (long long)user_version,
                       DT_TRACE_SCHEMA_VERSION, version);
    int64_t meta_version = -1;
    if (has_meta &&
        query_int(s, "SELECT CAST(value AS INTEGER) FROM meta WHERE key = 'schema_version'",
                  "reading the schema version", &meta_version, err))
        return -1;
    if (meta_version != user_version)
        return dt_fail(err, DT_ERR_TRACE, "%s: the schema version in meta (%lld) disagrees with "
                       "PRAGMA user_version (%lld); the trace is damaged", s->path,
                       (long long)meta_version, (long long)user_version);
    return 0;
}

int dt_store_check_hash_version(dt_store *s, dt_error *err)
{
    int64_t has = 0, version = 1;
    if (query_int(s, "SELECT count(*) FROM meta WHERE key = 'state_hash_version'", "reading the hash version",
                  &has, err))
        return -1;
    if (has && query_int(s, "SELECT CAST(value AS INTEGER) FROM meta WHERE key = 'state_hash_version'",
                         "reading the hash version", &version, err))
        return -1;
    if (version != DT_CANONICAL_VERSION)
        return dt_fail(err, DT_ERR_TRACE, "%s: its state hashes are version %lld%s, this demtrace computes "
                       "version %u (docs/trace-schema.md, \"steps\"), so it cannot check them; its snapshots "
                       "still restore (export, info); re-run the scene for a trace this build can check",
                       s->path, (long long)version, has ? "" : " (a trace written before 2026-12-18)",
                       DT_CANONICAL_VERSION);
    return 0;
}

int dt_store_check_integrity(dt_store *s, bool full, dt_error *err)
{
    const char *doing = "checking the trace's integrity";
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(s->db, full ? "PRAGMA integrity_check(1)" : "PRAGMA quick_check(1)", -1,
                                &st, NULL);
    if (rc != SQLITE_OK) return dt_store_fail(s, rc, doing, err);
    int row = dt_store_next(s, st, doing, err);
    int status = row < 0 ? -1 : 0;
    if (row > 0 && strcmp(dt_store_text(st, 0), "ok") != 0) {
        /* "*** in database main ***\nPage 12: ..." on one line */
        char finding[512];
        const char *text = dt_store_text(st, 0);
        const char *banner = "*** in database main ***\n";
        if (strncmp(text, banner, strlen(banner)) == 0) text += strlen(banner);
        snprintf(finding, sizeof finding, "%s", text);
        for (char *c = finding; *c; c++)
            if (*c == '\n') *c = ' ';
        status = dt_fail(err, DT_ERR_TRACE, "%s: %s: %s", s->path, doing, finding);
    }
    sqlite3_finalize(st);
    return status;
}

static int set_write_pragmas(dt_store *s, dt_error *err)
{
    sqlite3_stmt *st;
    int rc = sqlite3_prepare_v2(s->db, "PRAGMA journal_mode=WAL", -1, &st, NULL);
    if (rc != SQLITE_OK) return dt_store_fail(s, rc, "switching to WAL mode", err);
    int row = dt_store_next(s, st, "switching to WAL mode", err);
    bool wal = row > 0 && strcmp(dt_store_text(st, 0), "wal") == 0;
    sqlite3_finalize(st);
    if (row < 0) return -1;
    if (!wal)
        return dt_fail(err, DT_ERR_IO, "%s: switching to WAL mode: refused by SQLite (journal "
                       "mode stays as it was); expected a file system with shared memory", s->path);
    return dt_store_exec(s, "PRAGMA synchronous=NORMAL", "setting synchronous=NORMAL", err);
}

static int open_checked(dt_store *s, const char *path, bool writable, bool integrity, dt_error *err)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        memset(s, 0, sizeof *s);
        return dt_fail(err, DT_ERR_IO, "%s: cannot open the trace: %s", path, strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        memset(s, 0, sizeof *s);
        return dt_fail(err, DT_ERR_IO, "%s: cannot open the trace: not a regular file", path);
    }
    int flags = writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY;
    if (connect(s, path, flags, err)) return -1;
    if (check_schema(s, err) == 0) {
        if ((integrity && dt_store_check_integrity(s, false, err)) ||
            (writable && set_write_pragmas(s, err))) {
            dt_store_close(s);
            return -1;
        }
        return 0;
    }
    /* A trace whose writer was killed can leave a hot rollback journal
    ** (killed before the switch to WAL) or a write-ahead log that needs
    ** recovery, and a read-only connection can run neither; when the file
    ** may be written, one read-write connection runs it (it restores the
    ** last committed state and changes no committed row) and the reader
    ** starts again. */
    int code = sqlite3_extended_errcode(s->db);
    dt_store_close(s);
    bool needs_writer = code == SQLITE_READONLY_ROLLBACK || code == SQLITE_READONLY_RECOVERY ||
                        code == SQLITE_READONLY_CANTINIT;
    if (writable || !needs_writer || access(path, W_OK) != 0) return -1;
    dt_store recovery;
    if (dt_store_open(&recovery, path, true, err)) return -1;
    dt_store_close(&recovery);
    return open_checked(s, path, false, integrity, err);
}

int dt_store_open(dt_store *s, const char *path, bool writable, dt_error *err)
{
    return open_checked(s, path, writable, true, err);
}

int dt_store_open_unchecked(dt_store *s, const char *path, dt_error *err)
{
    return open_checked(s, path, false, false, err);
}

static int remove_file(const char *path, const char *suffix, dt_error *err)
{
    char name[2048];
    snprintf(name, sizeof name, "%s%s", path, suffix);
    if (unlink(name) != 0 && errno != ENOENT)
        return dt_fail(err, DT_ERR_IO, "%s: cannot replace it: %s", name, strerror(errno));
    return 0;
}

/* The schema is written into a temporary file beside `path` (in rollback-
** journal mode, so that the committed file is complete by itself) and
** renamed over `path`: a writer killed while creating leaves no half-made
** trace, and an old trace being replaced stays intact until the new one
** exists. */
int dt_store_create(dt_store *s, const char *path, bool overwrite, dt_error *err)
{
    memset(s, 0, sizeof *s);
    if (access(path, F_OK) == 0 && !overwrite)
        return dt_fail(err, DT_ERR_IO, "%s: already exists; refusing to overwrite it without "
                       "--force", path);
    char temporary[sizeof s->path];
    int length = snprintf(temporary, sizeof temporary, "%s.creating-%ld", path, (long)getpid());
    if (length < 0 || (size_t)length >= sizeof temporary)
        return dt_fail(err, DT_ERR_IO, "%s: the path is too long for a trace", path);
    if (remove_file(temporary, "", err) || remove_file(temporary, "-journal", err)) return -1;
    /* made here rather than by SQLite, whose failure would name the
    ** temporary and not say why; an empty file is an empty database */
    int fd = open(temporary, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) return dt_fail_file(err, path, "write the trace", errno);
    close(fd);
    if (connect(s, temporary, SQLITE_OPEN_READWRITE, err)) {
        unlink(temporary);
        return -1;
    }
    snprintf(s->path, sizeof s->path, "%s", path);  /* messages name the trace */
    char meta[512];
    snprintf(meta, sizeof meta,
             "INSERT INTO meta VALUES ('schema_version', '%d'), ('created_by', 'demtrace %s'),"
             " ('state_hash_version', '%u');"
             "PRAGMA user_version = %d;", DT_TRACE_SCHEMA_VERSION, DT_VERSION, DT_CANONICAL_VERSION,
             DT_TRACE_SCHEMA_VERSION);
    int rc = dt_store_begin(s, err);
    if (rc == 0) rc = dt_store_exec(s, schema_sql, "creating the schema", err);
    if (rc == 0) rc = dt_store_exec(s, meta, "writing the schema version", err);
    if (rc == 0) rc = dt_store_commit(s, err);
    dt_store_close(s);
    /* an old trace's WAL must not meet the new file */
    if (rc == 0 && overwrite) rc = remove_file(path, "-wal", err) || remove_file(path, "-shm", err);
    if (rc == 0 && rename(temporary, path) != 0) rc = dt_fail_file(err, path, "write the trace", errno);
    if (rc) {
        unlink(temporary);
        remove_file(temporary, "-journal", NULL);
        return -1;
    }
    if (connect(s, path, SQLITE_OPEN_READWRITE, err)) return -1;
    if (set_write_pragmas(s, err)) {
        dt_store_close(s);
        return -1;
    }
    return 0;
}

void dt_store_close(dt_store *s)
{
    if (!s->db) return;
    dt_store_rollback(s);
    sqlite3_close_v2(s->db);
    s->db = NULL;
}
