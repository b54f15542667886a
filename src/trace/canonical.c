/*
** Canonical bytes and state hashes (see canonical.h).
**
** The engine's arrays are already the canonical layout on a little-endian
** host (id order, IEEE-754 doubles), so positions, velocities and rotations
** are hashed straight from them without copying. The live contacts are
** hashed from the records the force kernels kept while evaluating the step
** (engine/contact_record.h), or gathered from the lists in batches when
** there are none (the initial state, a restored snapshot, a step the
** kernels were not asked to keep), because the lists also hold
** non-touching pairs.
*/
#include "trace/canonical.h"

#include "common/pool.h"

#include <stdlib.h>
#include <string.h>
#define XXH_STATIC_LINKING_ONLY /* XXH3_state_t on the stack */
#include <xxhash.h>
#if defined(__x86_64__)
/* The library's run-time dispatch: XXH3_64bits_update becomes the AVX2 or
** AVX-512 implementation where the CPU has it (the same hash values; about
** twice the speed of the SSE2 default on the per-step state hash). */
#include <xxh_x86dispatch.h>
#endif

/* A step's hash as computed and as a trace row carries it: one group list. */
_Static_assert(sizeof(((dt_state_hash *)0)->group) == sizeof(((dt_step_hash *)0)->group),
               "the state hash and the steps row disagree on the hash groups");

size_t dt_contact_record_size(const dt_world *world)
{
    return dt_contact_record_bytes(world->has_rolling, world->has_eepa);
}

/* The contacts group's bytes, in batches of whole records handed to `sink`
** (16 kB at a time, so that hashing never builds the whole group: on a large
** bed that would write, and evict from the caches, a megabyte or more per
** step for bytes read once). Returns the number of live contacts, or -1
** when the sink fails. */
typedef int (*contact_sink)(void *context, const unsigned char *bytes, size_t size);

static long stream_contacts(const dt_world *world, contact_sink sink, void *context)
{
    enum { BATCH = 16384 };
    unsigned char batch[BATCH];
    size_t record = dt_contact_record_size(world), used = 0;
    long live = 0;
    const dt_contact_list *lists[2] = {&world->pp, &world->pw};
    const uint32_t tags[2] = {0, DT_CONTACT_WALL_FLAG};
    for (int l = 0; l < 2; l++) {
        const dt_contact_list *list = lists[l];
        for (int k = 0; k < list->count; k++) {
            if (!list->touching[k]) continue;
            if (used + record > BATCH) {
                if (sink(context, batch, used)) return -1;
                used = 0;
            }
            dt_contact_record_put(list, k, tags[l], world->has_rolling, world->has_eepa,
                                  batch + used);
            used += record;
            live++;
        }
    }
    if (used && sink(context, batch, used)) return -1;
    return live;
}

static int append_sink(void *context, const unsigned char *bytes, size_t size)
{
    return dt_bytes_append(context, bytes, size);
}

static int hash_sink(void *context, const unsigned char *bytes, size_t size)
{
    XXH3_64bits_update(context, bytes, size);
    return 0;
}

long dt_canonical_contacts(const dt_world *world, dt_bytes *out)
{
    out->size = 0;
    return stream_contacts(world, append_sink, out);
}

/* The records the force kernels kept, when they describe this state. */
static bool records_current(const dt_world *world)
{
    return world->records && world->recorded_step == world->step;
}

static uint64_t hash_contacts(const dt_world *world, long *live)
{
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    if (!records_current(world)) {
        *live = stream_contacts(world, hash_sink, &state);
        return XXH3_64bits_digest(&state);
    }
    int workers = dt_pool_size(world->pool);
    size_t bytes = 0;
    for (int w = 0; w < workers; w++) {
        XXH3_64bits_update(&state, world->records[w].pairs.data, world->records[w].pairs.size);
        bytes += world->records[w].pairs.size;
    }
    for (int w = 0; w < workers; w++) {
        XXH3_64bits_update(&state, world->records[w].walls.data, world->records[w].walls.size);
        bytes += world->records[w].walls.size;
    }
    *live = (long)(bytes / dt_contact_record_size(world));
    return XXH3_64bits_digest(&state);
}

static uint64_t hash_arrays(const double *const *arrays, int count, size_t n)
{
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    for (int a = 0; a < count; a++) XXH3_64bits_update(&state, arrays[a], n * sizeof(double));
    return XXH3_64bits_digest(&state);
}

static uint64_t hash_walls(const dt_world *world)
{
    XXH3_state_t walls;
    XXH3_64bits_reset(&walls);
    for (int w = 0; w < world->wall_count; w++) {
        XXH3_64bits_update(&walls, world->walls[w].point, sizeof(double[3]));
        XXH3_64bits_update(&walls, world->walls[w].velocity, sizeof(double[3]));
    }
    return XXH3_64bits_digest(&walls);
}

typedef struct group_task {
    const dt_world *world;
    uint64_t group[DT_HASH_GROUPS];
    long live;
} group_task;

static uint64_t hash_group(const dt_world *world, dt_hash_group g, long *live)
{
    const dt_particles *p = &world->particles;
    size_t n = (size_t)p->count;
    const double *positions[3] = {p->px, p->py, p->pz};
    const double *velocities[3] = {p->vx, p->vy, p->vz};
    const double *rotations[3] = {p->wx, p->wy, p->wz};
    switch (g) {
    case DT_HASH_POSITIONS: return hash_arrays(positions, 3, n);
    case DT_HASH_VELOCITIES: return hash_arrays(velocities, 3, n);
    case DT_HASH_ROTATIONS: return hash_arrays(rotations, 3, n);
    case DT_HASH_WALLS: return hash_walls(world);
    case DT_HASH_CONTACTS: return hash_contacts(world, live);
    default: return 0;
    }
}

/* The contacts, the largest group, on worker 0; the others spread over
** the remaining workers (all on worker 0 when it is alone). */
static int group_worker(dt_hash_group g, int workers)
{
    if (workers == 1 || g == DT_HASH_CONTACTS) return 0;
    return 1 + (int)g % (workers - 1);
}

static void hash_groups(void *context, int worker, int workers)
{
    group_task *task = context;
    for (int g = 0; g < DT_HASH_GROUPS; g++)
        if (group_worker((dt_hash_group)g, workers) == worker)
            task->group[g] = hash_group(task->world, (dt_hash_group)g, &task->live);
}

int dt_state_hash_compute(const dt_world *world, dt_state_hash *out)
{
    group_task task = {.world = world, .live = 0};
    dt_pool_run(world->pool, hash_groups, &task);
    if (task.live < 0) return -1;
    out->step = world->step;
    memcpy(out->group, task.group, sizeof out->group);

    unsigned char header[32];
    uint32_t version = DT_CANONICAL_VERSION, count = (uint32_t)world->particles.count;
    uint64_t step = world->step;
    uint32_t wall_count = (uint32_t)world->wall_count, contacts = (uint32_t)task.live;
    memcpy(header, "demtrace", 8);
    memcpy(header + 8, &version, 4);
    memcpy(header + 12, &count, 4);
    memcpy(header + 16, &step, 8);
    memcpy(header + 24, &wall_count, 4);
    memcpy(header + 28, &contacts, 4);
    XXH3_state_t total;
    XXH3_64bits_reset(&total);
    XXH3_64bits_update(&total, header, sizeof header);
    XXH3_64bits_update(&total, out->group, sizeof out->group);
    out->state = XXH3_64bits_digest(&total);
    return 0;
}
