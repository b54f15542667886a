/*
** The loose packing generator (internal to the scene module; tests call it
** directly).
**
** Random sequential placement: candidate centres are drawn uniformly from
** the region shrunk by the radius and kept when they overlap no sphere kept
** before. The result depends only on the spec (seed included) and is the
** same bytes on every IEEE-754 machine: the random numbers are integers
** (xoshiro256** seeded by splitmix64) turned into doubles exactly, and the
** build forbids FMA contraction.
*/
#ifndef DT_SCENE_GENERATE_H
#define DT_SCENE_GENERATE_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/scene.h"

/* Random placement jams near a solid fraction of 0.38 (0.3841 in an infinite
** domain; less beside walls); a spec asking for more is refused up front. */
#define DT_LOOSE_MAX_FRACTION 0.38
/* Rejected candidates in a row after which the region counts as full. */
#define DT_LOOSE_MAX_REJECTS 10000
/* Candidates per sphere over the whole run before giving up (bounds the time
** spent close to jamming, where each sphere costs thousands of tries). */
#define DT_LOOSE_ATTEMPTS_PER_SPHERE 100

typedef struct dt_loose_spec {
    int count;
    double radius;
    double min[3], max[3];  /* region; every sphere lies fully inside it */
    int material;
    bool fixed_rotation;
    uint64_t seed;
} dt_loose_spec;

/* Refuse a spec that cannot be generated: count < 1, radius <= 0, a region
** narrower than a diameter on some axis, or a solid fraction above
** DT_LOOSE_MAX_FRACTION. dt_generate_loose() runs it first; the loader runs
** it while validating, long before generating. */
int dt_loose_check(const dt_loose_spec *spec, dt_error *err);

/* Append spec->count spheres at rest to the scene, ordered by a spatial key
** (grid cell z, then y, then x; placement order within a cell) so that
** neighbours in space are neighbours in memory. Messages carry no file
** name; the loader prefixes it. */
int dt_generate_loose(const dt_loose_spec *spec, dt_scene *scene, dt_error *err);

/* The generator's random numbers, exposed for tests. */
typedef struct dt_rng {
    uint64_t s[4];
} dt_rng;

void dt_rng_seed(dt_rng *rng, uint64_t seed);
uint64_t dt_rng_next(dt_rng *rng);
/* Uniform in [0, 1): the top 53 bits scaled by 2^-53, exact. */
double dt_rng_unit(dt_rng *rng);

#endif
