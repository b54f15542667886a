/*
** The state hash covers the state, group by group (trace/canonical.h): one
** bit of one field changed moves exactly that field's group hash and the
** state hash, and nothing else; the step number is part of the state hash;
** a listed pair that does not touch is no part of the state.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "trace/canonical.h"

#include <math.h>

typedef struct perturbation {
    const char *what;
    double *field;
    dt_hash_group group;
} perturbation;

/* The groups whose hash differs between a and b, as a bit mask. */
static unsigned moved_groups(const dt_state_hash *a, const dt_state_hash *b)
{
    unsigned mask = 0;
    for (int g = 0; g < DT_HASH_GROUPS; g++)
        if (a->group[g] != b->group[g]) mask |= 1u << g;
    return mask;
}

static int first_touching(const dt_contact_list *list, bool touching)
{
    for (int k = 0; k < list->count; k++)
        if ((list->touching[k] != 0) == touching) return k;
    return -1;
}

static void one_bit_moves_exactly_its_group(void)
{
    dt_scene scene;
    falling_bed(&scene, 400, DT_MODEL_HERTZ_MINDLIN, true, 3);
    dt_run_options options = {.threads = 2};
    dt_error err;
    dt_world *w = dt_world_create(&scene, &options, &err);
    CHECK_MSG(w != NULL, "%s", w ? "" : err.message);
    for (int s = 0; s < 400; s++) CHECK(dt_world_step(w, &err) == 0);
    int pair = first_touching(&w->pp, true), wall = first_touching(&w->pw, true);
    CHECK_MSG(pair >= 0 && wall >= 0, "the bed has %d pair and %d wall contacts", w->pp.count, w->pw.count);
    int p = w->particles.count / 2;
    const perturbation cases[] = {
        {"position y of a particle", &w->particles.py[p], DT_HASH_POSITIONS},
        {"velocity z of a particle", &w->particles.vz[p], DT_HASH_VELOCITIES},
        {"angular velocity x of a particle", &w->particles.wx[p], DT_HASH_ROTATIONS},
        {"a wall's point", &w->walls[0].point[2], DT_HASH_WALLS},
        {"a wall's velocity", &w->walls[1].velocity[0], DT_HASH_WALLS},
        {"a pair contact's spring", &w->pp.spring[3 * pair + 1], DT_HASH_CONTACTS},
        {"a pair contact's rolling moment", &w->pp.rolling[3 * pair + 2], DT_HASH_CONTACTS},
        {"a wall contact's spring", &w->pw.spring[3 * wall], DT_HASH_CONTACTS},
    };
    dt_state_hash before, after;
    CHECK(dt_state_hash_compute(w, &before) == 0);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        double kept = *cases[k].field;
        *cases[k].field = nextafter(kept, INFINITY);
        CHECK(dt_state_hash_compute(w, &after) == 0);
        *cases[k].field = kept;
        unsigned moved = moved_groups(&before, &after);
        CHECK_MSG(moved == 1u << cases[k].group && after.state != before.state,
                  "%s: one ULP moved groups 0x%x (expected only %s) and the state hash %s", cases[k].what,
                  moved, dt_hash_group_name(cases[k].group), after.state != before.state ? "moved" : "did not");
    }
    /* the step: the header, not a group */
    w->step++;
    CHECK(dt_state_hash_compute(w, &after) == 0);
    w->step--;
    CHECK(moved_groups(&before, &after) == 0 && after.state != before.state);
    /* a listed pair that does not touch holds no state (its history is reset) */
    int idle = first_touching(&w->pp, false);
    if (idle >= 0) {
        double kept = w->pp.spring[3 * idle];
        w->pp.spring[3 * idle] = 1.0;
        CHECK(dt_state_hash_compute(w, &after) == 0);
        w->pp.spring[3 * idle] = kept;
        CHECK(after.state == before.state);
    }
    dt_test_report("400 particles after 400 steps: %d listed pairs, %d wall contacts; each of %zu fields moved "
                   "its own group only%s", w->pp.count, w->pw.count, sizeof cases / sizeof cases[0],
                   idle >= 0 ? "; a non-touching pair moved nothing" : "");
    CHECK(dt_state_hash_compute(w, &after) == 0 && after.state == before.state);  /* all restored */
    dt_world_destroy(w);
    dt_scene_free(&scene);
}

DT_TESTS(DT_TEST(one_bit_moves_exactly_its_group))
