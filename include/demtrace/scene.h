/*
** demtrace scenes: the plain description of a simulation.
**
** A dt_scene is data only: what a JSON scene file says once it has been
** parsed, validated, had its command-line overrides applied and its
** generators (particle packings, draw-down geometry) expanded. The engine
** (world.h) builds its arrays from it and never looks at JSON. Units are SI
** throughout (m, s, kg, Pa, N, J/m^2).
**
** Ownership: dt_scene_load() allocates every array of the scene and the
** canonical text; dt_scene_free() releases them. A scene built by hand (tests)
** may use dt_scene_init() and the dt_scene_add_*() helpers, which keep the
** same ownership.
*/
#ifndef DEMTRACE_SCENE_H
#define DEMTRACE_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/physics.h"

#define DT_NAME_MAX 64
#define DT_MAX_MOTION_SEGMENTS 8
#define DT_MAX_GRAVITY_SEGMENTS 8
#define DT_MAX_KPIS 32
#define DT_MAX_CASES 32

typedef enum dt_wall_kind {
    DT_WALL_PLANE = 0,     /* infinite half-space: solid behind the normal */
    DT_WALL_RECTANGLE = 1  /* finite two-sided plate with edges and corners */
} dt_wall_kind;

typedef struct dt_material {
    char name[DT_NAME_MAX];
    double shear_modulus;   /* G, Pa */
    double youngs_modulus;  /* E, Pa; E = 2 G (1 + nu) when only G is given */
    double poisson;         /* nu */
    double density;         /* kg/m^3 (unused for walls) */
    bool rigid;             /* walls only: compliance term of E*, G* is zero */
} dt_material;

typedef struct dt_eepa_params {
    double pull_off_force;      /* F_0, N, <= 0 */
    double plasticity_ratio;    /* lambda_p in [0, 1) */
    double loading_exponent;    /* m > 1 */
    double adhesion_exponent;   /* chi */
    double surface_energy;      /* gamma*, J/m^2, >= 0 */
    double tangential_stiffness_factor; /* k_sf */
} dt_eepa_params;

/* The contact law between two materials (particle-particle or
** particle-wall; the order of the two names does not matter). */
typedef struct dt_interaction {
    int material_a, material_b;  /* indices into dt_scene.materials */
    dt_model_kind model;
    double restitution;          /* e in (0, 1] */
    double beta_normal;          /* damping ratio; beta(e) unless given */
    double beta_tangential;
    double friction;             /* mu_s */
    bool has_rolling;            /* rolling resistance type C present */
    double rolling_friction;     /* mu_r, valid when has_rolling */
    bool clamp_normal_force;     /* Hertz-Mindlin: total normal force held at >= 0
                                 ** (LIGGGHTS' limitForce on); off unless asked */
    dt_eepa_params eepa;         /* valid when model == DT_MODEL_EEPA */
} dt_interaction;

typedef struct dt_particle_def {
    double position[3];
    double velocity[3];
    double angular_velocity[3];  /* rad/s */
    double radius;
    int material;
    bool fixed_rotation;         /* angular velocity stays 0 */
} dt_particle_def;

/* The wall moves at `velocity` for t in [t_start, t_end). */
typedef struct dt_motion_segment {
    double t_start, t_end;
    double velocity[3];
} dt_motion_segment;

typedef struct dt_wall_def {
    char name[DT_NAME_MAX];
    dt_wall_kind kind;
    double point[3];   /* plane: a point on it; rectangle: its centre (t = 0) */
    double normal[3];  /* unit; plane: points into the free side */
    double axis_u[3];  /* rectangle: unit, in the plane; axis_v = normal x axis_u */
    double half_u, half_v; /* rectangle half extents, m */
    int material;      /* index into materials, or -1: the particle's material */
    int motion_count;
    dt_motion_segment motion[DT_MAX_MOTION_SEGMENTS];
} dt_wall_def;

/* Gravity is g from t_start until the next segment's t_start. */
typedef struct dt_gravity_segment {
    double t_start;
    double g[3];  /* m/s^2 */
} dt_gravity_segment;

/* What the run writes into its KPI time series (see kpi.h for the names). */
typedef struct dt_output_def {
    int kpi_every;                        /* steps between KPI samples, >= 1 */
    int kpi_count;
    char kpis[DT_MAX_KPIS][DT_NAME_MAX];  /* e.g. "contact.overlap_ratio" */
} dt_output_def;

/* Optional draw-down description: the geometry generator filled the walls; the
** measurement module reads the regions from here. */
typedef struct dt_drawdown_def {
    bool present;
    double scale;           /* S: x stretched by S */
    double width, depth, height; /* outer box, m (width already scaled) */
    double floor_z;         /* the slides' plane */
    double opening;         /* final central opening, m (already scaled) */
    double t_open, open_duration; /* s */
    double settle_time;     /* KPIs "before opening" are sampled here */
} dt_drawdown_def;

/* The validity checks of a run (docs/robustness.md): each measures a
** dimensionless ratio every `every` steps; above `warn` the run gets one
** warning event (the first time), above `stop` it stops. 0 turns a level
** off. */
typedef struct dt_check_limits {
    double warn, stop;
} dt_check_limits;

typedef enum dt_check_kind {
    DT_CHECK_ENERGY = 0,  /* energy gained without a source / energy scale */
    DT_CHECK_OVERLAP,     /* overlap / the smaller radius */
    DT_CHECK_MOTION,      /* speed x time step / skin */
    DT_CHECK_DOMAIN,      /* distance outside the scene's box / margin */
    DT_CHECK_COUNT
} dt_check_kind;

typedef struct dt_validity_def {
    dt_check_limits limits[DT_CHECK_COUNT];
    int every;            /* the checks run at the steps that are multiples of it */
    int energy_window;    /* steps between energy references, >= 1 */
} dt_validity_def;

/* The defaults of docs/robustness.md. */
dt_validity_def dt_default_validity(void);
/* "energy_growth", "overlap", "step_motion", "domain": the scene keys. */
const char *dt_check_name(dt_check_kind kind);

/* Single rules of a convention set apart from its row: the scene's
** "convention_rules" (docs/conventions.md, "One rule at a time"). A scene
** zeroed or made by dt_scene_init keeps every rule of its convention. */
typedef enum dt_rule_choice { DT_RULE_OF_CONVENTION = 0, DT_RULE_OFF, DT_RULE_ON } dt_rule_choice;

typedef struct dt_rule_overrides {
    dt_rule_choice displacement_history, limit_includes_damping, rotate_rolling, scaled_wall_rolling;
} dt_rule_overrides;

typedef struct dt_scene {
    char name[DT_NAME_MAX];
    char case_name[DT_NAME_MAX];  /* "" when the scene has no cases */
    char source_path[512];        /* file it came from, for messages */

    double time_step;             /* s */
    double duration;              /* s */
    dt_integrator_kind integrator;
    dt_convention convention;
    dt_rule_overrides convention_rules;
    double skin;                  /* neighbour-list skin, m */
    bool allow_large_time_step;   /* run even when dt > Rayleigh step */
    uint64_t seed;                /* generators' seed */

    int material_count;
    dt_material *materials;
    int interaction_count;
    dt_interaction *interactions;
    int particle_count;
    dt_particle_def *particles;
    int wall_count;
    dt_wall_def *walls;
    int gravity_count;
    dt_gravity_segment gravity[DT_MAX_GRAVITY_SEGMENTS];

    dt_output_def output;
    dt_drawdown_def drawdown;
    dt_validity_def validity;

    /* The scene as it was run: the JSON after overrides and case selection,
    ** with sorted keys and compact separators. Owned. */
    char *canonical_text;
} dt_scene;

/* One "path=value" override from the command line (--set). The path uses
** dots and [index] ("interactions[0].restitution", "materials.ore.density");
** the value is JSON ("0.5", "true", "[0,0,-9.81]") or a bare string. */
typedef struct dt_override {
    const char *path;
    const char *value;
    const char *origin;   /* where it came from, for messages ("the study file
                          ** s.json"); NULL: the command line */
} dt_override;

/* Parse, override, select a case ("" or NULL: the scene must have no cases,
** or the first case is taken), validate and expand a scene file. */
int dt_scene_load(const char *path, const dt_override *overrides,
                  int override_count, const char *case_name,
                  dt_scene *scene, dt_error *err);

/* The same from text in memory; `name_for_messages` stands for the file. */
int dt_scene_load_text(const char *text, const char *name_for_messages,
                       const dt_override *overrides, int override_count,
                       const char *case_name, dt_scene *scene, dt_error *err);

/* Whether two canonical texts are the same run: equal once the scene's
** description, its one prose member, is set aside. A calibration study
** reuses a recorded run across a reworded description, never across a
** changed value. False when either text does not parse. */
bool dt_scene_texts_same_run(const char *a, const char *b);

/* Names of the cases a scene file declares (up to DT_MAX_CASES); returns
** the count or -1. */
int dt_scene_list_cases(const char *path, char names[][DT_NAME_MAX],
                        int capacity, dt_error *err);

void dt_scene_init(dt_scene *scene);
void dt_scene_free(dt_scene *scene);

/* Helpers for scenes built in code (tests, generators). Each returns the new
** element's index, or -1 when out of memory. */
int dt_scene_add_material(dt_scene *scene, const dt_material *material);
int dt_scene_add_interaction(dt_scene *scene, const dt_interaction *interaction);
int dt_scene_add_particle(dt_scene *scene, const dt_particle_def *particle);
int dt_scene_add_wall(dt_scene *scene, const dt_wall_def *wall);

const char *dt_convention_name(dt_convention convention);
/* The scene's convention as a run names it: "edem convention", or with the
** rules its convention_rules set, "edem convention with
** displacement_history on, rotate_rolling off" (every rule it names,
** whether or not that is the convention's own). */
const char *dt_scene_convention_text(const dt_scene *scene, char *out, size_t size);
/* The same for a recorded run: its convention and the convention_rules of
** its canonical scene text (NULL, or a text that does not parse: none),
** without loading the scene. */
const char *dt_scene_text_convention_text(const char *canonical_text, dt_convention convention, char *out,
                                          size_t size);
const char *dt_integrator_name(dt_integrator_kind integrator);
const char *dt_model_name(dt_model_kind model);
/* Name to enum; -1 when unknown. */
int dt_convention_from_name(const char *name);
int dt_integrator_from_name(const char *name);
int dt_model_from_name(const char *name);

#endif
