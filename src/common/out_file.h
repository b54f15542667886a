/*
** A file the tool writes (a CSV, a VTK file, a card, a deck file), and the
** folders it makes for them: a file is written whole or not at all, and
** every failure is said of the path the user gave (docs/cli.md).
**
** The bytes go to a temporary file beside PATH ("PATH.partial-PID"), synced
** and renamed over PATH once complete, so an interrupted or failed write
** never leaves a half-written file where a good one was; every failure, the
** rename's included, removes the temporary. "-" is standard output, written
** directly (there is nothing to rename).
*/
#ifndef DT_COMMON_OUT_FILE_H
#define DT_COMMON_OUT_FILE_H

#include <stdio.h>

#include "demtrace/errors.h"

typedef struct dt_out_file {
    FILE *f;              /* NULL once committed or abandoned */
    char path[1024];      /* as given, for messages */
    char temporary[1100]; /* "" for standard output */
    char doing[96];       /* "write the CSV", for messages */
} dt_out_file;

/* Open `path` ("-" for standard output) for writing `what` ("the CSV").
** A path that is a folder is refused here, before anything is written. */
int dt_out_file_open(dt_out_file *o, const char *path, const char *what, dt_error *err);

/* Flush, close and rename into place; on any failure the temporary is
** removed and err names o->path (dt_fail_file: "PATH: cannot write WHAT:
** the folder out does not exist"). */
int dt_out_file_commit(dt_out_file *o, dt_error *err);

/* Close without committing and remove the temporary (no-op when closed). */
void dt_out_file_abandon(dt_out_file *o);

/* Create the folder `dir` unless it is one already; the failure says why
** ("out/x: cannot create the folder: the folder out does not exist"). */
int dt_make_folder(const char *dir, dt_error *err);

#endif
