/*
** demtrace errors: one type, one place that renders it.
**
** Every fallible function takes a dt_error* and returns 0 on success or a
** negative value on failure, after filling the error. A message always names
** the file (or "command line"), the place (JSON path, line:column, step,
** particle) and what was expected, on one line, so that the command-line tool
** can print it as it is.
*/
#ifndef DEMTRACE_ERRORS_H
#define DEMTRACE_ERRORS_H

typedef enum dt_error_code {
    DT_OK = 0,
    DT_ERR_INPUT = 1,    /* a scene file, CLI argument or imported file is wrong */
    DT_ERR_IO = 2,       /* the operating system refused a read or write */
    DT_ERR_TRACE = 3,    /* a trace database is missing, corrupt or of another schema */
    DT_ERR_NUMERIC = 4,  /* the run stopped meaning anything (NaN, blow-up, ...) */
    DT_ERR_TIME_STEP = 5,/* the time step is above the Rayleigh limit */
    DT_ERR_MISMATCH = 6, /* replay/diff found a difference (not a malfunction) */
    DT_ERR_INTERNAL = 7
} dt_error_code;

typedef struct dt_error {
    dt_error_code code;
    char message[1024];
} dt_error;

/* Fill err (which may be NULL) with a formatted message; returns -1 so that a
** caller can write "return dt_fail(err, ...);". */
int dt_fail(dt_error *err, dt_error_code code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Prefix an existing message with more context ("scene.json: " + message). */
int dt_error_prefix(dt_error *err, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* "PATH: cannot DOING: REASON" (DT_ERR_IO) for a file operation on `path`
** that failed with `errnum`, the reason said of the path the user gave
** rather than of a temporary file beside it: "the folder out does not
** exist", "the folder out is not writable", "out is not a folder", "it is
** a folder"; other errors in the system's words. DOING: "write the CSV",
** "create the folder". Returns -1. */
int dt_fail_file(dt_error *err, const char *path, const char *doing, int errnum);

/* A short name of the code, for reports ("input", "trace", ...). */
const char *dt_error_code_name(dt_error_code code);

#endif
