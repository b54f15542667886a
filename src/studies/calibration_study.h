/*
** A calibration study file, read and checked (docs/calibrate.md, "The study
** file"). Internal to the calibration.
*/
#ifndef DT_STUDIES_CALIBRATION_STUDY_H
#define DT_STUDIES_CALIBRATION_STUDY_H

#include <stddef.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"
#include "studies/response_surface.h"

#define DT_STUDY_MAX_PATHS 4      /* scene paths one parameter sets */
#define DT_STUDY_MAX_TARGETS 8
#define DT_STUDY_MAX_SETS 32      /* overrides of one "set" object */
#define DT_STUDY_MAX_COARSE 125   /* coarse runs: points ^ parameters */
#define DT_STUDY_MAX_FINE 10
#define DT_STUDY_TEXT 256

typedef struct dt_study_parameter {
    char name[DT_NAME_MAX];
    char paths[DT_STUDY_MAX_PATHS][DT_STUDY_TEXT];
    int path_count;
    double min, max;
} dt_study_parameter;

typedef struct dt_study_target {
    char kpi[DT_STUDY_TEXT];   /* a final KPI, or a series' last sample */
    double value, tolerance, weight;
    double noise;              /* standard deviation from scheduling alone; 0: not given */
    double of_total_mass;      /* kg; 0: the KPI is compared as it is, else as a
                               ** fraction of the run's particle mass, times this */
} dt_study_target;

/* The overrides of one "set" object: path and JSON text of each value. */
typedef struct dt_study_sets {
    char path[DT_STUDY_MAX_SETS][DT_STUDY_TEXT];
    char value[DT_STUDY_MAX_SETS][DT_STUDY_TEXT];
    int count;
} dt_study_sets;

typedef struct dt_study {
    char file_name[DT_STUDY_TEXT];    /* the study file's name without its folder */
    char scene_path[1024];            /* resolved against the study file's folder */
    dt_study_sets common, coarse_sets, fine_sets;
    dt_study_parameter parameters[DT_SURFACE_MAX_DIMS];
    int parameter_count;
    dt_study_target targets[DT_STUDY_MAX_TARGETS];
    int target_count;
    int coarse_points;                /* grid points per parameter */
    int fine_runs;                    /* at most */
    double fine_spacing;              /* the least distance between fine runs, in the
                                      ** normalized parameters (largest axis); 0: not given */
} dt_study;

int dt_study_load(const char *path, dt_study *study, dt_error *err);
/* The same from `length` bytes of text in memory (no NUL needed); `name`
** stands for the file's path: the messages begin with it and "scene" is
** resolved against its folder. */
int dt_study_parse(const char *text, size_t length, const char *name, dt_study *study, dt_error *err);

#endif
