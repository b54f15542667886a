/*
** The scene's "validity" section: the limits of the run's validity checks
** (docs/robustness.md, which justifies the defaults).
**
**   "validity": {"overlap": {"warn": 0.1, "stop": 0.5}, "every": 20,
**                "energy_window": 100}
**
** Every key is optional; a check given without "warn" or "stop" keeps that
** default. --set validity.overlap.stop=0.8 reaches the same values.
*/
#include "scene/scene_load.h"

#include <limits.h>

static const char *const check_names[DT_CHECK_COUNT] = {
    [DT_CHECK_ENERGY] = "energy_growth",
    [DT_CHECK_OVERLAP] = "overlap",
    [DT_CHECK_MOTION] = "step_motion",
    [DT_CHECK_DOMAIN] = "domain",
};

const char *dt_check_name(dt_check_kind kind)
{
    return (unsigned)kind < DT_CHECK_COUNT ? check_names[kind] : "unknown";
}

dt_validity_def dt_default_validity(void)
{
    dt_validity_def d = {.every = 20, .energy_window = 100};
    d.limits[DT_CHECK_ENERGY] = (dt_check_limits){.warn = 0.02, .stop = 0.2};
    d.limits[DT_CHECK_OVERLAP] = (dt_check_limits){.warn = 0.1, .stop = 0.5};
    d.limits[DT_CHECK_MOTION] = (dt_check_limits){.warn = 0.5, .stop = 1.0};
    d.limits[DT_CHECK_DOMAIN] = (dt_check_limits){.warn = 0.0, .stop = 1.0};
    return d;
}

static int load_limits(dt_load *l, const json_t *validity, const char *path, dt_check_kind kind)
{
    const dt_jctx *c = &l->c;
    static const char *const keys[] = {"warn", "stop", NULL};
    char child[DT_JPATH_MAX];
    const json_t *object;
    int present = dt_jmember(c, validity, path, check_names[kind], DT_OPTIONAL, "", &object, child);
    if (present <= 0) return present;
    dt_check_limits *limits = &l->scene->validity.limits[kind];
    if (dt_jv_type(c, object, child, JSON_OBJECT, "an object {\"warn\": ratio, \"stop\": ratio}") < 0 ||
        dt_jcheck_keys(c, object, child, keys) < 0 ||
        dt_jnumber(c, object, child, "warn", DT_OPTIONAL, dt_range_at_least(0), &limits->warn) < 0 ||
        dt_jnumber(c, object, child, "stop", DT_OPTIONAL, dt_range_at_least(0), &limits->stop) < 0)
        return -1;
    if (limits->warn > 0 && limits->stop > 0 && limits->warn > limits->stop)
        return dt_jfail(c, child, "expected warn (%g) at most stop (%g); 0 turns a level off",
                        limits->warn, limits->stop);
    return 1;
}

int dt_load_validity(dt_load *l)
{
    const dt_jctx *c = &l->c;
    static const char *const keys[] = {"energy_growth", "overlap", "step_motion", "domain",
                                       "every", "energy_window", NULL};
    char path[DT_JPATH_MAX];
    const json_t *validity;
    int present = dt_jmember(c, l->root, "", "validity", DT_OPTIONAL, "", &validity, path);
    if (present <= 0) return present;
    if (dt_jv_type(c, validity, path, JSON_OBJECT, "an object of check limits") < 0 ||
        dt_jcheck_keys(c, validity, path, keys) < 0)
        return -1;
    for (int k = 0; k < DT_CHECK_COUNT; k++)
        if (load_limits(l, validity, path, (dt_check_kind)k) < 0) return -1;
    dt_validity_def *def = &l->scene->validity;
    long long every = def->every, window = def->energy_window;
    if (dt_jint(c, validity, path, "every", DT_OPTIONAL, 1, INT_MAX, &every) < 0 ||
        dt_jint(c, validity, path, "energy_window", DT_OPTIONAL, 1, INT_MAX, &window) < 0)
        return -1;
    def->every = (int)every;
    def->energy_window = (int)window;
    return 0;
}
