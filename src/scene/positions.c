/*
** Positions files: export and import of starting positions (format in
** include/demtrace/positions.h).
**
** The format is part of the reproducibility contract, so the reader is
** strict: it refuses what it does not understand (another header or version,
** a field that is not a number, a fifth column) instead of guessing, and it
** reads numbers in the C locale, as the writer writes them, so that a comma
** decimal separator in the user's locale cannot change a position.
*/
#include "demtrace/positions.h"

#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "scene/text.h"

/* Switch the calling thread to the C locale for numbers; restore after. */
typedef struct c_locale {
    locale_t c, previous;
} c_locale;

static void c_locale_enter(c_locale *l)
{
    l->c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    l->previous = l->c ? uselocale(l->c) : (locale_t)0;
}

static void c_locale_leave(c_locale *l)
{
    if (!l->c) return;
    uselocale(l->previous);
    freelocale(l->c);
}

/* One field as a number: the whole field (spaces around it allowed) must be
** a number as strtod reads it. */
static bool parse_field(const char *start, const char *end, double *out)
{
    while (start < end && (*start == ' ' || *start == '\t')) start++;
    while (end > start && (end[-1] == ' ' || end[-1] == '\t')) end--;
    char buf[64];
    size_t n = (size_t)(end - start);
    if (n == 0 || n >= sizeof buf) return false;
    memcpy(buf, start, n);
    buf[n] = '\0';
    char *stop;
    *out = strtod(buf, &stop);
    return stop == buf + n;
}

/* A data line into xyzr[0..3]; fills the error (without "FILE:LINE: ") and
** returns -1 when the line is not four finite numbers with a radius > 0. */
static int parse_line(const char *line, size_t length, double xyzr[4],
                      char *why, size_t size)
{
    const char *field = line, *end = line + length;
    int fields = 0;
    bool numbers = true;
    for (;;) {
        const char *comma = memchr(field, ',', (size_t)(end - field));
        const char *stop = comma ? comma : end;
        if (fields < 4 && !parse_field(field, stop, &xyzr[fields])) numbers = false;
        fields++;
        if (!comma) break;
        field = comma + 1;
    }
    char shown[80];
    dt_quote(line, length, shown, sizeof shown);
    if (fields != 4 || !numbers) {
        snprintf(why, size, "expected 4 comma-separated numbers x,y,z,radius, got %s",
                 shown);
        return -1;
    }
    for (int k = 0; k < 4; k++) {
        if (!isfinite(xyzr[k])) {
            snprintf(why, size, "expected finite numbers, got %s", shown);
            return -1;
        }
    }
    if (!(xyzr[3] > 0)) {
        char radius[32];
        dt_number_text(xyzr[3], radius, sizeof radius);
        snprintf(why, size, "expected a radius > 0, got %s", radius);
        return -1;
    }
    return 0;
}

int dt_positions_parse(const char *text, size_t length, const char *name,
                       double **xyzr, int *count, dt_error *err)
{
    *xyzr = NULL;
    *count = 0;
    if (!text) text = "";
    double *values = NULL;
    size_t n = 0, capacity = 0;
    long line_number = 0;
    size_t pos = 0;
    int status = 0;
    c_locale locale;
    c_locale_enter(&locale);
    while (pos < length || line_number == 0) {
        const char *line = text + pos;
        const char *newline = memchr(line, '\n', length - pos);
        size_t line_length = newline ? (size_t)(newline - line) : length - pos;
        pos += line_length + (newline ? 1 : 0);
        line_number++;
        if (line_length > 0 && line[line_length - 1] == '\r') line_length--;
        if (line_number == 1) {
            size_t h = strlen(DT_POSITIONS_HEADER);
            if (line_length != h || memcmp(line, DT_POSITIONS_HEADER, h) != 0) {
                char shown[80];
                dt_quote(line, line_length, shown, sizeof shown);
                status = dt_fail(err, DT_ERR_INPUT,
                                 "%s:1: expected the header \"%s\", got %s", name,
                                 DT_POSITIONS_HEADER,
                                 length == 0 ? "an empty file" : shown);
                goto done;
            }
            continue;
        }
        if (line_length == 0 || line[0] == '#') continue;
        if (n == capacity) {
            if (capacity >= (size_t)INT_MAX / 2) {
                status = dt_fail(err, DT_ERR_INPUT, "%s:%ld: too many particles",
                                 name, line_number);
                goto done;
            }
            size_t grown_capacity = capacity ? 2 * capacity : 1024;
            double *grown = realloc(values, grown_capacity * 4 * sizeof *values);
            if (!grown) {
                status = dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", name);
                goto done;
            }
            values = grown;
            capacity = grown_capacity;
        }
        char why[256];
        if (parse_line(line, line_length, &values[4 * n], why, sizeof why) < 0) {
            status = dt_fail(err, DT_ERR_INPUT, "%s:%ld: %s", name, line_number, why);
            goto done;
        }
        n++;
    }
done:
    c_locale_leave(&locale);
    if (status < 0) {
        free(values);
        return -1;
    }
    *xyzr = values;
    *count = (int)n;
    return 0;
}

int dt_positions_read(const char *path, double **xyzr, int *count, dt_error *err)
{
    *xyzr = NULL;
    *count = 0;
    char *text;
    size_t length;
    if (dt_read_file(path, &text, &length, err) < 0) return -1;
    int status = dt_positions_parse(text, length, path, xyzr, count, err);
    free(text);
    return status;
}

int dt_positions_write(const char *path, const dt_scene *scene, dt_error *err)
{
    char temporary[4096];
    if (snprintf(temporary, sizeof temporary, "%s.tmp.XXXXXX", path) >=
        (int)sizeof temporary)
        return dt_fail(err, DT_ERR_IO, "%s: cannot write: path too long", path);
    int fd = mkstemp(temporary);
    if (fd < 0) return dt_fail_file(err, path, "write the positions file", errno);
    /* mkstemp creates the file private (0600); a positions file is data to
    ** share like any other output. */
    (void)fchmod(fd, 0644);
    FILE *f = fdopen(fd, "w");
    if (!f) {
        int saved = errno;
        close(fd);
        unlink(temporary);
        return dt_fail_file(err, path, "write the positions file", saved);
    }
    c_locale locale;
    c_locale_enter(&locale);
    fprintf(f, "%s\n# x,y,z,radius in m, one particle per line\n",
            DT_POSITIONS_HEADER);
    for (int k = 0; k < scene->particle_count; k++) {
        const dt_particle_def *p = &scene->particles[k];
        fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", p->position[0], p->position[1],
                p->position[2], p->radius);
    }
    c_locale_leave(&locale);
    int failed = ferror(f) || fflush(f) != 0 || fsync(fileno(f)) != 0;
    int saved = errno;
    if (fclose(f) != 0 && !failed) {
        failed = 1;
        saved = errno;
    }
    if (!failed && rename(temporary, path) != 0) {
        failed = 1;
        saved = errno;
    }
    if (failed) {
        unlink(temporary);
        return dt_fail_file(err, path, "write the positions file", saved ? saved : EIO);
    }
    return 0;
}
