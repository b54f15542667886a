/*
** Helpers shared by the scene tests: scene texts written with single quotes
** (turned into double quotes before parsing, so that the JSON in the tests
** stays readable), a base scene assembled from replaceable sections, and a
** temporary folder for real files.
*/
#ifndef DT_TEST_SCENE_UTIL_H
#define DT_TEST_SCENE_UTIL_H

#include <ftw.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "demtrace/scene.h"
#include "harness.h"

static inline char *dq(const char *text)
{
    char *out = strdup(text);
    for (char *p = out; *p; p++)
        if (*p == '\'') *p = '"';
    return out;
}

/* dt_scene_load_text() of a single-quoted text as "scene.json". */
static inline int load_q(const char *text, const dt_override *overrides, int count,
                  const char *case_name, dt_scene *scene, dt_error *err)
{
    char *json = dq(text);
    memset(err, 0, sizeof *err);
    int status = dt_scene_load_text(json, "scene.json", overrides, count, case_name,
                                    scene, err);
    free(json);
    return status;
}

#define BASE_MATERIALS "'glass': {'shear_modulus': 5e6, 'poisson': 0.3, 'density': 1000}"
#define BASE_INTERACTIONS                                                      \
    "{'materials': ['glass', 'glass'], 'model': 'hertz_mindlin', "             \
    "'restitution': 0.1, 'friction': 0.1}"
#define BASE_PARTICLES                                                         \
    "{'material': 'glass', 'radius': 0.5, 'position': [-0.5, 0, 0], "          \
    "'velocity': [1, 0, 0], 'fixed_rotation': true}, "                         \
    "{'material': 'glass', 'radius': 0.5, 'position': [0.5, 0, 0], "           \
    "'velocity': [-1, 0, 0], 'fixed_rotation': true}"

/* Scene A with sections replaced where not NULL; `extra` is inserted as
** further top-level keys (with a trailing comma). Static buffer. */
static inline const char *scene_with(const char *extra, const char *materials,
                              const char *interactions, const char *particles)
{
    static char text[16384];
    snprintf(text, sizeof text,
             "{'name': 'A-normal-collision', 'time_step': 5e-5, 'duration': 0.08, "
             "%s 'materials': {%s}, 'interactions': [%s], 'particles': [%s]}",
             extra ? extra : "", materials ? materials : BASE_MATERIALS,
             interactions ? interactions : BASE_INTERACTIONS,
             particles ? particles : BASE_PARTICLES);
    return text;
}

/* Load `text` (single quotes) and require the one-line message `expected`. */
#define EXPECT_LOAD_ERROR(text, overrides, count, case_name, expected)         \
    do {                                                                      \
        dt_scene s_;                                                          \
        dt_error e_;                                                          \
        int rc_ = load_q((text), (overrides), (count), (case_name), &s_, &e_);\
        CHECK_MSG(rc_ < 0, "loaded, expected \"%s\"", (expected));            \
        CHECK(e_.code == DT_ERR_INPUT);                                       \
        CHECK_STR(e_.message, (expected));                                    \
        CHECK(s_.particles == NULL && s_.canonical_text == NULL);             \
    } while (0)

#define EXPECT_ERROR(text, expected) EXPECT_LOAD_ERROR(text, NULL, 0, NULL, expected)

static char temp_dir_path[512];

static inline int remove_entry(const char *path, const struct stat *st, int flag,
                               struct FTW *ftw)
{
    (void)st, (void)flag, (void)ftw;
    return remove(path);
}

static inline void remove_temp_dir(void)
{
    nftw(temp_dir_path, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
}

/* A fresh folder under $TMPDIR (or /tmp) for files a test writes, removed
** with its contents when the test binary exits. */
static inline const char *temp_dir(void)
{
    if (temp_dir_path[0]) return temp_dir_path;
    const char *base = getenv("TMPDIR");
    snprintf(temp_dir_path, sizeof temp_dir_path, "%s/demtrace-scene-XXXXXX",
             base && base[0] ? base : "/tmp");
    if (!mkdtemp(temp_dir_path)) temp_dir_path[0] = '\0';
    else atexit(remove_temp_dir);
    return temp_dir_path;
}

static inline void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f) return;
    fputs(text, f);
    fclose(f);
}

#endif
