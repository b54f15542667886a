/*
** demtrace positions files: the starting positions and radii of a scene's
** particles as plain text, so that two engines, or two runs, can start from
** identical positions (docs/scenes.md, "The draw-down"; format: docs/scene-format.md).
**
**   # demtrace positions v1
**   x,y,z,radius
**   ...
**
** The first line is the header and names the version; after it, one particle
** per line, four comma-separated numbers in m, printed with "%.17g" so that a
** write and a read give back the same bits. Lines starting with '#' and empty
** lines are ignored; a "\r\n" line end is accepted. Non-finite numbers and
** radii <= 0 are refused. Numbers are read and written in the C locale
** whatever the process's locale is.
*/
#ifndef DEMTRACE_POSITIONS_H
#define DEMTRACE_POSITIONS_H

#include <stddef.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

#define DT_POSITIONS_HEADER "# demtrace positions v1"

/* Write the scene's particles (position and radius, in the scene's order) to
** `path`. The file is written beside `path` under a temporary name, synced
** and renamed into place, so an existing file is replaced whole or not at
** all. */
int dt_positions_write(const char *path, const dt_scene *scene, dt_error *err);

/* Read a positions file: *xyzr receives 4 doubles per particle (x, y, z,
** radius; the caller frees it) and *count their number. Messages name the
** file and line: "pos.csv:7: expected 4 comma-separated numbers x,y,z,radius,
** got "1.0,2.0"". */
int dt_positions_read(const char *path, double **xyzr, int *count, dt_error *err);

/* The same from text in memory (`length` bytes, NULs included, which are
** refused); `name` stands for the file in messages. A fuzzing entry point. */
int dt_positions_parse(const char *text, size_t length, const char *name,
                       double **xyzr, int *count, dt_error *err);

#endif
