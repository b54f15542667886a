/*
** Text helpers of the scene module (see text.h).
*/
#include "scene/text.h"

#include <errno.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int dt_read_file(const char *path, char **text, size_t *length, dt_error *err)
{
    *text = NULL;
    *length = 0;
    /* "-" is standard input, read to its end like a file (and not closed) */
    bool from_stdin = strcmp(path, "-") == 0;
    FILE *f = from_stdin ? stdin : fopen(path, "rb");
    if (!f)
        return dt_fail(err, DT_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    char *buffer = NULL;
    size_t n = 0, capacity = 0;
    for (;;) {
        if (n == capacity) {
            size_t grown_capacity = capacity ? 2 * capacity : 65536;
            char *grown = realloc(buffer, grown_capacity);
            if (!grown) {
                free(buffer);
                if (!from_stdin) fclose(f);
                return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory", path);
            }
            buffer = grown;
            capacity = grown_capacity;
        }
        size_t got = fread(buffer + n, 1, capacity - n, f);
        n += got;
        if (got == 0) break;
    }
    int failed = ferror(f);
    int saved = errno;
    if (!from_stdin) fclose(f);
    if (failed) {
        free(buffer);
        return dt_fail(err, DT_ERR_IO, "%s: cannot read: %s", path, strerror(saved));
    }
    *text = buffer;
    *length = n;
    return 0;
}

void dt_quote(const char *text, size_t length, char *out, size_t size)
{
    const size_t longest = 60;
    size_t n = 0;
    if (size < 8) {
        if (size) out[0] = '\0';
        return;
    }
    out[n++] = '"';
    size_t k = 0;
    for (; k < length && k < longest && n + 6 < size; k++) {
        unsigned char ch = (unsigned char)text[k];
        out[n++] = (char)(ch < 0x20 || ch == 0x7f ? '?' : ch);
    }
    if (k < length && n + 5 < size) {
        memcpy(out + n, "...", 3);
        n += 3;
    }
    out[n++] = '"';
    out[n] = '\0';
}

void dt_number_text(double x, char *out, size_t size)
{
    for (int precision = 1; precision <= 17; precision++) {
        snprintf(out, size, "%.*g", precision, x);
        if (strtod(out, NULL) == x) return;
    }
}
