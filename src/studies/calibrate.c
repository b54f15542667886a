/*
** The calibration study (see include/demtrace/calibrate.h and
** docs/calibrate.md).
**
** The search spends its expensive runs where a cheap model says to:
**   1. the coarse stage runs a grid over the parameters' ranges on the
**      coarse variant of the scene and fits, per target KPI, a quadratic
**      response surface in the normalized parameters;
**   2. the fine stage minimizes the objective of that surface plus a
**      correction per KPI (0 at first), runs the real scene there, and
**      fits each correction to the differences between the fine runs and
**      the surface at their points: their mean while there are fewer fine
**      runs than parameters + 1, then a plane in the parameters, since a
**      reduced box's trend is seldom the real scene's to the letter; it
**      stops after its run budget, when the next point would repeat one
**      already run, or when a run's objective is within the targets'
**      scheduling noise.
**      With a spacing (the study's fine.spacing), no fine run is placed
**      nearer than it to another, or to the line or plane of those before,
**      since nearer runs differ by their noise more than by their
**      parameters, until the fine runs spread in every direction and
**      determine a plane per KPI; from then on that plane alone is the model: the full
**      runs are trusted over the reduced box, whose curvature can hold the
**      search at its own minimum.
** The objective is J = sum over targets of w ((y - target) / tolerance)^2;
** its noise floor is the same sum with the KPIs' scheduling noise in
** place of the residuals: below it no run can be told from another.
**
** Runs are named by a label (the study file's name, the stage, the run's
** number and its parameter values) recorded as their command line. Run
** again on its trace, the study takes every run it finds there under the
** same label and scene, resumes one that was interrupted, and so makes
** the same decisions from the same values: a study of runs of an hour can
** be stopped and continued.
*/
#include "demtrace/calibrate.h"
#include "common/clock.h"
#include "demtrace/run.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"
#include "studies/calibration_study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#define MAX_RUNS (DT_STUDY_MAX_COARSE + DT_STUDY_MAX_FINE)
#define MAX_OVERRIDES (3 * DT_STUDY_MAX_SETS + DT_SURFACE_MAX_DIMS * DT_STUDY_MAX_PATHS)

typedef enum stage { COARSE, FINE } stage;
static const char *const stage_names[] = {"coarse", "fine"};

typedef struct study_run {
    stage stage;
    int number;                          /* within its stage, from 1 */
    double unit[DT_SURFACE_MAX_DIMS];    /* the parameters mapped to [0, 1] */
    double value[DT_SURFACE_MAX_DIMS];
    int64_t id;
    char how[16];                        /* "ran", "from trace", "resumed" */
    char status[96];
    double seconds;                      /* wall time of the run, s; NaN when not known */
    double kpi[DT_STUDY_MAX_TARGETS];    /* as compared with the targets; NaN: not measured */
    double objective;                    /* INFINITY when a KPI is missing */
    double predicted;                    /* the model's objective there (fine runs) */
    char model[40];                      /* the model that placed it (fine runs) */
} study_run;

typedef struct calibration {
    const dt_calibrate_options *o;
    dt_study study;
    study_run runs[MAX_RUNS];
    int run_count;
    bool trace_exists;                   /* false until the first run creates it */
    /* The trace read-only, opened and checked once (a study's trace of
    ** full runs is large, and each open checks its pages); the runs write
    ** through connections of their own, and WAL shows each statement here
    ** the last commit. NULL until first read. */
    dt_trace *reader;
    dt_surface surface[DT_STUDY_MAX_TARGETS];
    dt_surface correction[DT_STUDY_MAX_TARGETS]; /* fine minus surface, fitted to the fine runs */
    dt_surface fine_plane[DT_STUDY_MAX_TARGETS]; /* the fine runs' KPIs alone (with a spacing) */
    bool trusted;                        /* fine_plane is the model: the fine runs determine it */
    char stopped[160];                   /* why the fine stage ended */
} calibration;

/* ---- the objective ----------------------------------------------------- */

static double objective_of(const dt_study *s, const double *kpi)
{
    double j = 0;
    for (int t = 0; t < s->target_count; t++) {
        const dt_study_target *g = &s->targets[t];
        if (!isfinite(kpi[t])) return INFINITY;
        double r = (kpi[t] - g->value) / g->tolerance;
        j += g->weight * r * r;
    }
    return j;
}

/* The objective a run with only scheduling noise would show; 0 when a
** target gives no noise (then there is no floor to stop at). */
static double noise_floor(const dt_study *s)
{
    double j = 0;
    for (int t = 0; t < s->target_count; t++) {
        const dt_study_target *g = &s->targets[t];
        if (g->noise <= 0) return 0;
        j += g->weight * (g->noise / g->tolerance) * (g->noise / g->tolerance);
    }
    return j;
}

static double predicted_objective(const calibration *c, const double *unit)
{
    double kpi[DT_STUDY_MAX_TARGETS];
    for (int t = 0; t < c->study.target_count; t++)
        kpi[t] = c->trusted ? dt_surface_value(&c->fine_plane[t], unit)
                            : dt_surface_value(&c->surface[t], unit) + dt_surface_value(&c->correction[t], unit);
    return objective_of(&c->study, kpi);
}

/* The fine run nearest to `unit` in the normalized parameters (the largest
** axis's distance); NULL before the first. */
static const study_run *nearest_fine_run(const calibration *c, const double *unit, double *distance)
{
    const study_run *nearest = NULL;
    *distance = INFINITY;
    for (int k = 0; k < c->run_count; k++) {
        if (c->runs[k].stage != FINE) continue;
        double d = 0;
        for (int p = 0; p < c->study.parameter_count; p++) d = fmax(d, fabs(c->runs[k].unit[p] - unit[p]));
        if (d < *distance) {
            *distance = d;
            nearest = &c->runs[k];
        }
    }
    return nearest;
}

/* Where the fine runs lie: their count, mean, and the directions in which
** they do not yet spread (unit vectors). */
typedef struct fine_spread {
    int runs, flat_count;
    double mean[DT_SURFACE_MAX_DIMS];
    double flat[DT_SURFACE_MAX_DIMS][DT_SURFACE_MAX_DIMS];
} fine_spread;

/* Eigenvalues and eigenvectors (columns of v) of the symmetric a, by
** Jacobi rotations: a is at most 3 x 3, so a few sweeps reach rounding. */
static void symmetric_eigen(int n, double a[DT_SURFACE_MAX_DIMS][DT_SURFACE_MAX_DIMS], double *values,
                            double v[DT_SURFACE_MAX_DIMS][DT_SURFACE_MAX_DIMS])
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) v[i][j] = i == j;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) off += a[p][q] * a[p][q];
        if (off < 1e-30) break;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) {
                if (a[p][q] == 0) continue;
                double theta = 0.5 * atan2(2 * a[p][q], a[q][q] - a[p][p]);
                double cs = cos(theta), sn = sin(theta);
                for (int k = 0; k < n; k++) {  /* a = a G, then G^T a */
                    double kp = a[k][p], kq = a[k][q];
                    a[k][p] = cs * kp - sn * kq;
                    a[k][q] = sn * kp + cs * kq;
                }
                for (int k = 0; k < n; k++) {
                    double pk = a[p][k], qk = a[q][k];
                    a[p][k] = cs * pk - sn * qk;
                    a[q][k] = sn * pk + cs * qk;
                }
                for (int k = 0; k < n; k++) {
                    double kp = v[k][p], kq = v[k][q];
                    v[k][p] = cs * kp - sn * kq;
                    v[k][q] = sn * kp + cs * kq;
                }
            }
    }
    for (int i = 0; i < n; i++) values[i] = a[i][i];
}

/* A direction is flat when the fine runs' variance along it is below
** (spacing / 5)^2: runs placed the spacing apart on a simplex have at least
** (spacing / 4)^2 along every direction (P = 3; more for P = 1, 2), so
** below it they lie near a line or a plane, along which a fitted plane's
** slope is the noise's. */
static fine_spread spread_of_fine_runs(const calibration *c)
{
    int dims = c->study.parameter_count;
    fine_spread s = {0};
    for (int k = 0; k < c->run_count; k++)
        if (c->runs[k].stage == FINE) {
            for (int d = 0; d < dims; d++) s.mean[d] += c->runs[k].unit[d];
            s.runs++;
        }
    if (s.runs == 0) return s;
    for (int d = 0; d < dims; d++) s.mean[d] /= s.runs;
    double cov[DT_SURFACE_MAX_DIMS][DT_SURFACE_MAX_DIMS] = {{0}};
    for (int k = 0; k < c->run_count; k++)
        if (c->runs[k].stage == FINE)
            for (int i = 0; i < dims; i++)
                for (int j = 0; j < dims; j++)
                    cov[i][j] += (c->runs[k].unit[i] - s.mean[i]) * (c->runs[k].unit[j] - s.mean[j]) / s.runs;
    double values[DT_SURFACE_MAX_DIMS], vectors[DT_SURFACE_MAX_DIMS][DT_SURFACE_MAX_DIMS];
    symmetric_eigen(dims, cov, values, vectors);
    double least = c->study.fine_spacing / 5;
    for (int e = 0; e < dims; e++)
        if (values[e] < least * least) {
            for (int d = 0; d < dims; d++) s.flat[s.flat_count][d] = vectors[d][e];
            s.flat_count++;
        }
    return s;
}

/* Whether a run at `unit` would be too near the fine runs: nearer than the
** spacing to one of them, or, while they do not spread in every
** direction, nearer than the spacing to the line or plane they lie on
** (its distance along their flat directions). */
static bool too_near(const calibration *c, const fine_spread *s, const double *unit)
{
    double spacing = c->study.fine_spacing, distance;
    if (s->runs == 0) return false;
    if (nearest_fine_run(c, unit, &distance) && distance < spacing) return true;
    double off = 0;
    for (int f = 0; f < s->flat_count; f++) {
        double along = 0;
        for (int d = 0; d < c->study.parameter_count; d++) along += (unit[d] - s->mean[d]) * s->flat[f][d];
        off += along * along;
    }
    return s->flat_count > 0 && off < spacing * spacing;
}

/* The model's minimum on a grid over the unit box (2001, 201 or 51 points
** per axis for 1, 2 or 3 parameters: a resolution far below any
** parameter's noise, at a cost of microseconds), among the points not
** too near the fine runs of `spread` (NULL: all points); INFINITY when no
** point is (best then the box's first corner). */
static double surface_minimum(const calibration *c, const fine_spread *spread, double *best)
{
    int dims = c->study.parameter_count;
    int per_axis = dims == 1 ? 2001 : dims == 2 ? 201 : 51;
    long total = 1;
    for (int d = 0; d < dims; d++) total *= per_axis;
    double lowest = INFINITY;
    for (int d = 0; d < dims; d++) best[d] = 0;
    for (long k = 0; k < total; k++) {
        double unit[DT_SURFACE_MAX_DIMS];
        long rest = k;
        for (int d = 0; d < dims; d++, rest /= per_axis) unit[d] = (double)(rest % per_axis) / (per_axis - 1);
        if (spread && too_near(c, spread, unit)) continue;
        double j = predicted_objective(c, unit);
        if (j < lowest) {
            lowest = j;
            memcpy(best, unit, sizeof(double) * (size_t)dims);
        }
    }
    return lowest;
}

/* ---- one run --------------------------------------------------------------- */

static void label_of(const calibration *c, const study_run *r, char *out, size_t size)
{
    int n = snprintf(out, size, "demtrace calibrate %s: %s run %d:", c->study.file_name, stage_names[r->stage],
                     r->number);
    for (int p = 0; p < c->study.parameter_count && n > 0 && (size_t)n < size; p++)
        n += snprintf(out + n, size - (size_t)n, " %s=%.17g", c->study.parameters[p].name, r->value[p]);
}

static void add_sets(const dt_study_sets *sets, const char *origin, dt_override *out, int *count)
{
    for (int k = 0; k < sets->count; k++) out[(*count)++] = (dt_override){sets->path[k], sets->value[k], origin};
}

static int load_scene(const calibration *c, const study_run *r, dt_scene *scene, dt_error *err)
{
    const dt_study *s = &c->study;
    dt_override overrides[MAX_OVERRIDES];
    char values[DT_SURFACE_MAX_DIMS][32], origin[DT_STUDY_TEXT + 16];
    snprintf(origin, sizeof origin, "the study file %s", s->file_name);
    int count = 0;
    add_sets(&s->common, origin, overrides, &count);
    add_sets(r->stage == COARSE ? &s->coarse_sets : &s->fine_sets, origin, overrides, &count);
    for (int p = 0; p < s->parameter_count; p++) {
        snprintf(values[p], sizeof values[p], "%.17g", r->value[p]);
        for (int k = 0; k < s->parameters[p].path_count; k++)
            overrides[count++] = (dt_override){s->parameters[p].paths[k], values[p], origin};
    }
    dt_scene_init(scene);
    return dt_scene_load(s->scene_path, overrides, count, NULL, scene, err);
}

static double particle_mass(const dt_scene *scene)
{
    double total = 0;
    for (int k = 0; k < scene->particle_count; k++) {
        const dt_particle_def *p = &scene->particles[k];
        total += dt_sphere_mass(scene->materials[p->material].density, p->radius);
    }
    return total;
}

/* Seconds between two of the trace's ISO 8601 UTC times; NaN if unreadable. */
static double seconds_between(const char *start, const char *end)
{
    struct tm a = {0}, b = {0};
    if (!start || !end ||
        sscanf(start, "%d-%d-%dT%d:%d:%d", &a.tm_year, &a.tm_mon, &a.tm_mday, &a.tm_hour, &a.tm_min, &a.tm_sec) != 6 ||
        sscanf(end, "%d-%d-%dT%d:%d:%d", &b.tm_year, &b.tm_mon, &b.tm_mday, &b.tm_hour, &b.tm_min, &b.tm_sec) != 6)
        return NAN;
    a.tm_year -= 1900, b.tm_year -= 1900, a.tm_mon -= 1, b.tm_mon -= 1;
    return difftime(timegm(&b), timegm(&a));
}

static dt_trace *reader_of(calibration *c, dt_error *err)
{
    if (!c->reader) c->reader = dt_trace_open(c->o->trace_path, err);
    return c->reader;
}

/* The trace's run under this label: 1 found (info filled), 0 none, -1 error
** (also when the label's run was made from another scene: the study file
** or its scene changed under its trace in more than the description). */
static int find_run(calibration *c, const char *label, const dt_scene *scene, dt_trace_run_info *info,
                    dt_error *err)
{
    if (!c->trace_exists) return 0;
    dt_trace *trace = reader_of(c, err);
    int64_t id;
    int found = trace ? dt_trace_find_run_by_command(trace, label, &id, err) : -1;
    if (found <= 0 || dt_trace_run_info_read(trace, id, info, err)) return found <= 0 ? found : -1;
    if (!dt_scene_texts_same_run(info->scene_text, scene->canonical_text)) {
        dt_trace_run_info_free(info);
        return dt_fail(err, DT_ERR_INPUT,
                       "%s: run %lld (\"%s\") was made from another scene than the study file gives "
                       "now; run the study with --force to start again, or with another --trace",
                       c->o->trace_path, (long long)id, label);
    }
    return 1;
}

static int run_new(calibration *c, study_run *r, const dt_scene *scene, const char *label, dt_error *err)
{
    dt_run_options options = {.threads = c->o->threads};
    dt_world *world = dt_world_create(scene, &options, err);
    if (!world) return -1;
    dt_trace_options trace_options = dt_default_trace_options();
    trace_options.snapshot_every = c->o->snapshot_every;
    dt_trace_output *trace = c->trace_exists
                                 ? dt_trace_output_open_study(c->o->trace_path, &trace_options, err)
                                 : dt_trace_output_open(c->o->trace_path, &trace_options, c->o->force, err);
    if (!trace) {
        dt_world_destroy(world);
        return -1;
    }
    c->trace_exists = true;
    dt_output out = dt_trace_output_make(trace);
    dt_run_identity id = {.scene = scene, .options = options, .command_line = label};
    dt_run_control control = {.quiet = true};
    double started = dt_monotonic_seconds();
    int rc = dt_run_world(world, &id, &out, &control, err);
    r->seconds = dt_monotonic_seconds() - started;
    r->id = dt_trace_output_run(trace);
    dt_trace_output_close(trace);
    dt_world_destroy(world);
    snprintf(r->how, sizeof r->how, "ran");
    /* a run the validity checks stopped is a finding at this point, not the
    ** study's failure: its status says why, and its missing KPIs make its
    ** objective infinite */
    if (rc && err->code != DT_ERR_NUMERIC) return -1;
    if (rc) {
        snprintf(r->status, sizeof r->status, "failed: %.80s", err->message);
        *err = (dt_error){0};
    } else
        snprintf(r->status, sizeof r->status, "completed");
    return 0;
}

/* The run's value of a KPI: its final KPI, else its series' last sample. */
static double read_kpi(dt_trace *trace, int64_t run, const char *name, dt_error *err)
{
    double value;
    int found = dt_trace_read_kpi_final(trace, run, name, &value, NULL, err);
    if (found > 0) return value;
    if (found < 0) return NAN;
    dt_kpi_sample *series = NULL;
    size_t count = 0;
    value = NAN;
    if (dt_trace_read_kpi_series(trace, run, name, &series, &count, err) == 0 && count > 0)
        value = series[count - 1].value;
    free(series);
    return value;
}

static int measure(calibration *c, study_run *r, const dt_scene *scene, dt_error *err)
{
    dt_trace *trace = reader_of(c, err);
    if (!trace) return -1;
    double mass = particle_mass(scene);
    for (int t = 0; t < c->study.target_count; t++) {
        const dt_study_target *g = &c->study.targets[t];
        double v = read_kpi(trace, r->id, g->kpi, err);
        if (err->code) break;
        r->kpi[t] = g->of_total_mass > 0 ? v / mass * g->of_total_mass : v;
    }
    if (err->code) return -1;
    r->objective = objective_of(&c->study, r->kpi);
    return 0;
}

static int perform(calibration *c, study_run *r, dt_error *err)
{
    dt_scene scene;
    char label[512];
    label_of(c, r, label, sizeof label);
    if (load_scene(c, r, &scene, err)) {
        dt_scene_free(&scene);
        return -1;
    }
    if (c->o->progress) fprintf(c->o->progress, "%s (%d particles) ...\n", label, scene.particle_count);
    dt_trace_run_info info;
    int rc = find_run(c, label, &scene, &info, err);
    if (rc == 1) {
        r->id = info.id;
        bool interrupted = strcmp(info.status, "running") == 0 || strcmp(info.status, "interrupted") == 0;
        /* Without the trace's own wall time (a build before it was
        ** recorded), start to end is the run's for a run one process made;
        ** for a resumed one it would count the time between its processes,
        ** and a resumption's clock has only its share: unknown (NaN). */
        r->seconds = info.resumed || interrupted ? NAN : seconds_between(info.started_utc, info.ended_utc);
        rc = 0;
        snprintf(r->how, sizeof r->how, "from trace");
        if (interrupted) {
            /* the run's info as its resumption ends it: the status it
            ** reached and the wall time with the resumption's share */
            dt_trace_run_info_free(&info);
            dt_resume_options resume = {.quiet = true};
            uint64_t from;
            rc = dt_run_resume(c->o->trace_path, r->id, &resume, &from, err);
            snprintf(r->how, sizeof r->how, "resumed");
            dt_trace *trace = rc == 0 ? reader_of(c, err) : NULL;
            if (rc == 0) rc = trace && dt_trace_run_info_read(trace, r->id, &info, err) == 0 ? 0 : -1;
        }
        if (rc == 0) {
            snprintf(r->status, sizeof r->status, "%s", info.status);
            /* the trace's own wall time, when it has one, is the run's
            ** cost over every process that ran it */
            if (info.wall_milliseconds >= 0) r->seconds = 1e-3 * (double)info.wall_milliseconds;
            dt_trace_run_info_free(&info);
        }
    } else if (rc == 0)
        rc = run_new(c, r, &scene, label, err);
    if (rc == 0) rc = measure(c, r, &scene, err);
    dt_scene_free(&scene);
    if (rc == 0 && c->o->progress) {
        char wall[32] = "wall time not recorded";
        if (!isnan(r->seconds)) snprintf(wall, sizeof wall, "%.1f s", r->seconds);
        fprintf(c->o->progress, "  run %lld %s, %s, %s: objective %.4g\n", (long long)r->id, r->how, r->status,
                wall, r->objective);
    }
    return rc;
}

static void set_values(const dt_study *s, study_run *r)
{
    for (int p = 0; p < s->parameter_count; p++)
        r->value[p] = s->parameters[p].min + r->unit[p] * (s->parameters[p].max - s->parameters[p].min);
}

/* ---- the stages ------------------------------------------------------------- */

static int coarse_stage(calibration *c, dt_error *err)
{
    const dt_study *s = &c->study;
    int dims = s->parameter_count, points = s->coarse_points, total = 1;
    for (int d = 0; d < dims; d++) total *= points;
    for (int k = 0; k < total; k++) {
        study_run *r = &c->runs[c->run_count++];
        *r = (study_run){.stage = COARSE, .number = k + 1, .predicted = NAN};
        for (int d = 0, rest = k; d < dims; d++, rest /= points) r->unit[d] = (double)(rest % points) / (points - 1);
        set_values(s, r);
        if (perform(c, r, err)) return -1;
    }
    for (int t = 0; t < s->target_count; t++) {
        double p[DT_STUDY_MAX_COARSE * DT_SURFACE_MAX_DIMS], y[DT_STUDY_MAX_COARSE];
        int n = 0;
        for (int k = 0; k < c->run_count; k++) {
            if (!isfinite(c->runs[k].kpi[t])) continue;
            memcpy(p + (size_t)n * dims, c->runs[k].unit, sizeof(double) * (size_t)dims);
            y[n++] = c->runs[k].kpi[t];
        }
        c->correction[t] = (dt_surface){.dims = dims, .order = 0, .terms = 1};
        if (dt_surface_fit(&c->surface[t], dims, 2, p, y, n))
            return dt_fail(err, DT_ERR_INPUT,
                           "%s: the coarse stage measured %s in %d of its %d runs: too few, or too few distinct "
                           "points, for a quadratic in %d parameter%s (%d terms)", s->file_name, s->targets[t].kpi,
                           n, c->run_count, dims, dims == 1 ? "" : "s", dt_surface_terms(dims, 2));
    }
    return 0;
}

static void update_models(calibration *c)
{
    int dims = c->study.parameter_count;
    bool planes = c->study.fine_spacing > 0;
    for (int t = 0; t < c->study.target_count; t++) {
        double p[DT_STUDY_MAX_FINE * DT_SURFACE_MAX_DIMS], d[DT_STUDY_MAX_FINE], y[DT_STUDY_MAX_FINE];
        int n = 0;
        for (int k = 0; k < c->run_count; k++) {
            const study_run *r = &c->runs[k];
            if (r->stage != FINE || !isfinite(r->kpi[t])) continue;
            memcpy(p + (size_t)n * dims, r->unit, sizeof(double) * (size_t)dims);
            y[n] = r->kpi[t];
            d[n++] = r->kpi[t] - dt_surface_value(&c->surface[t], r->unit);
        }
        /* a plane once the runs determine one, else their mean (0 without any) */
        if (n < dims + 1 || dt_surface_fit(&c->correction[t], dims, 1, p, d, n))
            if (n == 0 || dt_surface_fit(&c->correction[t], dims, 0, p, d, n))
                c->correction[t] = (dt_surface){.dims = dims, .order = 0, .terms = 1};
        if (planes && (n < dims + 1 || dt_surface_fit(&c->fine_plane[t], dims, 1, p, y, n))) planes = false;
    }
    /* a plane through runs on a line has the noise's slope across it */
    c->trusted = planes && spread_of_fine_runs(c).flat_count == 0;
}

/* What places the next fine run after `made` of them, for the report. */
static const char *model_name(const calibration *c, int made)
{
    if (c->trusted) return "fine runs' plane";
    if (made == 0) return "surface";
    for (int t = 0; t < c->study.target_count; t++)
        if (c->correction[t].order != 1) return "surface + level";
    return "surface + plane";
}

static int fine_stage(calibration *c, dt_error *err)
{
    double floor = noise_floor(&c->study), spacing = c->study.fine_spacing;
    snprintf(c->stopped, sizeof c->stopped, "its run budget was spent");
    for (int k = 0; k < c->study.fine_runs; k++) {
        double unit[DT_SURFACE_MAX_DIMS], distance;
        double predicted = surface_minimum(c, NULL, unit);
        bool spaced = false;
        if (spacing > 0 && !c->trusted) {
            /* the runs that are to determine the plane are kept apart, and
            ** off the line or plane of those before */
            fine_spread s = spread_of_fine_runs(c);
            if (too_near(c, &s, unit)) {
                predicted = surface_minimum(c, &s, unit);
                if (!isfinite(predicted)) {
                    snprintf(c->stopped, sizeof c->stopped, "no point of the box lies the spacing away from the "
                             "fine runs");
                    break;
                }
                spaced = true;
            }
        } else if (nearest_fine_run(c, unit, &distance) && distance < 1e-3) {
            snprintf(c->stopped, sizeof c->stopped, "the %s's minimum is a point already run",
                     c->trusted ? "fine runs' plane" : "corrected surface");
            break;
        }
        study_run *r = &c->runs[c->run_count++];
        *r = (study_run){.stage = FINE, .number = k + 1, .predicted = predicted};
        snprintf(r->model, sizeof r->model, "%s%s", model_name(c, k), spaced ? ", spaced" : "");
        memcpy(r->unit, unit, sizeof unit);
        set_values(&c->study, r);
        if (perform(c, r, err)) return -1;
        update_models(c);
        if (floor > 0 && r->objective <= floor) {
            snprintf(c->stopped, sizeof c->stopped, "a run's objective is within the scheduling noise");
            break;
        }
    }
    return 0;
}

/* ---- the report ------------------------------------------------------------- */

static void print_runs(FILE *f, const calibration *c, stage which)
{
    const dt_study *s = &c->study;
    fprintf(f, "  %-4s %-5s", "run", "id");
    for (int p = 0; p < s->parameter_count; p++) fprintf(f, " %-12.12s", s->parameters[p].name);
    for (int t = 0; t < s->target_count; t++) fprintf(f, " K%-10d", t + 1);
    fprintf(f, " %-11s", "J");
    if (which == FINE) fprintf(f, " %-11s %-24s", "J model", "model");
    fprintf(f, " %s\n", "wall s, status");
    for (int k = 0; k < c->run_count; k++) {
        const study_run *r = &c->runs[k];
        if (r->stage != which) continue;
        fprintf(f, "  %-4d %-5lld", r->number, (long long)r->id);
        for (int p = 0; p < s->parameter_count; p++) fprintf(f, " %-12.6g", r->value[p]);
        for (int t = 0; t < s->target_count; t++) fprintf(f, " %-11.5g", r->kpi[t]);
        fprintf(f, " %-11.4g", r->objective);
        if (which == FINE) fprintf(f, " %-11.4g %-24s", r->predicted, r->model);
        if (isnan(r->seconds)) fputs(" -", f);  /* its wall time is not known (perform) */
        else fprintf(f, " %.2f", r->seconds);
        fprintf(f, ", %s%s%s\n", r->status, strcmp(r->how, "ran") ? ", " : "", strcmp(r->how, "ran") ? r->how : "");
    }
}

static void print_sets(FILE *f, const char *what, const dt_study_sets *sets)
{
    fprintf(f, "  %s:", what);
    if (!sets->count) fputs(" the scene as it is", f);
    for (int k = 0; k < sets->count; k++) fprintf(f, " %s=%s", sets->path[k], sets->value[k]);
    fputc('\n', f);
}

static const study_run *best_run(const calibration *c, stage which)
{
    const study_run *best = NULL;
    for (int k = 0; k < c->run_count; k++)
        if (c->runs[k].stage == which && (!best || c->runs[k].objective < best->objective)) best = &c->runs[k];
    return best;
}

static void print_result(FILE *f, const calibration *c, const study_run *best)
{
    const dt_study *s = &c->study;
    double floor = noise_floor(s);
    fprintf(f, "\ncalibrated: %s run %d (trace run %lld), the lowest objective of its stage:\n",
            stage_names[best->stage], best->number, (long long)best->id);
    for (int p = 0; p < s->parameter_count; p++) {
        fprintf(f, "  %s = %.6g", s->parameters[p].name, best->value[p]);
        /* a best run on a bound says the objective may fall beyond the range */
        if (best->unit[p] == 0 || best->unit[p] == 1)
            fprintf(f, "  (the %s of its range: the objective may fall further beyond it)",
                    best->unit[p] == 0 ? "bottom" : "top");
        fputc('\n', f);
    }
    fprintf(f, "  %-3s %-40s %-12s %-12s %-12s %-10s %s\n", "", "KPI", "measured", "target", "residual",
            "/tolerance", "/noise");
    for (int t = 0; t < s->target_count; t++) {
        const dt_study_target *g = &s->targets[t];
        double residual = best->kpi[t] - g->value;
        fprintf(f, "  K%-2d %-40s %-12.6g %-12.6g %-+12.4g %-+10.3g ", t + 1, g->kpi, best->kpi[t], g->value,
                residual, residual / g->tolerance);
        if (g->noise > 0) fprintf(f, "%+.3g\n", residual / g->noise);
        else fputs("(no noise given)\n", f);
    }
    fprintf(f, "  objective J = %.4g; ", best->objective);
    if (floor > 0)
        fprintf(f, "noise floor %.4g: %s\n", floor,
                best->objective <= floor ? "the residuals are within what scheduling alone moves"
                                         : "the residuals exceed what scheduling alone moves");
    else
        fputs("no noise floor (a target gives no noise)\n", f);
    fputs("  as overrides:", f);
    for (int p = 0; p < s->parameter_count; p++)
        for (int k = 0; k < s->parameters[p].path_count; k++)
            fprintf(f, " --set '%s=%.6g'", s->parameters[p].paths[k], best->value[p]);
    fputc('\n', f);
}

static char *write_report(const calibration *c)
{
    const dt_study *s = &c->study;
    char *text = NULL;
    size_t size = 0;
    FILE *f = open_memstream(&text, &size);
    if (!f) return NULL;
    fprintf(f, "calibration %s: scene %s, %d parameter%s, %d target%s; runs in %s\n", s->file_name, s->scene_path,
            s->parameter_count, s->parameter_count == 1 ? "" : "s", s->target_count, s->target_count == 1 ? "" : "s",
            c->o->trace_path);
    print_sets(f, "every run", &s->common);
    print_sets(f, "coarse runs", &s->coarse_sets);
    print_sets(f, "fine runs", &s->fine_sets);
    fputs("\nparameters:\n", f);
    for (int p = 0; p < s->parameter_count; p++) {
        fprintf(f, "  %s in [%.6g, %.6g], sets", s->parameters[p].name, s->parameters[p].min, s->parameters[p].max);
        for (int k = 0; k < s->parameters[p].path_count; k++) fprintf(f, " %s", s->parameters[p].paths[k]);
        fputc('\n', f);
    }
    fputs("\ntargets (J = sum of weight * ((KPI - target) / tolerance)^2):\n", f);
    for (int t = 0; t < s->target_count; t++) {
        const dt_study_target *g = &s->targets[t];
        fprintf(f, "  K%-2d %-40s target %-10.6g tolerance %-8.4g weight %-6.3g", t + 1, g->kpi, g->value,
                g->tolerance, g->weight);
        if (g->noise > 0) fprintf(f, " noise %.4g", g->noise);
        if (g->of_total_mass > 0) fprintf(f, " (as a fraction of the particles' mass, times %.6g kg)", g->of_total_mass);
        fputc('\n', f);
    }
    fprintf(f, "\ncoarse stage: a grid of %d per parameter\n", s->coarse_points);
    print_runs(f, c, COARSE);
    fputs("  quadratic response surfaces, R^2 on the coarse runs:", f);
    for (int t = 0; t < s->target_count; t++) fprintf(f, " K%d %.3f", t + 1, c->surface[t].r_squared);
    fputc('\n', f);
    const study_run *best = best_run(c, FINE);
    if (best) {
        fprintf(f, "\nfine stage: at most %d runs; it stopped because %s\n", s->fine_runs, c->stopped);
        print_runs(f, c, FINE);
        fputs(c->trusted ? "  the fine runs' planes at the end (in the normalized parameters):\n"
                         : "  corrections fine - surface at the end (in the normalized parameters):\n", f);
        for (int t = 0; t < s->target_count; t++) {
            const dt_surface *k = c->trusted ? &c->fine_plane[t] : &c->correction[t];
            fprintf(f, "    K%d %+.4g", t + 1, k->coefficient[0]);
            for (int d = 0; d < (k->order ? s->parameter_count : 0); d++)
                fprintf(f, " %+.4g u(%s)", k->coefficient[1 + d], s->parameters[d].name);
            fputc('\n', f);
        }
    } else {
        best = best_run(c, COARSE);
        double unit[DT_SURFACE_MAX_DIMS];
        double j = surface_minimum(c, NULL, unit);
        fputs("\nno fine stage (--coarse-only); the surface's minimum:", f);
        for (int p = 0; p < s->parameter_count; p++)
            fprintf(f, " %s=%.6g", s->parameters[p].name,
                    s->parameters[p].min + unit[p] * (s->parameters[p].max - s->parameters[p].min));
        fprintf(f, " (J %.4g)\n", j);
    }
    print_result(f, c, best);
    fclose(f);
    return text;
}

int dt_calibrate(const dt_calibrate_options *o, FILE *report, dt_error *err)
{
    calibration *c = calloc(1, sizeof *c);
    if (!c) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    c->o = o;
    struct stat st;
    c->trace_exists = !o->force && stat(o->trace_path, &st) == 0;
    int rc = dt_study_load(o->study_path, &c->study, err);
    if (rc == 0) rc = coarse_stage(c, err);
    if (rc == 0 && !o->coarse_only) rc = fine_stage(c, err);
    char *text = NULL;
    if (rc == 0 && !(text = write_report(c))) rc = dt_fail(err, DT_ERR_INTERNAL, "out of memory for the report");
    if (rc == 0) {
        fputs(text, report);
        rc = dt_trace_store_report(o->trace_path, "calibrate", text, err);
    }
    free(text);
    dt_trace_close(c->reader);
    free(c);
    return rc;
}
