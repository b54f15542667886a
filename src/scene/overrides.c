/*
** Applying one override to a jansson tree (see overrides.h).
**
** The walk reports the first step that does not exist together with what the
** container it looked in does hold ("interactions has 1", "materials has
** glass, steel"), since a wrong index or key is almost always a typo.
*/
#include "scene/overrides.h"

#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/json_read.h"

json_t *dt_override_value(const char *text)
{
    json_error_t error;
    json_t *value = json_loads(text, JSON_DECODE_ANY, &error);
    return value ? value : json_string(text);
}

typedef struct segment {
    bool is_index;
    size_t index;
    char key[DT_JPATH_MAX];
    size_t end;  /* offset in the path just after this segment */
} segment;

/* Read the segment at *pos: 1 when there is one, 0 at the end of the path,
** -1 on a syntax error. The first segment must be a key. */
static int next_segment(const char *path, size_t *pos, segment *s)
{
    size_t p = *pos;
    if (path[p] == '\0') return p == 0 ? -1 : 0;
    if (path[p] == '[') {
        if (p == 0) return -1;
        p++;
        size_t digits = 0, index = 0;
        while (path[p] >= '0' && path[p] <= '9') {
            if (++digits > 9) return -1;
            index = index * 10 + (size_t)(path[p++] - '0');
        }
        if (digits == 0 || path[p] != ']') return -1;
        p++;
        s->is_index = true;
        s->index = index;
    } else {
        if (p > 0) {
            if (path[p] != '.') return -1;
            p++;
        }
        size_t start = p;
        while (path[p] && path[p] != '.' && path[p] != '[' && path[p] != ']') p++;
        if (p == start || path[p] == ']' || p - start >= sizeof s->key) return -1;
        memcpy(s->key, path + start, p - start);
        s->key[p - start] = '\0';
        s->is_index = false;
    }
    s->end = p;
    *pos = p;
    return 1;
}

static const char *kind_of(const json_t *value)
{
    switch (json_typeof(value)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "an array";
    case JSON_STRING: return "a string";
    case JSON_INTEGER:
    case JSON_REAL: return "a number";
    case JSON_TRUE:
    case JSON_FALSE: return "a boolean";
    case JSON_NULL: break;
    }
    return "null";
}

static void keys_of(const json_t *object, char *out, size_t size)
{
    const char *names[64];
    int count = 0;
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)object, key, value) {
        (void)value;
        if (count < 64) names[count++] = key;
    }
    if (count == 0) snprintf(out, size, "no keys");
    else dt_jlist(out, size, names, count);
}

int dt_override_apply(json_t *root, const char *path, json_t *value,
                      const char *where, dt_error *err)
{
    json_t *node = root;
    char container[DT_JPATH_MAX] = "the top level";
    char listing[600];
    segment s, next;
    size_t pos = 0;
    int status = next_segment(path, &pos, &s);
    if (status <= 0) goto bad_path;
    for (;;) {
        status = next_segment(path, &pos, &next);
        if (status < 0) goto bad_path;
        bool last = status == 0;
        json_t *child;
        if (!s.is_index) {
            if (!json_is_object(node)) {
                dt_fail(err, DT_ERR_INPUT, "%s %s: %s is %s, not an object",
                        where, path, container, kind_of(node));
                goto fail;
            }
            if (last) {
                if (json_object_set_new(node, s.key, value) < 0) goto no_memory;
                return 0;
            }
            child = json_object_get(node, s.key);
            if (!child) {
                keys_of(node, listing, sizeof listing);
                dt_fail(err, DT_ERR_INPUT, "%s %s: no such key; %s has %s", where,
                        path, container, listing);
                goto fail;
            }
        } else {
            if (!json_is_array(node)) {
                dt_fail(err, DT_ERR_INPUT, "%s %s: %s is %s, not an array",
                        where, path, container, kind_of(node));
                goto fail;
            }
            if (s.index >= json_array_size(node)) {
                dt_fail(err, DT_ERR_INPUT, "%s %s: no such element; %s has %zu",
                        where, path, container, json_array_size(node));
                goto fail;
            }
            if (last) {
                if (json_array_set_new(node, s.index, value) < 0) goto no_memory;
                return 0;
            }
            child = json_array_get(node, s.index);
        }
        snprintf(container, sizeof container, "%.*s", (int)s.end, path);
        node = child;
        s = next;
    }
bad_path:
    dt_fail(err, DT_ERR_INPUT,
            "%s %s: bad path; expected keys joined by \".\" with [index] for "
            "array elements, like interactions[0].restitution",
            where, path);
    goto fail;
no_memory:
    /* json_*_set_new has already released the value. */
    return dt_fail(err, DT_ERR_INTERNAL, "%s %s: out of memory", where, path);
fail:
    json_decref(value);
    return -1;
}
