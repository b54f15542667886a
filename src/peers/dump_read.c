/*
** Reading LAMMPS/LIGGGHTS text dumps (include/demtrace/dump.h). A line
** cursor walks the text; every refusal names the file and line.
*/
#include "demtrace/dump.h"
#include "scene/text.h"

#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct cursor {
    const char *text, *end, *name;
    int line;          /* number of the line in `cur` */
    const char *cur;   /* start of the current line */
    size_t len;        /* its length without the line end */
} cursor;

/* Advance to the next line; false at the end of the text. */
static bool next_line(cursor *c)
{
    const char *p = c->cur ? c->cur + c->len : c->text;
    if (c->cur) {
        if (p < c->end && *p == '\r') p++;
        if (p >= c->end) return false;
        p++;  /* the '\n' */
    }
    if (p >= c->end) return false;
    const char *q = memchr(p, '\n', (size_t)(c->end - p));
    if (!q) q = c->end;
    c->cur = p;
    c->len = (size_t)(q - p);
    if (c->len && p[c->len - 1] == '\r') c->len--;
    c->line++;
    return true;
}

static int expected_got(const cursor *c, dt_error *err, const char *expected)
{
    char got[80];
    dt_quote(c->cur, c->len, got, sizeof got);
    return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected %s, got %s", c->name, c->line, expected, got);
}

static int need_line(cursor *c, dt_error *err, const char *expected)
{
    if (next_line(c)) return 0;
    return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected %s, got the end of the file", c->name, c->line + 1,
                   expected);
}

static bool starts_with(const cursor *c, const char *prefix)
{
    size_t n = strlen(prefix);
    return c->len >= n && memcmp(c->cur, prefix, n) == 0;
}

/* The line's whitespace-separated fields as numbers; returns the count
** (up to `capacity`, then capacity + 1), or -1 on a field that is not a
** finite number (its index in *bad). */
static int numbers(const cursor *c, double *out, int capacity, int *bad)
{
    char buf[4096];
    if (c->len >= sizeof buf) return -2;
    memcpy(buf, c->cur, c->len);
    buf[c->len] = '\0';
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        char *stop;
        errno = 0;
        double x = strtod(tok, &stop);
        if (*stop != '\0' || !isfinite(x)) {
            *bad = n;
            return -1;
        }
        if (n < capacity) out[n] = x;
        n++;
        if (n > capacity) return n;
    }
    return n;
}

static int whole_number(cursor *c, dt_error *err, const char *what, long long lo, long long *out)
{
    char buf[32];
    if (c->len == 0 || c->len >= sizeof buf) return expected_got(c, err, what);
    memcpy(buf, c->cur, c->len);
    buf[c->len] = '\0';
    char *stop;
    errno = 0;
    long long v = strtoll(buf, &stop, 10);
    while (*stop == ' ' || *stop == '\t') stop++;
    if (*stop != '\0' || errno != 0 || v < lo) return expected_got(c, err, what);
    *out = v;
    return 0;
}

/* "ITEM: ATOMS id type x ..." into the dump's columns (first snapshot) or
** checked against them (later ones). */
static int read_columns(cursor *c, dt_dump *d, dt_error *err, int *first_line)
{
    const char *what = "\"ITEM: ATOMS\" and column names";
    if (!starts_with(c, "ITEM: ATOMS ")) return expected_got(c, err, what);
    char buf[4096];
    if (c->len >= sizeof buf) return expected_got(c, err, what);
    memcpy(buf, c->cur + 12, c->len - 12);
    buf[c->len - 12] = '\0';
    char names[DT_DUMP_MAX_COLUMNS][DT_DUMP_NAME_MAX];
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
        if (n == DT_DUMP_MAX_COLUMNS || strlen(tok) >= DT_DUMP_NAME_MAX)
            return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected at most %d columns of at most %d characters",
                           c->name, c->line, DT_DUMP_MAX_COLUMNS, DT_DUMP_NAME_MAX - 1);
        strcpy(names[n++], tok);
    }
    if (n == 0 || strcmp(names[0], "id") != 0)
        return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected the first column to be \"id\"", c->name, c->line);
    if (d->frame_count == 0) {
        d->column_count = n;
        memcpy(d->columns, names, sizeof names);
        *first_line = c->line;
        return 0;
    }
    bool same = n == d->column_count;
    for (int k = 0; same && k < n; k++) same = strcmp(names[k], d->columns[k]) == 0;
    if (!same)
        return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected the same columns as the first snapshot (line %d)",
                       c->name, c->line, *first_line);
    return 0;
}

/* Rows start with their id. */
static int compare_rows(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int read_frame(cursor *c, dt_dump *d, dt_error *err, int *columns_line)
{
    long long step, count;
    if (!starts_with(c, "ITEM: TIMESTEP") || c->len != 14) return expected_got(c, err, "\"ITEM: TIMESTEP\"");
    if (need_line(c, err, "the step number") < 0 ||
        whole_number(c, err, "the step number (a whole number >= 0)", 0, &step) < 0)
        return -1;
    if (need_line(c, err, "\"ITEM: NUMBER OF ATOMS\"") < 0) return -1;
    if (!starts_with(c, "ITEM: NUMBER OF ATOMS")) return expected_got(c, err, "\"ITEM: NUMBER OF ATOMS\"");
    if (need_line(c, err, "the number of atoms") < 0 ||
        whole_number(c, err, "the number of atoms (a whole number from 0 to 100000000)", 0, &count) < 0)
        return -1;
    if (count > 100000000) return expected_got(c, err, "the number of atoms (a whole number from 0 to 100000000)");
    if (need_line(c, err, "\"ITEM: BOX BOUNDS\"") < 0) return -1;
    if (!starts_with(c, "ITEM: BOX BOUNDS")) return expected_got(c, err, "\"ITEM: BOX BOUNDS\"");
    for (int axis = 0; axis < 3; axis++) {
        double b[4];
        int bad;
        if (need_line(c, err, "a box bound: lo hi") < 0) return -1;
        int n = numbers(c, b, 3, &bad);
        if (n != 2 && n != 3) return expected_got(c, err, "a box bound: 2 numbers lo hi (3 with a tilt)");
    }
    if (need_line(c, err, "\"ITEM: ATOMS\" and column names") < 0 || read_columns(c, d, err, columns_line) < 0)
        return -1;
    int cols = d->column_count;
    double *values = malloc(sizeof(double) * (size_t)(count ? count : 1) * (size_t)cols);
    if (!values) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    dt_dump_frame *grown = realloc(d->frames, sizeof *grown * (size_t)(d->frame_count + 1));
    if (!grown) {
        free(values);
        return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    d->frames = grown;
    d->frames[d->frame_count++] = (dt_dump_frame){.step = step, .atom_count = (int)count, .values = values};
    for (long long a = 0; a < count; a++) {
        if (!next_line(c))
            return dt_fail(err, DT_ERR_INPUT, "%s:%d: expected %lld atoms in step %lld, got the end of the file "
                           "after %lld", c->name, c->line + 1, count, step, a);
        int bad = 0;
        int n = numbers(c, values + a * cols, cols, &bad);
        if (n == -1) {
            char what[96];
            snprintf(what, sizeof what, "a finite number in column %d (%s)", bad + 1,
                     bad < cols ? d->columns[bad] : "extra");
            return expected_got(c, err, what);
        }
        if (n != cols) {
            char what[96];
            snprintf(what, sizeof what, "%d numbers (%s %s ...)", cols, d->columns[0],
                     cols > 1 ? d->columns[1] : "");
            return expected_got(c, err, what);
        }
        double id = values[a * cols];
        if (id != floor(id) || id < 1) return expected_got(c, err, "an atom id (a whole number >= 1) first");
    }
    qsort(values, (size_t)count, sizeof(double) * (size_t)cols, compare_rows);
    for (long long a = 1; a < count; a++)
        if (values[a * cols] == values[(a - 1) * cols])
            return dt_fail(err, DT_ERR_INPUT, "%s:%d: atom id %.0f appears twice in step %lld", c->name,
                           c->line, values[a * cols], step);
    return 0;
}

int dt_dump_parse(const char *text, size_t length, const char *name, dt_dump *dump, dt_error *err)
{
    memset(dump, 0, sizeof *dump);
    if (memchr(text, '\0', length))
        return dt_fail(err, DT_ERR_INPUT, "%s: expected a text dump, got a NUL byte", name);
    cursor c = {.text = text, .end = text + length, .name = name};
    int columns_line = 0;
    while (next_line(&c)) {
        if (read_frame(&c, dump, err, &columns_line) < 0) {
            dt_dump_free(dump);
            return -1;
        }
    }
    if (dump->frame_count == 0)
        return dt_fail(err, DT_ERR_INPUT, "%s: expected a snapshot (\"ITEM: TIMESTEP\"), got an empty file", name);
    return 0;
}

int dt_dump_read(const char *path, dt_dump *dump, dt_error *err)
{
    char *text;
    size_t length;
    memset(dump, 0, sizeof *dump);
    if (dt_read_file(path, &text, &length, err) < 0) return -1;
    int rc = dt_dump_parse(text, length, path, dump, err);
    free(text);
    return rc;
}

void dt_dump_free(dt_dump *dump)
{
    for (int k = 0; k < dump->frame_count; k++) free(dump->frames[k].values);
    free(dump->frames);
    memset(dump, 0, sizeof *dump);
}

int dt_dump_column(const dt_dump *dump, const char *name)
{
    for (int k = 0; k < dump->column_count; k++)
        if (strcmp(dump->columns[k], name) == 0) return k;
    return -1;
}
