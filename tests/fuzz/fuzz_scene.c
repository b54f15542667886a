/*
** Fuzzing the JSON scene loader (src/scene) from memory: parsing, the case
** selection, validation and the generators. dt_scene_load_text reads a C
** string, so the input is copied and NUL-terminated (bytes after an embedded
** NUL are not seen, as they would not be from a file that strlen measured).
**
** Its promises: a refusal is one line naming the file; a scene it accepts
** has a positive time step and duration, and its canonical text loads again
** to the same particle and wall counts (the trace's replay depends on it).
**
** An accepted scene of at most STEPPED_MAX_PARTICLES particles is then built
** into a world and stepped STEPPED_STEPS steps (one thread), so that world
** building, the neighbour search and the force kernels meet every scene the
** loader lets through; a refusal or a failed step must be a one-line
** message. Larger scenes are skipped: a few steps of a generated bed would
** cost seconds an input under the sanitizers.
*/
#include "fuzz.h"

#include "demtrace/scene.h"
#include "demtrace/world.h"

#include <string.h>

#define STEPPED_MAX_PARTICLES 2000
#define STEPPED_STEPS 5

static void check_message(const char *what, const dt_error *err)
{
    fuzz_require(err->message[0] != '\0', "%s failed without a message", what);
    fuzz_require(strchr(err->message, '\n') == NULL, "%s: the message is not one line: %s", what,
                 err->message);
}

/* Build the world of an accepted scene and step it a few steps. */
static void step_world(const dt_scene *scene)
{
    if (scene->particle_count > STEPPED_MAX_PARTICLES) return;
    dt_error err = {0};
    dt_world *world = dt_world_create(scene, NULL, &err);
    if (!world) {
        check_message("building the world", &err);
        return;
    }
    for (int k = 0; k < STEPPED_STEPS; k++) {
        err.message[0] = '\0';
        if (dt_world_step(world, &err)) {
            check_message("a step", &err);
            break;
        }
    }
    dt_world_destroy(world);
}

static void check_refusal(const dt_error *err)
{
    fuzz_require(strncmp(err->message, "fuzz.json", 9) == 0, "the message does not name the file: %s",
                 err->message);
    fuzz_require(strchr(err->message, '\n') == NULL, "the message is not one line: %s", err->message);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    dt_scene scene;
    dt_error err = {0};
    if (dt_scene_load_text(text, "fuzz.json", NULL, 0, NULL, &scene, &err) < 0) {
        check_refusal(&err);
        free(text);
        return 0;
    }
    fuzz_require(scene.time_step > 0 && scene.duration > 0, "dt %g, duration %g", scene.time_step,
                 scene.duration);
    fuzz_require(scene.canonical_text != NULL, "no canonical text");
    dt_scene again;
    int rc = dt_scene_load_text(scene.canonical_text, "fuzz.json", NULL, 0, NULL, &again, &err);
    fuzz_require(rc == 0, "the canonical text does not load: %s", err.message);
    fuzz_require(again.particle_count == scene.particle_count && again.wall_count == scene.wall_count,
                 "canonical text loads %d particles, %d walls; the scene had %d, %d", again.particle_count,
                 again.wall_count, scene.particle_count, scene.wall_count);
    dt_scene_free(&again);
    step_world(&scene);
    dt_scene_free(&scene);
    free(text);
    return 0;
}
