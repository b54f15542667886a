/*
** Typed reading of a jansson tree with one-line messages (see json_read.h).
**
** This is the only file that formats the loader's messages, so every message
** has the same shape: "FILE: PATH: expected WHAT, got WHAT".
*/
#include "scene/json_read.h"

#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene/text.h"

dt_range dt_range_any(void)
{
    return (dt_range){-INFINITY, INFINITY, true, true};
}

dt_range dt_range_above(double lo)
{
    return (dt_range){lo, INFINITY, true, true};
}

dt_range dt_range_at_least(double lo)
{
    return (dt_range){lo, INFINITY, false, true};
}

dt_range dt_range_at_most(double hi)
{
    return (dt_range){-INFINITY, hi, true, false};
}

/* True when the override path `ancestor` is `path` or one of its parents. */
static bool covers(const char *ancestor, const char *path)
{
    size_t n = strlen(ancestor);
    if (n == 0 || strncmp(ancestor, path, n) != 0) return false;
    return path[n] == '\0' || path[n] == '.' || path[n] == '[';
}

/* A refused value that an override put there is not in the file as the user
** reads it; say where it came from. The command line is applied last, so it
** is the origin when both set the same path. */
static const char *origin_of(const dt_jctx *c, const char *path, char *buf,
                             size_t size)
{
    if (!path || !path[0]) return "";
    for (int k = c->override_count - 1; k >= 0; k--)
        if (c->overrides[k].path && covers(c->overrides[k].path, path)) {
            if (!c->overrides[k].origin) return " (set on the command line)";
            snprintf(buf, size, " (set by %s)", c->overrides[k].origin);
            return buf;
        }
    if (c->case_set) {
        const char *key;
        json_t *value;
        json_object_foreach((json_t *)c->case_set, key, value) {
            (void)value;
            if (covers(key, path)) {
                snprintf(buf, size, " (set by case \"%s\")", c->case_name);
                return buf;
            }
        }
    }
    return "";
}

int dt_jfail(const dt_jctx *c, const char *path, const char *fmt, ...)
{
    char text[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    char buf[DT_NAME_MAX + 32];
    const char *origin = origin_of(c, path, buf, sizeof buf);
    if (path && path[0])
        return dt_fail(c->err, DT_ERR_INPUT, "%s: %s: %s%s", c->file, path, text,
                       origin);
    return dt_fail(c->err, DT_ERR_INPUT, "%s: %s%s", c->file, text, origin);
}

int dt_jexpected(const dt_jctx *c, const char *path, const char *what,
                 const json_t *got)
{
    char description[128];
    dt_jdescribe(got, description, sizeof description);
    return dt_jfail(c, path, "expected %s, got %s", what, description);
}

/* A path too long for the buffer ends in "..." rather than silently cut. */
static void mark_truncated(char out[DT_JPATH_MAX], int written)
{
    if (written >= 0 && written < DT_JPATH_MAX) return;
    memcpy(out + DT_JPATH_MAX - 4, "...", 4);
}

void dt_jpath_key(char out[DT_JPATH_MAX], const char *parent, const char *key)
{
    int written = parent && parent[0]
                      ? snprintf(out, DT_JPATH_MAX, "%s.%s", parent, key)
                      : snprintf(out, DT_JPATH_MAX, "%s", key);
    mark_truncated(out, written);
}

void dt_jpath_index(char out[DT_JPATH_MAX], const char *parent, size_t index)
{
    mark_truncated(out, snprintf(out, DT_JPATH_MAX, "%s[%zu]", parent, index));
}

void dt_jdescribe(const json_t *value, char *out, size_t size)
{
    char text[80];
    switch (json_typeof(value)) {
    case JSON_OBJECT:
        snprintf(out, size, json_object_size(value) ? "an object" : "an empty object");
        break;
    case JSON_ARRAY: {
        size_t n = json_array_size(value), numbers = 0;
        while (numbers < n && json_is_number(json_array_get(value, numbers))) numbers++;
        if (n == 0) {
            snprintf(out, size, "an empty array");
        } else if (n <= 4 && numbers == n && size >= 4 * 32) {
            /* Short vectors are shown whole: "got [0, 0, 0]". */
            size_t used = 0;
            for (size_t k = 0; k < n; k++) {
                out[used++] = k ? ',' : '[';
                if (k) out[used++] = ' ';
                dt_jdescribe(json_array_get(value, k), out + used, size - used - 2);
                used += strlen(out + used);
            }
            snprintf(out + used, size - used, "]");
        } else {
            snprintf(out, size, "an array of %zu element%s", n, n == 1 ? "" : "s");
        }
        break;
    }
    case JSON_STRING:
        dt_quote(json_string_value(value), json_string_length(value), text, sizeof text);
        snprintf(out, size, "a string %s", text);
        break;
    case JSON_INTEGER:
        snprintf(out, size, "%" JSON_INTEGER_FORMAT, json_integer_value(value));
        break;
    case JSON_REAL:
        dt_number_text(json_real_value(value), out, size);
        break;
    case JSON_TRUE: snprintf(out, size, "true"); break;
    case JSON_FALSE: snprintf(out, size, "false"); break;
    case JSON_NULL: snprintf(out, size, "null"); break;
    }
}

void dt_jlist(char *out, size_t size, const char *const *names, int count)
{
    size_t n = 0;
    out[0] = '\0';
    for (int k = 0; k < count && n < size; k++) {
        int w = snprintf(out + n, size - n, "%s%s", k ? ", " : "", names[k]);
        if (w < 0) break;
        n += (size_t)w;
    }
}

int dt_jcheck_keys(const dt_jctx *c, const json_t *object, const char *path,
                   const char *const *allowed)
{
    const char *key;
    json_t *value;
    /* jansson's iterators take a non-const object; nothing is modified. */
    json_object_foreach((json_t *)object, key, value) {
        (void)value;
        int k = 0;
        while (allowed[k] && strcmp(allowed[k], key) != 0) k++;
        if (allowed[k]) continue;
        char list[512], child[DT_JPATH_MAX];
        dt_jlist(list, sizeof list, allowed, k);
        dt_jpath_key(child, path, key);
        return dt_jfail(c, child, "unknown key; expected one of %s", list);
    }
    return 0;
}

int dt_jmember(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, const char *what,
               const json_t **value, char child[DT_JPATH_MAX])
{
    dt_jpath_key(child, path, key);
    *value = json_object_get(object, key);
    if (*value) return 1;
    if (need == DT_REQUIRED)
        return dt_jfail(c, child, "missing required key; expected %s", what);
    return 0;
}

static void range_text(dt_range r, char *out, size_t size)
{
    char lo[32], hi[32];
    dt_number_text(r.lo, lo, sizeof lo);
    dt_number_text(r.hi, hi, sizeof hi);
    bool has_lo = isfinite(r.lo), has_hi = isfinite(r.hi);
    if (r.lo == r.hi && !r.lo_open && !r.hi_open)
        snprintf(out, size, "%s", lo);
    else if (has_lo && has_hi)
        snprintf(out, size, "a number in %c%s, %s%c", r.lo_open ? '(' : '[', lo,
                 hi, r.hi_open ? ')' : ']');
    else if (has_lo)
        snprintf(out, size, "a number %s %s", r.lo_open ? ">" : ">=", lo);
    else if (has_hi)
        snprintf(out, size, "a number %s %s", r.hi_open ? "<" : "<=", hi);
    else
        snprintf(out, size, "a number");
}

static bool in_range(dt_range r, double x)
{
    if (r.lo_open ? !(x > r.lo) : !(x >= r.lo)) return false;
    if (r.hi_open ? !(x < r.hi) : !(x <= r.hi)) return false;
    return true;
}

int dt_jv_number(const dt_jctx *c, const json_t *value, const char *path,
                 dt_range range, double *out)
{
    char what[96];
    range_text(range, what, sizeof what);
    if (!json_is_number(value) || !in_range(range, json_number_value(value)))
        return dt_jexpected(c, path, what, value);
    *out = json_number_value(value);
    return 1;
}

int dt_jv_vec3(const dt_jctx *c, const json_t *value, const char *path,
               double out[3])
{
    if (!json_is_array(value) || json_array_size(value) != 3)
        return dt_jexpected(c, path, "an array of 3 numbers", value);
    double v[3];
    for (size_t k = 0; k < 3; k++) {
        char child[DT_JPATH_MAX];
        dt_jpath_index(child, path, k);
        if (dt_jv_number(c, json_array_get(value, k), child, dt_range_any(),
                         &v[k]) < 0)
            return -1;
    }
    memcpy(out, v, sizeof v);
    return 1;
}

int dt_jv_string(const dt_jctx *c, const json_t *value, const char *path,
                 char *out, size_t capacity)
{
    char what[64];
    snprintf(what, sizeof what, "a non-empty string of at most %zu characters",
             capacity - 1);
    if (!json_is_string(value)) return dt_jexpected(c, path, what, value);
    size_t n = json_string_length(value);
    if (n == 0 || n >= capacity) return dt_jexpected(c, path, what, value);
    memcpy(out, json_string_value(value), n + 1);
    return 1;
}

int dt_jv_type(const dt_jctx *c, const json_t *value, const char *path,
               json_type type, const char *what)
{
    if (json_typeof(value) != type) return dt_jexpected(c, path, what, value);
    return 1;
}

int dt_jnumber(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, dt_range range, double *out)
{
    char what[96], child[DT_JPATH_MAX];
    const json_t *value;
    range_text(range, what, sizeof what);
    int present = dt_jmember(c, object, path, key, need, what, &value, child);
    if (present <= 0) return present;
    return dt_jv_number(c, value, child, range, out);
}

int dt_jint(const dt_jctx *c, const json_t *object, const char *path,
            const char *key, dt_need need, long long lo, long long hi,
            long long *out)
{
    char what[96], child[DT_JPATH_MAX];
    if (hi == LLONG_MAX) snprintf(what, sizeof what, "an integer >= %lld", lo);
    else snprintf(what, sizeof what, "an integer in [%lld, %lld]", lo, hi);
    const json_t *value;
    int present = dt_jmember(c, object, path, key, need, what, &value, child);
    if (present <= 0) return present;
    long long n;
    if (json_is_integer(value)) {
        n = json_integer_value(value);
    } else if (json_is_real(value) && fabs(json_real_value(value)) <= 0x1p53 &&
               json_real_value(value) == floor(json_real_value(value))) {
        n = (long long)json_real_value(value);
    } else {
        return dt_jexpected(c, child, what, value);
    }
    if (n < lo || n > hi) return dt_jexpected(c, child, what, value);
    *out = n;
    return 1;
}

int dt_jbool(const dt_jctx *c, const json_t *object, const char *path,
             const char *key, dt_need need, bool *out)
{
    char child[DT_JPATH_MAX];
    const json_t *value;
    int present = dt_jmember(c, object, path, key, need, "true or false",
                             &value, child);
    if (present <= 0) return present;
    if (!json_is_boolean(value))
        return dt_jexpected(c, child, "true or false", value);
    *out = json_is_true(value);
    return 1;
}

int dt_jstring(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, char *out, size_t capacity)
{
    char child[DT_JPATH_MAX];
    const json_t *value;
    int present = dt_jmember(c, object, path, key, need, "a string", &value,
                             child);
    if (present <= 0) return present;
    return dt_jv_string(c, value, child, out, capacity);
}

int dt_jvec3(const dt_jctx *c, const json_t *object, const char *path,
             const char *key, dt_need need, double out[3])
{
    char child[DT_JPATH_MAX];
    const json_t *value;
    int present = dt_jmember(c, object, path, key, need,
                             "an array of 3 numbers", &value, child);
    if (present <= 0) return present;
    return dt_jv_vec3(c, value, child, out);
}

int dt_jchoice(const dt_jctx *c, const json_t *object, const char *path,
               const char *key, dt_need need, const char *what,
               const char *const *names, int count, int *out)
{
    char list[256], expected[300], child[DT_JPATH_MAX];
    dt_jlist(list, sizeof list, names, count);
    snprintf(expected, sizeof expected, "one of %s", list);
    const json_t *value;
    int present = dt_jmember(c, object, path, key, need, expected, &value, child);
    if (present <= 0) return present;
    if (!json_is_string(value)) return dt_jexpected(c, child, expected, value);
    for (int k = 0; k < count; k++) {
        if (strcmp(names[k], json_string_value(value)) == 0) {
            *out = k;
            return 1;
        }
    }
    char quoted[80];
    dt_quote(json_string_value(value), json_string_length(value), quoted, sizeof quoted);
    return dt_jfail(c, child, "unknown %s %s; expected %s", what, quoted,
                    expected);
}
