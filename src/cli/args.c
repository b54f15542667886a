/* Option parsing for the subcommands (see args.h). */
#include "cli/args.h"
#include "demtrace/world.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const dt_arg *find(const dt_arg *table, int count, const char *name, size_t length)
{
    for (int k = 0; k < count; k++)
        if (strlen(table[k].name) == length && strncmp(table[k].name, name, length) == 0) return &table[k];
    return NULL;
}

static int take_value(const char *command, const dt_arg *arg, const char *value, dt_error *err)
{
    switch (arg->kind) {
    case DT_ARG_STRING:
        *(const char **)arg->target = value;
        return 0;
    case DT_ARG_LIST: {
        dt_arg_list *list = arg->target;
        if (list->count == DT_ARG_LIST_MAX)
            return dt_fail(err, DT_ERR_INPUT, "demtrace %s: %s: at most %d are accepted", command, arg->name,
                           DT_ARG_LIST_MAX);
        list->items[list->count++] = value;
        return 0;
    }
    case DT_ARG_COUNT:
    case DT_ARG_THREADS: {
        char *end;
        errno = 0;
        long v = strtol(value, &end, 10);
        bool threads = arg->kind == DT_ARG_THREADS;
        if (errno || end == value || *end || v < arg->minimum || v > (threads ? DT_MAX_THREADS : INT_MAX)) {
            if (threads)
                return dt_fail(err, DT_ERR_INPUT, "demtrace %s: %s: expected a whole number from %d to %d, "
                               "got \"%s\"", command, arg->name, arg->minimum, DT_MAX_THREADS, value);
            return dt_fail(err, DT_ERR_INPUT, "demtrace %s: %s: expected a whole number >= %d, got \"%s\"",
                           command, arg->name, arg->minimum, value);
        }
        *(int *)arg->target = (int)v;
        return 0;
    }
    case DT_ARG_FLAG:
        break;
    }
    return dt_fail(err, DT_ERR_INTERNAL, "demtrace %s: %s: bad option table", command, arg->name);
}

int dt_args_parse(const char *command, const char *usage, int argc, char **argv, const dt_arg *table,
                  int table_count, const char **positional, int max_positional, int *positional_count,
                  dt_error *err)
{
    *positional_count = 0;
    bool options_ended = false;  /* after "--" every word is positional */
    for (int a = 0; a < argc; a++) {
        const char *word = argv[a];
        if (!options_ended && strcmp(word, "--") == 0) {
            options_ended = true;
            continue;
        }
        if (!options_ended && (strcmp(word, "--help") == 0 || strcmp(word, "-h") == 0)) {
            fputs(usage, stdout);
            return 1;
        }
        if (options_ended || strncmp(word, "--", 2) != 0) {
            if (*positional_count == max_positional)
                return dt_fail(err, DT_ERR_INPUT, "demtrace %s: unexpected argument \"%s\"; see demtrace %s --help",
                               command, word, command);
            positional[(*positional_count)++] = word;
            continue;
        }
        const char *equals = strchr(word, '=');
        size_t length = equals ? (size_t)(equals - word) : strlen(word);
        const dt_arg *arg = find(table, table_count, word, length);
        if (!arg)
            return dt_fail(err, DT_ERR_INPUT, "demtrace %s: unknown option \"%.*s\"; see demtrace %s --help",
                           command, (int)length, word, command);
        if (arg->kind == DT_ARG_FLAG) {
            if (equals)
                return dt_fail(err, DT_ERR_INPUT, "demtrace %s: %s takes no value", command, arg->name);
            *(bool *)arg->target = true;
            continue;
        }
        const char *value = equals ? equals + 1 : NULL;
        if (!value) {
            if (a + 1 == argc)
                return dt_fail(err, DT_ERR_INPUT, "demtrace %s: %s: expected a value", command, arg->name);
            value = argv[++a];
        }
        if (take_value(command, arg, value, err)) return -1;
    }
    return 0;
}

/* "PATH=VALUE" of a --set into an override; `path` (of `size` bytes) holds
** the path's copy. */
static int parse_override(const char *text, char *path, size_t size, dt_override *out, dt_error *err)
{
    const char *equals = strchr(text, '=');
    if (!equals || equals == text)
        return dt_fail(err, DT_ERR_INPUT, "demtrace: --set: expected PATH=VALUE, got \"%s\"", text);
    size_t length = (size_t)(equals - text);
    if (length >= size) return dt_fail(err, DT_ERR_INPUT, "demtrace: --set: path too long in \"%s\"", text);
    memcpy(path, text, length);
    path[length] = '\0';
    out->path = path;
    out->value = equals + 1;
    return 0;
}

int dt_parse_overrides(const dt_arg_list *sets, dt_override_set *out, dt_error *err)
{
    out->count = 0;
    for (int k = 0; k < sets->count; k++) {
        if (parse_override(sets->items[k], out->paths[k], sizeof out->paths[k], &out->items[k], err)) return -1;
        out->count++;
    }
    return 0;
}

void dt_default_trace_name(const char *scene_path, const char *suffix, char *out, size_t size)
{
    const char *base = strrchr(scene_path, '/');
    base = base ? base + 1 : scene_path;
    const char *dot = strrchr(base, '.');
    snprintf(out, size, "%.*s%s", (int)(dot ? dot - base : (long)strlen(base)), base, suffix);
}

int dt_args_expected(const char *command, const char *what)
{
    fprintf(stderr, "demtrace %s: expected %s; see demtrace %s --help\n", command, what, command);
    return 2;
}
