/*
** The speed-accuracy study (see include/demtrace/tradeoff.h).
**
** A setting is a scene loaded with overrides for its time step, integrator
** and skin (so that a traced run records the scene it really ran, and
** replays). While it runs, a collector output reduces the KPI samples to
** the scene's measures (a peak, a time in contact, a last value) or keeps
** its final KPIs. Which measures a scene gets is a table: the first family
** whose sources the scene records.
**
** Time is that of the run loop alone (dt_run_world), one thread,
** deterministic mode: loading the scene and building the world are the
** same for every setting and are left out. Both the wall time and the
** process's CPU time are kept; the speed-up is the CPU time's, because on a
** shared machine the wall time also counts the waits for a core.
*/
#include "demtrace/tradeoff.h"
#include "common/clock.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_MEASURES DT_MAX_KPIS
#define MAX_SETTINGS 1024

static const char *const tracing_names[DT_TRACING_COUNT] = {
    [DT_TRACING_NONE] = "none",
    [DT_TRACING_HASHES] = "hash",
    [DT_TRACING_SNAPSHOTS] = "hash+snapshots",
};

const char *dt_tracing_name(dt_tracing tracing)
{
    return tracing >= 0 && tracing < DT_TRACING_COUNT ? tracing_names[tracing] : "unknown";
}

int dt_tracing_from_name(const char *name)
{
    for (int k = 0; k < DT_TRACING_COUNT; k++)
        if (strcmp(name, tracing_names[k]) == 0) return k;
    return -1;
}

/* ---- what is measured ---------------------------------------------------- */

typedef enum reduction {
    REDUCE_MAX,            /* the largest sample */
    REDUCE_TIME_POSITIVE,  /* simulated time with the sample > 0, s */
    REDUCE_LAST,           /* the last sample (at the scene's end) */
    REDUCE_FINAL           /* a final KPI of the run */
} reduction;

typedef struct measure_def {
    const char *name, *unit;
    const char *source;    /* a probe of output.kpis, or a final KPI */
    reduction how;
} measure_def;

typedef struct family {
    const char *name;
    const measure_def *measures;
    int count;
} family;

static const measure_def collision[] = {
    {"peak_normal_force", "N", "contact.normal_force", REDUCE_MAX},
    {"contact_duration", "s", "contact.overlap_ratio", REDUCE_TIME_POSITIVE},
    {"rebound_velocity", "m/s", "particle[0].vx", REDUCE_LAST},
};
static const measure_def rolling[] = {
    {"omega_at_end", "deg/s", "particle[0].omega_deg", REDUCE_LAST},
};
static const measure_def drawdown[] = {
    {"voidage", "1", "voidage.before_opening", REDUCE_FINAL},
    {"bulk_density", "kg/m^3", "bulk_density.before_opening", REDUCE_FINAL},
    {"mass_lower", "kg", "mass_lower_compartment.end", REDUCE_FINAL},
    {"repose_top", "deg", "angle_of_repose.top.mean", REDUCE_FINAL},
    {"repose_bottom", "deg", "angle_of_repose.bottom.mean", REDUCE_FINAL},
};

#define FAMILY(name, list) {name, list, (int)(sizeof list / sizeof list[0])}
static const family families[] = {
    FAMILY("draw-down", drawdown),
    FAMILY("collision", collision),
    FAMILY("rolling", rolling),
};

static bool records(const dt_scene *scene, const measure_def *m)
{
    if (m->how == REDUCE_FINAL) return scene->drawdown.present;
    for (int k = 0; k < scene->output.kpi_count; k++)
        if (strcmp(scene->output.kpis[k], m->source) == 0) return true;
    return false;
}

/* The first family the scene records; otherwise the last value of each of
** its KPI series, in `fallback`. */
static family choose_family(const dt_scene *scene, measure_def fallback[MAX_MEASURES])
{
    for (size_t f = 0; f < sizeof families / sizeof families[0]; f++) {
        bool all = true;
        for (int m = 0; m < families[f].count; m++) all = all && records(scene, &families[f].measures[m]);
        if (all) return families[f];
    }
    for (int k = 0; k < scene->output.kpi_count; k++)
        fallback[k] = (measure_def){scene->output.kpis[k], "", scene->output.kpis[k], REDUCE_LAST};
    return (family){"last values", fallback, scene->output.kpi_count};
}

static bool needs_series(const family *f)
{
    for (int m = 0; m < f->count; m++)
        if (f->measures[m].how != REDUCE_FINAL) return true;
    return false;
}

/* ---- one setting --------------------------------------------------------- */

typedef enum axis { AXIS_SCENE, AXIS_DT, AXIS_INTEGRATOR, AXIS_SKIN, AXIS_TRACING, AXIS_GRID } axis;
static const char *const axis_names[] = {"scene", "dt", "integrator", "skin", "tracing", "grid"};

typedef struct setting {
    axis varied;
    double dt;                 /* s */
    dt_integrator_kind integrator;
    double skin;               /* m */
    dt_tracing tracing;
} setting;

typedef struct result {
    setting s;
    uint64_t steps;
    double seconds, cpu;       /* wall and CPU time of the run loop, s */
    bool failed;
    char status[sizeof(dt_error){0}.message];
    bool has[MAX_MEASURES];
    double value[MAX_MEASURES], error[MAX_MEASURES];
} result;

typedef struct collector {
    const family *f;
    result *r;
    double interval;           /* s between KPI samples */
} collector;

static int collect_kpi(void *self, const dt_world *w, const char *const *names, const double *values, int count,
                       dt_error *err)
{
    (void)w, (void)err;
    collector *c = self;
    for (int m = 0; m < c->f->count; m++) {
        const measure_def *d = &c->f->measures[m];
        for (int k = 0; k < count; k++) {
            if (d->how == REDUCE_FINAL || strcmp(names[k], d->source) != 0) continue;
            double v = values[k], *x = &c->r->value[m];
            if (!c->r->has[m]) *x = d->how == REDUCE_TIME_POSITIVE ? 0.0 : v;
            c->r->has[m] = true;
            if (d->how == REDUCE_MAX && v > *x) *x = v;
            if (d->how == REDUCE_TIME_POSITIVE && v > 0) *x += c->interval;
            if (d->how == REDUCE_LAST) *x = v;
        }
    }
    return 0;
}

static int collect_final(void *self, const dt_world *w, const char *name, double value, const char *details,
                         dt_error *err)
{
    (void)w, (void)details, (void)err;
    collector *c = self;
    for (int m = 0; m < c->f->count; m++)
        if (c->f->measures[m].how == REDUCE_FINAL && strcmp(name, c->f->measures[m].source) == 0) {
            c->r->value[m] = value;
            c->r->has[m] = true;
        }
    return 0;
}

typedef struct study {
    const dt_tradeoff_options *o;
    family f;
    measure_def fallback[MAX_MEASURES];
    dt_scene base;             /* the scene as given, with the user's overrides */
    double rayleigh;           /* s */
    result *results;
    int count;
} study;

/* The scene of a setting: the user's overrides, then the setting's. */
static int load_setting(const study *st, const setting *s, dt_scene *scene, dt_error *err)
{
    const dt_tradeoff_options *o = st->o;
    int n = o->override_count;
    dt_override *list = calloc((size_t)n + 4, sizeof *list);
    if (!list) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    if (n) memcpy(list, o->overrides, (size_t)n * sizeof *list);
    char dt[32], skin[32];
    snprintf(dt, sizeof dt, "%.17g", s->dt);
    snprintf(skin, sizeof skin, "%.17g", s->skin);
    list[n++] = (dt_override){.path = "time_step", .value = dt};
    list[n++] = (dt_override){.path = "integrator", .value = dt_integrator_name(s->integrator)};
    list[n++] = (dt_override){.path = "skin", .value = skin};
    /* a peak or a time in contact needs every step, whatever the scene samples */
    if (needs_series(&st->f)) list[n++] = (dt_override){.path = "output.kpi_every", .value = "1"};
    int rc = dt_scene_load(o->scene_path, list, n, o->case_name, scene, err);
    free(list);
    return rc;
}

static int open_trace(const study *st, dt_tracing tracing, dt_trace_output **trace, dt_error *err)
{
    *trace = NULL;
    if (tracing == DT_TRACING_NONE) return 0;
    dt_trace_options options = dt_default_trace_options();
    options.snapshots = tracing == DT_TRACING_SNAPSHOTS;
    *trace = dt_trace_output_open_study(st->o->trace_path, &options, err);
    return *trace ? 0 : -1;
}

/* A blow-up (DT_ERR_NUMERIC) is the setting's result; anything else stops
** the study. */
static int run_setting(study *st, result *r, dt_error *err)
{
    dt_scene scene;
    if (load_setting(st, &r->s, &scene, err)) return -1;
    dt_run_options options = {.threads = 1, .nondeterministic = false};
    dt_world *world = dt_world_create(&scene, &options, err);
    dt_trace_output *trace = NULL;
    if (!world || open_trace(st, r->s.tracing, &trace, err)) {
        dt_world_destroy(world);
        dt_scene_free(&scene);
        return -1;
    }
    collector c = {.f = &st->f, .r = r, .interval = scene.output.kpi_every * scene.time_step};
    dt_output collect = {.self = &c, .kpi = collect_kpi, .final_kpi = collect_final};
    dt_output trace_out = trace ? dt_trace_output_make(trace) : (dt_output){0};
    dt_output_fan fan = {.outputs = {&collect, &trace_out}, .count = trace ? 2 : 1};
    dt_output out = dt_output_fan_make(&fan);
    char command[700];
    snprintf(command, sizeof command, "demtrace tradeoff %s (dt %.6g s, %s, skin %.6g m, %s)", st->o->scene_path,
             r->s.dt, dt_integrator_name(r->s.integrator), r->s.skin, dt_tracing_name(r->s.tracing));
    dt_run_identity id = {.scene = &scene, .options = options, .command_line = command};
    dt_run_control control = {.quiet = true};
    double started = dt_monotonic_seconds(), cpu_started = dt_cpu_seconds();
    int rc = dt_run_world(world, &id, &out, &control, err);
    double seconds = dt_monotonic_seconds() - started, cpu = dt_cpu_seconds() - cpu_started;
    if (r->cpu == 0 || cpu < r->cpu) r->seconds = seconds, r->cpu = cpu;
    r->steps = dt_world_step_index(world);
    dt_trace_output_close(trace);
    dt_world_destroy(world);
    dt_scene_free(&scene);
    if (rc && err->code == DT_ERR_NUMERIC) {
        r->failed = true;
        snprintf(r->status, sizeof r->status, "%s", err->message);
        return 0;
    }
    snprintf(r->status, sizeof r->status, "completed");
    return rc;
}

/* ---- the settings -------------------------------------------------------- */

static int add(study *st, setting s, dt_error *err)
{
    for (int k = 0; k < st->count; k++) {
        const setting *t = &st->results[k].s;
        if (t->dt == s.dt && t->integrator == s.integrator && t->skin == s.skin && t->tracing == s.tracing) return 0;
    }
    if (st->count == MAX_SETTINGS)
        return dt_fail(err, DT_ERR_INPUT, "demtrace tradeoff: more than %d settings; give shorter lists",
                       MAX_SETTINGS);
    st->results[st->count++] = (result){.s = s};
    return 0;
}

/* Each axis with its default filled in, the scene's own value first. */
typedef struct axes {
    double dt[DT_TRADEOFF_MAX_VALUES + 1];
    int dt_count;
    dt_integrator_kind integrator[DT_INTEGRATOR_COUNT + 1];
    int integrator_count;
    double skin[DT_TRADEOFF_MAX_VALUES + 1];
    int skin_count;
    dt_tracing tracing[DT_TRACING_COUNT + 1];
    int tracing_count;
} axes;

static axes axes_of(const study *st)
{
    const dt_tradeoff_options *o = st->o;
    const dt_scene *b = &st->base;
    static const double default_fractions[] = {0.05, 0.1, 0.2, 0.3, 0.5};
    static const double default_skin_factors[] = {0.5, 2.0};
    axes a = {.dt = {b->time_step}, .dt_count = 1, .integrator = {b->integrator}, .integrator_count = 1,
              .skin = {b->skin}, .skin_count = 1, .tracing = {DT_TRACING_NONE}, .tracing_count = 1};
    int nf = o->dt_fraction_count ? o->dt_fraction_count : 5;
    for (int k = 0; k < nf; k++)
        a.dt[a.dt_count++] = st->rayleigh * (o->dt_fraction_count ? o->dt_fractions[k] : default_fractions[k]);
    for (int k = 0; k < (o->integrator_count ? o->integrator_count : DT_INTEGRATOR_COUNT); k++)
        a.integrator[a.integrator_count++] = o->integrator_count ? o->integrators[k] : (dt_integrator_kind)k;
    if (o->skin_count)
        for (int k = 0; k < o->skin_count; k++) a.skin[a.skin_count++] = o->skins[k];
    else
        for (int k = 0; k < 2; k++) a.skin[a.skin_count++] = b->skin * default_skin_factors[k];
    for (int k = 0; k < (o->tracing_count ? o->tracing_count : DT_TRACING_COUNT); k++)
        a.tracing[a.tracing_count++] = o->tracing_count ? o->tracing[k] : (dt_tracing)k;
    return a;
}

/* How many values axis `v` (AXIS_DT ... AXIS_TRACING) takes. */
static int axis_count(const axes *a, axis v)
{
    switch (v) {
    case AXIS_DT: return a->dt_count;
    case AXIS_INTEGRATOR: return a->integrator_count;
    case AXIS_SKIN: return a->skin_count;
    case AXIS_TRACING: return a->tracing_count;
    default: return 0;
    }
}

/* `scene` with axis `v` set to its k-th value. */
static setting varied(setting scene, const axes *a, axis v, int k)
{
    setting s = scene;
    s.varied = v;
    switch (v) {
    case AXIS_DT: s.dt = a->dt[k]; break;
    case AXIS_INTEGRATOR: s.integrator = a->integrator[k]; break;
    case AXIS_SKIN: s.skin = a->skin[k]; break;
    case AXIS_TRACING: s.tracing = a->tracing[k]; break;
    default: break;
    }
    return s;
}

static int plan(study *st, dt_error *err)
{
    axes a = axes_of(st);
    setting scene = {AXIS_SCENE, a.dt[0], a.integrator[0], a.skin[0], DT_TRACING_NONE};
    int rc = add(st, scene, err);
    if (st->o->grid) {
        for (int d = 0; d < a.dt_count && rc == 0; d++)
            for (int i = 0; i < a.integrator_count && rc == 0; i++)
                for (int s = 0; s < a.skin_count && rc == 0; s++)
                    for (int t = 0; t < a.tracing_count && rc == 0; t++)
                        rc = add(st, (setting){AXIS_GRID, a.dt[d], a.integrator[i], a.skin[s], a.tracing[t]}, err);
        return rc;
    }
    /* One axis at a time, the others at the scene's values; [0] of each axis
    ** is the scene's own value, already added. */
    for (axis v = AXIS_DT; v <= AXIS_TRACING && rc == 0; v++)
        for (int k = 1; k < axis_count(&a, v) && rc == 0; k++) rc = add(st, varied(scene, &a, v, k), err);
    return rc;
}

/* The finest setting: the smallest time step at the scene's integrator and
** skin, untraced, that did not blow up; -1 when there is none. */
static int reference_of(const study *st)
{
    int best = -1;
    for (int k = 0; k < st->count; k++) {
        const result *r = &st->results[k];
        if (r->failed || r->s.integrator != st->base.integrator || r->s.skin != st->base.skin ||
            r->s.tracing != DT_TRACING_NONE)
            continue;
        if (best < 0 || r->s.dt < st->results[best].s.dt) best = k;
    }
    return best;
}

/* Relative error |x - x_ref| / |x_ref| (absolute when x_ref is 0); NaN when
** either was not measured. */
static void compute_errors(study *st, const result *ref)
{
    for (int k = 0; k < st->count; k++) {
        result *r = &st->results[k];
        for (int m = 0; m < st->f.count; m++) {
            double x = r->value[m], x0 = ref->value[m], d = fabs(x - x0);
            r->error[m] = !r->has[m] || !ref->has[m] || r->failed ? NAN : x0 != 0 ? d / fabs(x0) : d;
        }
    }
}

static double max_error(const study *st, const result *r)
{
    double worst = 0;
    for (int m = 0; m < st->f.count; m++) {
        if (isnan(r->error[m])) return NAN;
        if (r->error[m] > worst) worst = r->error[m];
    }
    return worst;
}

/* ---- the report ---------------------------------------------------------- */

static void print_error(FILE *f, double e, int width)
{
    if (isnan(e)) fprintf(f, " %-*s", width, "n/a");
    else fprintf(f, " %-*.3g", width, e);
}

/* A row's columns before the measures (those print_header names first): the
** setting and its cost, the speed-up against `ref`. */
static void print_setting(FILE *f, const study *st, const result *r, int index, const result *ref)
{
    fprintf(f, "  %-3d %-10s %-8.4g %-11.4g %-17s %-9.3g %-14s", index + 1, axis_names[r->s.varied],
            r->s.dt / st->rayleigh, r->s.dt, dt_integrator_name(r->s.integrator), r->s.skin,
            dt_tracing_name(r->s.tracing));
    fprintf(f, " %-9llu %-9.4g %-9.4g %-8.3g", (unsigned long long)r->steps, r->seconds, r->cpu,
            ref->cpu / r->cpu);
}

static void print_header(FILE *f, const study *st, const char *last)
{
    fprintf(f, "  %-3s %-10s %-8s %-11s %-17s %-9s %-14s %-9s %-9s %-9s %-8s", "#", "varied", "dt/R", "dt s",
            "integrator", "skin m", "tracing", "steps", "wall s", "cpu s", "speed-up");
    for (int m = 0; m < st->f.count; m++) fprintf(f, " %-18s", st->f.measures[m].name);
    fprintf(f, " %s\n", last);
}

/* The coarsest time step of the time-step axis within `tolerance` of the
** reference on every measure. */
static void print_coarsest(FILE *f, const study *st, double tolerance)
{
    const result *best = NULL;
    for (int k = 0; k < st->count; k++) {
        const result *r = &st->results[k];
        if (r->s.integrator != st->base.integrator || r->s.skin != st->base.skin || r->s.tracing != DT_TRACING_NONE)
            continue;
        double e = max_error(st, r);
        if (!isnan(e) && e <= tolerance && (!best || r->s.dt > best->s.dt)) best = r;
    }
    if (best)
        fprintf(f, "  within %g%%: dt %.4g s (%.3g of the Rayleigh step), speed-up %.3g over the reference\n",
                100 * tolerance, best->s.dt, best->s.dt / st->rayleigh,
                st->results[reference_of(st)].cpu / best->cpu);
    else fprintf(f, "  within %g%%: no time step of the study\n", 100 * tolerance);
}

static char *write_report(const study *st, int ref_index)
{
    const result *ref = &st->results[ref_index];
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    if (!f) return NULL;
    const dt_scene *b = &st->base;
    int repeat = st->o->repeat > 0 ? st->o->repeat : 1;
    fprintf(f, "tradeoff of %s%s%s: %d settings%s, each run %d time%s (times: the fastest; 1 thread, "
               "deterministic) into %s\n",
            b->name, b->case_name[0] ? " / " : "", b->case_name, st->count, st->o->grid ? " (every combination)" : "",
            repeat, repeat == 1 ? "" : "s", st->o->trace_path);
    fprintf(f, "Rayleigh time step R = %.6g s; the scene: dt %.6g s (%.4g R), %s, skin %.6g m\n", st->rayleigh,
            b->time_step, b->time_step / st->rayleigh, dt_integrator_name(b->integrator), b->skin);
    fprintf(f, "KPIs (%s):\n", st->f.name);
    static const char *const how[] = {"the peak of", "the time with", "the last sample of", "the final KPI"};
    for (int m = 0; m < st->f.count; m++) {
        const measure_def *d = &st->f.measures[m];
        fprintf(f, "  %-18s %-7s %s %s%s = %.9g\n", d->name, d->unit[0] ? d->unit : "-", how[d->how], d->source,
                d->how == REDUCE_TIME_POSITIVE ? " > 0" : "", ref->value[m]);
    }
    fprintf(f, "reference: run #%d, the finest time step at the scene's integrator and skin, untraced (values "
               "above)\n",
            ref_index + 1);
    fprintf(f, "\nrelative error |x - x_ref| / |x_ref| against #%d; wall and CPU time of the run loop; "
               "speed-up = reference CPU time / CPU time:\n",
            ref_index + 1);
    print_header(f, st, "max error");
    for (int k = 0; k < st->count; k++) {
        const result *r = &st->results[k];
        print_setting(f, st, r, k, ref);
        for (int m = 0; m < st->f.count; m++) print_error(f, r->error[m], 18);
        if (r->failed) fprintf(f, " failed: %s\n", r->status);
        else {
            print_error(f, max_error(st, r), 0);
            fputc('\n', f);
        }
    }
    fprintf(f, "\nvalues:\n");
    print_header(f, st, "");
    for (int k = 0; k < st->count; k++) {
        const result *r = &st->results[k];
        print_setting(f, st, r, k, ref);
        for (int m = 0; m < st->f.count; m++) {
            if (r->has[m] && !r->failed) fprintf(f, " %-18.9g", r->value[m]);
            else fprintf(f, " %-18s", "n/a");
        }
        fputc('\n', f);
    }
    fprintf(f, "\ncoarsest time step at the scene's integrator and skin:\n");
    print_coarsest(f, st, 0.01);
    print_coarsest(f, st, 0.05);
    fclose(f);
    return text;
}

/* ---- the study ----------------------------------------------------------- */

static int check_options(const dt_tradeoff_options *o, dt_error *err)
{
    for (int k = 0; k < o->dt_fraction_count; k++)
        if (!(o->dt_fractions[k] > 0 && o->dt_fractions[k] <= 1))
            return dt_fail(err, DT_ERR_INPUT, "demtrace tradeoff: time step fraction %g: expected a number in "
                           "(0, 1] of the Rayleigh time step", o->dt_fractions[k]);
    for (int k = 0; k < o->skin_count; k++)
        if (!(o->skins[k] > 0))
            return dt_fail(err, DT_ERR_INPUT, "demtrace tradeoff: skin %g: expected a length > 0 in m", o->skins[k]);
    return 0;
}

/* The study's trace exists before the first run: traced runs are added to
** it and the report is stored in it even when no run is traced. */
static int create_trace(const dt_tradeoff_options *o, dt_error *err)
{
    dt_trace_output *trace = dt_trace_output_open(o->trace_path, NULL, o->force, err);
    if (!trace) return -1;
    dt_trace_output_close(trace);
    return 0;
}

static int measure_rayleigh(study *st, dt_error *err)
{
    dt_run_options options = {.threads = 1, .nondeterministic = false};
    dt_world *world = dt_world_create(&st->base, &options, err);
    if (!world) return -1;
    st->rayleigh = dt_world_rayleigh_time_step(world);
    dt_world_destroy(world);
    return 0;
}

int dt_tradeoff(const dt_tradeoff_options *o, FILE *report, dt_error *err)
{
    study st = {.o = o};
    if (check_options(o, err)) return -1;
    dt_scene_init(&st.base);
    int rc = dt_scene_load(o->scene_path, o->overrides, o->override_count, o->case_name, &st.base, err);
    if (rc == 0 && st.base.particle_count == 0)
        rc = dt_fail(err, DT_ERR_INPUT, "%s: expected particles to measure, got none", o->scene_path);
    if (rc == 0) {
        st.f = choose_family(&st.base, st.fallback);
        if (st.f.count == 0)
            rc = dt_fail(err, DT_ERR_INPUT, "%s: output.kpis: expected KPIs to compare, got none", o->scene_path);
    }
    if (rc == 0) rc = measure_rayleigh(&st, err);
    if (rc == 0) {
        st.results = calloc(MAX_SETTINGS, sizeof *st.results);
        rc = st.results ? plan(&st, err) : dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    }
    if (rc == 0) rc = create_trace(o, err);
    /* Runs are deterministic: repetitions give the same values, and the
    ** shortest wall time is the one least disturbed by the rest of the
    ** machine. */
    for (int k = 0; k < st.count && rc == 0; k++)
        for (int rep = 0; rep < (o->repeat > 0 ? o->repeat : 1) && rc == 0; rep++) {
            result *r = &st.results[k];
            memset(r->has, 0, sizeof r->has);
            rc = run_setting(&st, r, err);
        }
    int ref = rc == 0 ? reference_of(&st) : -1;
    if (rc == 0 && ref < 0)
        rc = dt_fail(err, DT_ERR_NUMERIC, "demtrace tradeoff: every run at the scene's integrator and skin blew up; "
                     "there is no reference to compare with");
    char *text = NULL;
    if (rc == 0) {
        compute_errors(&st, &st.results[ref]);
        text = write_report(&st, ref);
        if (!text) rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory for the tradeoff report");
    }
    if (rc == 0) {
        fputs(text, report);
        rc = dt_trace_store_report(o->trace_path, "tradeoff", text, err);
    }
    free(text);
    free(st.results);
    dt_scene_free(&st.base);
    return rc;
}
