/*
** Text helpers shared by the scene module's readers (internal): reading a
** whole file, and showing input inside one-line messages.
*/
#ifndef DT_SCENE_TEXT_H
#define DT_SCENE_TEXT_H

#include <stddef.h>

#include "demtrace/errors.h"

/* The whole file into *text (malloc'd, not NUL-terminated; the caller frees)
** and its size into *length. Messages: "PATH: cannot open: <reason>". */
int dt_read_file(const char *path, char **text, size_t *length, dt_error *err);

/* `length` bytes of `text` as a quoted string for a message: at most 60
** characters (then "..."), control characters and NULs shown as '?'. */
void dt_quote(const char *text, size_t length, char *out, size_t size);

/* Shortest decimal text that reads back as the same double. */
void dt_number_text(double x, char *out, size_t size);

#endif
