/*
** The scene loader's sections (internal). scene_json.c runs the pipeline
**
**   parse -> select case -> --set overrides -> canonical text
**   -> settings, materials, interactions, walls, drawdown, particles, output
**   -> cross-checks (interaction pairs, densities) -> generators
**
** and each section file reads its part of the tree into the scene. All
** validation happens before the generators run, so a typo is reported in
** milliseconds even for a scene that generates 430,000 particles.
*/
#ifndef DT_SCENE_LOAD_H
#define DT_SCENE_LOAD_H

#include <jansson.h>
#include <stdbool.h>

#include "demtrace/scene.h"
#include "scene/generate.h"
#include "scene/json_read.h"

typedef enum dt_particle_source {
    DT_PARTICLES_LIST = 0,
    DT_PARTICLES_GENERATE,
    DT_PARTICLES_FILE
} dt_particle_source;

typedef struct dt_load {
    dt_jctx c;
    const json_t *root;
    dt_scene *scene;
    char base_dir[4096];  /* prefix that relative file names are read from */

    /* Filled by the particle section, used by the cross-checks. */
    bool *particle_material;   /* [material_count]: some particle uses it */
    dt_particle_source source;
    dt_loose_spec loose;       /* DT_PARTICLES_GENERATE */
    char file[1024];           /* DT_PARTICLES_FILE: as written, and resolved */
    char file_path[4096 + 1024];
    int file_material;
    bool file_fixed_rotation;
    bool has_skin;
} dt_load;

int dt_load_settings(dt_load *l);        /* scene_settings.c */
int dt_load_output(dt_load *l);
int dt_check_output(dt_load *l);         /* after the particles exist */
int dt_load_validity(dt_load *l);        /* scene_validity.c */
int dt_load_materials(dt_load *l);       /* scene_materials.c */
int dt_load_interactions(dt_load *l);
int dt_check_materials_in_use(dt_load *l);
/* A material named by the string `value` at `path`; -1 after the message
** "unknown material "x"; defined: a, b". */
int dt_material_ref(const dt_load *l, const json_t *value, const char *path,
                    int *index);
int dt_load_walls(dt_load *l);           /* scene_walls.c */
int dt_load_drawdown(dt_load *l);        /* drawdown.c */
int dt_load_particles(dt_load *l);       /* scene_particles.c */
int dt_make_particles(dt_load *l);

/* Append the draw-down walls described by scene->drawdown (docs/scenes.md,
** "The draw-down"); `material` is the walls' material index or -1. */
int dt_drawdown_expand(dt_scene *scene, int material, dt_error *err);

#endif
