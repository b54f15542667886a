/*
** demtrace dump import: the text dump files that LAMMPS and LIGGGHTS write
** ("dump ID all custom N FILE id type radius x y z ..."), read so that the
** same post-processing applies to a peer code's run and to demtrace's
** (docs/peers.md).
**
**   ITEM: TIMESTEP
**   1200
**   ITEM: NUMBER OF ATOMS
**   2
**   ITEM: BOX BOUNDS ff ff ff
**   -1 2
**   ...                       (three lines: lo hi, or lo hi tilt)
**   ITEM: ATOMS id type x y z vx vy vz
**   1 1 0.5 0 0 1 0 0
**   ...
**
** A file holds one or more snapshots with the same columns. Within a
** snapshot the atoms are sorted by id (LAMMPS writes them in any order
** unless "dump_modify sort id"). Messages name the file and line and what
** was expected: 'a.dump:7: expected "ITEM: ATOMS" and column names, got
** "ITEM: ATOM id"'.
*/
#ifndef DEMTRACE_DUMP_H
#define DEMTRACE_DUMP_H

#include <stddef.h>

#include "demtrace/errors.h"

#define DT_DUMP_MAX_COLUMNS 32
#define DT_DUMP_NAME_MAX 32

typedef struct dt_dump_frame {
    long long step;
    int atom_count;
    double *values;  /* atom_count rows of column_count values, rows in id order */
} dt_dump_frame;

typedef struct dt_dump {
    int column_count;
    char columns[DT_DUMP_MAX_COLUMNS][DT_DUMP_NAME_MAX];
    int frame_count;
    dt_dump_frame *frames;
} dt_dump;

/* Parse `length` bytes of dump text; `name` stands for the file. */
int dt_dump_parse(const char *text, size_t length, const char *name, dt_dump *dump, dt_error *err);
int dt_dump_read(const char *path, dt_dump *dump, dt_error *err);
void dt_dump_free(dt_dump *dump);

/* Index of the column `name`, or -1. */
int dt_dump_column(const dt_dump *dump, const char *name);

#endif
