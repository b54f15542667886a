/*
** Canonical bytes and state hashes (see canonical.h).
**
** The engine's arrays are already the canonical layout on a little-endian
** host (id order, IEEE-754 doubles), so positions, velocities and rotations
** are hashed straight from them without copying. Only the live contacts are
** gathered into a buffer, because the lists also hold non-touching pairs.
*/
#include "trace/canonical.h"

#include <stdlib.h>
#include <string.h>
#define XXH_STATIC_LINKING_ONLY /* XXH3_state_t on the stack */
#include <xxhash.h>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "demtrace's canonical bytes are little-endian; a big-endian port must byte-swap here"
#endif

int dt_bytes_reserve(dt_bytes *b, size_t capacity)
{
    if (capacity <= b->capacity) return 0;
    size_t bigger = b->capacity ? b->capacity : 4096;
    while (bigger < capacity) bigger *= 2;
    unsigned char *grown = realloc(b->data, bigger);
    if (!grown) return -1;
    b->data = grown;
    b->capacity = bigger;
    return 0;
}

int dt_bytes_append(dt_bytes *b, const void *data, size_t size)
{
    if (dt_bytes_reserve(b, b->size + size)) return -1;
    memcpy(b->data + b->size, data, size);
    b->size += size;
    return 0;
}

void dt_bytes_free(dt_bytes *b)
{
    free(b->data);
    memset(b, 0, sizeof *b);
}

const char *dt_field_group_name(dt_field_group group)
{
    static const char *const names[DT_GROUP_COUNT] = {
        "positions", "velocities", "rotations", "walls", "contacts",
    };
    return (unsigned)group < DT_GROUP_COUNT ? names[group] : "unknown";
}

size_t dt_contact_record_size(const dt_world *world)
{
    size_t size = 2 * sizeof(uint32_t) + 3 * sizeof(double);
    if (world->has_rolling) size += 3 * sizeof(double);
    if (world->has_eepa) size += sizeof(dt_eepa_state);
    return size;
}

static void put_contact(const dt_world *world, const dt_contact_list *list, int k,
                        uint32_t j_tag, unsigned char *out)
{
    uint32_t ids[2] = {(uint32_t)list->i[k], (uint32_t)list->j[k] | j_tag};
    memcpy(out, ids, sizeof ids);
    out += sizeof ids;
    memcpy(out, &list->spring[3 * k], 3 * sizeof(double));
    out += 3 * sizeof(double);
    if (world->has_rolling) {
        memcpy(out, &list->rolling[3 * k], 3 * sizeof(double));
        out += 3 * sizeof(double);
    }
    if (world->has_eepa) memcpy(out, &list->eepa[k], sizeof(dt_eepa_state));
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
            put_contact(world, list, k, tags[l], batch + used);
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

static uint64_t hash_contacts(const dt_world *world, long *live)
{
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    *live = stream_contacts(world, hash_sink, &state);
    return XXH3_64bits_digest(&state);
}

static uint64_t hash_arrays(const double *const *arrays, int count, size_t n)
{
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    for (int a = 0; a < count; a++) XXH3_64bits_update(&state, arrays[a], n * sizeof(double));
    return XXH3_64bits_digest(&state);
}

int dt_state_hash_compute(const dt_world *world, dt_state_hash *out)
{
    const dt_particles *p = &world->particles;
    size_t n = (size_t)p->count;
    const double *positions[3] = {p->px, p->py, p->pz};
    const double *velocities[3] = {p->vx, p->vy, p->vz};
    const double *rotations[3] = {p->wx, p->wy, p->wz};
    out->step = world->step;
    out->group[DT_GROUP_POSITIONS] = hash_arrays(positions, 3, n);
    out->group[DT_GROUP_VELOCITIES] = hash_arrays(velocities, 3, n);
    out->group[DT_GROUP_ROTATIONS] = hash_arrays(rotations, 3, n);

    XXH3_state_t walls;
    XXH3_64bits_reset(&walls);
    for (int w = 0; w < world->wall_count; w++) {
        XXH3_64bits_update(&walls, world->walls[w].point, sizeof(double[3]));
        XXH3_64bits_update(&walls, world->walls[w].velocity, sizeof(double[3]));
    }
    out->group[DT_GROUP_WALLS] = XXH3_64bits_digest(&walls);

    long live;
    out->group[DT_GROUP_CONTACTS] = hash_contacts(world, &live);

    unsigned char header[32];
    uint32_t version = DT_CANONICAL_VERSION, count = (uint32_t)n;
    uint64_t step = world->step;
    uint32_t wall_count = (uint32_t)world->wall_count, contacts = (uint32_t)live;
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
