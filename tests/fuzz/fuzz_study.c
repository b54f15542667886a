/*
** Fuzzing the calibration study reader (src/studies/calibration_study.c)
** from memory: dt_study_parse reads the bytes as they are (no NUL needed,
** as dt_study_load reads a file), under a name with a folder, so that the
** scene path is resolved against it as a study file's would be.
**
** Its promises: a refusal returns -1 with a one-line message naming the
** file; a study it accepts returns 0 and keeps the bounds of
** docs/calibrate.md ("The study file"): 1 to 3 parameters, each with a name,
** 1 to 4 scene paths and min < max; 1 to 8 targets, each with a KPI and a
** tolerance > 0 (weight and noise >= 0); coarse points >= 3 and at most 125
** runs in all; 1 to 10 fine runs; a fine spacing in [0, 0.5) (0: not given);
** every "set" value's text reads back as JSON (calibrate passes it to the
** scene loader as an override).
*/
#include "fuzz.h"

#include "studies/calibration_study.h"

#include <jansson.h>
#include <math.h>
#include <stdbool.h>
#include <string.h>

#define NAME "studies/fuzz.json"

static void check_text(const char *what, const char *text, size_t capacity, bool may_be_empty)
{
    size_t n = strnlen(text, capacity);
    fuzz_require(n < capacity, "%s is not NUL-terminated in its %zu bytes", what, capacity);
    fuzz_require(may_be_empty || n > 0, "%s is empty", what);
}

static void check_sets(const char *what, const dt_study_sets *sets)
{
    fuzz_require(sets->count >= 0 && sets->count <= DT_STUDY_MAX_SETS, "%s: %d sets", what, sets->count);
    for (int k = 0; k < sets->count; k++) {
        check_text("a set's path", sets->path[k], sizeof sets->path[k], true);
        check_text("a set's value", sets->value[k], sizeof sets->value[k], false);
        json_t *value = json_loads(sets->value[k], JSON_DECODE_ANY, NULL);
        fuzz_require(value != NULL, "%s: the value of %s does not read back: %s", what, sets->path[k],
                     sets->value[k]);
        json_decref(value);
    }
}

static void check_study(const dt_study *s)
{
    fuzz_require(strcmp(s->file_name, "fuzz.json") == 0, "file_name \"%s\"", s->file_name);
    check_text("scene_path", s->scene_path, sizeof s->scene_path, false);
    fuzz_require(s->scene_path[0] == '/' || strncmp(s->scene_path, "studies/", 8) == 0,
                 "scene_path \"%s\" is not resolved against the study's folder", s->scene_path);
    check_sets("set", &s->common);
    check_sets("coarse.set", &s->coarse_sets);
    check_sets("fine.set", &s->fine_sets);

    fuzz_require(s->parameter_count >= 1 && s->parameter_count <= DT_SURFACE_MAX_DIMS, "%d parameters",
                 s->parameter_count);
    for (int p = 0; p < s->parameter_count; p++) {
        const dt_study_parameter *q = &s->parameters[p];
        check_text("a parameter's name", q->name, sizeof q->name, false);
        fuzz_require(q->path_count >= 1 && q->path_count <= DT_STUDY_MAX_PATHS, "parameter %d: %d paths", p,
                     q->path_count);
        for (int k = 0; k < q->path_count; k++) check_text("a parameter's path", q->paths[k], sizeof q->paths[k], false);
        fuzz_require(isfinite(q->min) && isfinite(q->max) && q->min < q->max && isfinite(q->max - q->min),
                     "parameter %d: min %g, max %g", p, q->min, q->max);
    }

    fuzz_require(s->target_count >= 1 && s->target_count <= DT_STUDY_MAX_TARGETS, "%d targets", s->target_count);
    for (int t = 0; t < s->target_count; t++) {
        const dt_study_target *g = &s->targets[t];
        check_text("a target's kpi", g->kpi, sizeof g->kpi, false);
        fuzz_require(isfinite(g->value), "target %d: value %g", t, g->value);
        fuzz_require(isfinite(g->tolerance) && g->tolerance > 0, "target %d: tolerance %g", t, g->tolerance);
        fuzz_require(isfinite(g->weight) && g->weight >= 0, "target %d: weight %g", t, g->weight);
        fuzz_require(isfinite(g->noise) && g->noise >= 0, "target %d: noise %g", t, g->noise);
        fuzz_require(isfinite(g->of_total_mass) && g->of_total_mass >= 0, "target %d: of_total_mass %g", t,
                     g->of_total_mass);
    }

    fuzz_require(s->coarse_points >= 3, "%d coarse points", s->coarse_points);
    long runs = 1;
    for (int p = 0; p < s->parameter_count; p++) runs *= s->coarse_points;
    fuzz_require(runs <= DT_STUDY_MAX_COARSE, "%d coarse points in %d parameters: %ld runs", s->coarse_points,
                 s->parameter_count, runs);
    fuzz_require(s->fine_runs >= 1 && s->fine_runs <= DT_STUDY_MAX_FINE, "%d fine runs", s->fine_runs);
    fuzz_require(s->fine_spacing >= 0 && s->fine_spacing < 0.5, "fine spacing %g", s->fine_spacing);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* 56 KB: on the heap, where ASan sees past its end */
    dt_study *study = malloc(sizeof *study);
    if (!study) return 0;
    dt_error err = {0};
    int rc = dt_study_parse((const char *)data, size, NAME, study, &err);
    if (rc != 0) {
        fuzz_require(rc == -1, "a refusal returned %d", rc);
        fuzz_require(strncmp(err.message, NAME, strlen(NAME)) == 0, "the message does not name the file: %s",
                     err.message);
        fuzz_require(err.message[strlen(NAME)] != '\0', "the message is the file name alone");
        for (const char *p = err.message; *p; p++)
            fuzz_require((unsigned char)*p >= 0x20 && *p != 0x7f, "the message is not one printable line: %s",
                         err.message);
    } else {
        check_study(study);
    }
    free(study);
    return 0;
}
