/*
** Command-line option parsing for the subcommands: a table of options, one
** parser, one set of messages ("demtrace run: --threads: expected a whole
** number >= 1, got \"x\"").
*/
#ifndef DT_CLI_ARGS_H
#define DT_CLI_ARGS_H

#include <stdbool.h>

#include <stddef.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

typedef enum dt_arg_kind {
    DT_ARG_FLAG,     /* bool, no value */
    DT_ARG_STRING,   /* const char * */
    DT_ARG_COUNT,    /* int >= minimum */
    DT_ARG_THREADS,  /* int, a worker thread count: minimum to DT_MAX_THREADS */
    DT_ARG_LIST      /* repeated string, collected into an array */
} dt_arg_kind;

typedef struct dt_arg {
    const char *name;       /* "--threads" */
    dt_arg_kind kind;
    void *target;           /* bool*, const char**, int*, or dt_arg_list* */
    int minimum;            /* DT_ARG_COUNT, DT_ARG_THREADS */
} dt_arg;

#define DT_ARG_LIST_MAX 64
typedef struct dt_arg_list {
    const char *items[DT_ARG_LIST_MAX];
    int count;
} dt_arg_list;

/* Parse argv against the table; positional arguments go into positional[]
** (at most max_positional). Returns 0; 1 when "--help" was given (the usage
** is then printed on stdout); -1 with err naming the command. */
int dt_args_parse(const char *command, const char *usage, int argc, char **argv, const dt_arg *table,
                  int table_count, const char **positional, int max_positional, int *positional_count,
                  dt_error *err);

/* The usage error of arguments that parsed but do not make a call, on
** stderr: "demtrace COMMAND: expected WHAT; see demtrace COMMAND --help".
** Returns the exit status (2). */
int dt_args_expected(const char *command, const char *what);

/* A macro's value as a string literal, for the usage texts
** ("1 to " DT_ARG_STRING_OF(DT_MAX_THREADS)). */
#define DT_ARG_STRINGIFY(x) #x
#define DT_ARG_STRING_OF(x) DT_ARG_STRINGIFY(x)

/* A table and its length, for dt_args_parse. */
#define DT_ARG_TABLE(t) (t), (int)(sizeof(t) / sizeof((t)[0]))

/* The overrides of the --set items; each override's path points into
** `paths`, so the set must outlive the overrides' use. */
typedef struct dt_override_set {
    dt_override items[DT_ARG_LIST_MAX];
    char paths[DT_ARG_LIST_MAX][256];
    int count;
} dt_override_set;

/* Each "PATH=VALUE" of `sets` into out->items[]; -1 with err at the first
** malformed item. */
int dt_parse_overrides(const dt_arg_list *sets, dt_override_set *out, dt_error *err);

/* The default trace file of a scene: its file name without directory and
** extension, then `suffix` ("scenes/a.json", "-audit.db" -> "a-audit.db"). */
void dt_default_trace_name(const char *scene_path, const char *suffix, char *out, size_t size);

#endif
