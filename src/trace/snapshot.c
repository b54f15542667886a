/*
** Snapshot bytes, zstd and restore (format: snapshot.h).
**
** The decoder checks everything before it touches the world: a snapshot
** that is refused leaves the world as it was. Checks go from the outside in
** (frame, magic, header checksum, version, shape, size, body checksum,
** scene, contact order) so that the message names the first thing wrong.
*/
#include "trace/snapshot.h"

#include "engine/step.h"
#include "integrators/integrator.h"

#include <stdlib.h>
#include <string.h>
#define XXH_STATIC_LINKING_ONLY /* XXH3_state_t on the stack */
#include <xxhash.h>
#include <zstd.h>

#define SNAPSHOT_MAGIC "demtsnap"
#define ARRAYS_PER_PARTICLE 15u
#define FLAG_ROLLING 1u
#define FLAG_EEPA 2u
#define FLAG_SHUFFLED 4u
#define KNOWN_FLAGS (FLAG_ROLLING | FLAG_EEPA | FLAG_SHUFFLED)

typedef struct snapshot_header {
    uint32_t version, flags;
    uint64_t step;
    uint32_t particles, walls, record_size, pair_contacts, wall_contacts, arrays;
    uint64_t neighbour_builds, normal_clamps, coulomb_slides;
    uint64_t fingerprint, body_hash, header_hash;
} snapshot_header;

void dt_snapshot_buffers_free(dt_snapshot_buffers *b)
{
    dt_bytes_free(&b->raw);
    dt_bytes_free(&b->contacts);
    dt_bytes_free(&b->packed);
}

/* The 15 state arrays in snapshot order. */
static void state_arrays(const dt_particles *p, double *arrays[ARRAYS_PER_PARTICLE])
{
    double *const a[ARRAYS_PER_PARTICLE] = {p->px, p->py, p->pz, p->vx, p->vy, p->vz,
                                            p->wx, p->wy, p->wz, p->fx, p->fy, p->fz,
                                            p->tx, p->ty, p->tz};
    memcpy(arrays, a, sizeof a);
}

static uint64_t scene_fingerprint(const dt_world *world)
{
    const dt_particles *p = &world->particles;
    size_t n = (size_t)p->count * sizeof(double);
    XXH3_state_t s;
    XXH3_64bits_reset(&s);
    XXH3_64bits_update(&s, p->radius, n);
    XXH3_64bits_update(&s, p->mass, n);
    XXH3_64bits_update(&s, p->inv_inertia, n);
    XXH3_64bits_update(&s, &world->dt, sizeof world->dt);
    return XXH3_64bits_digest(&s);
}

static uint32_t world_flags(const dt_world *world)
{
    return (world->has_rolling ? FLAG_ROLLING : 0) | (world->has_eepa ? FLAG_EEPA : 0);
}

/* Header fields at their offsets (the layout of snapshot.h). */
static void put_header(unsigned char *out, const snapshot_header *h)
{
    memset(out, 0, DT_SNAPSHOT_HEADER_SIZE);
    memcpy(out, SNAPSHOT_MAGIC, 8);
    const uint32_t u32[10] = {h->version, h->flags, 0, 0, h->particles, h->walls,
                              h->record_size, h->pair_contacts, h->wall_contacts, h->arrays};
    memcpy(out + 8, &u32[0], 8);
    memcpy(out + 16, &h->step, 8);
    memcpy(out + 24, &u32[4], 24);
    const uint64_t u64[5] = {h->neighbour_builds, h->normal_clamps, h->coulomb_slides,
                             h->fingerprint, h->body_hash};
    memcpy(out + 48, u64, sizeof u64);
    uint64_t header_hash = XXH3_64bits(out, 88);
    memcpy(out + 88, &header_hash, 8);
}

static void get_header(const unsigned char *in, snapshot_header *h)
{
    uint32_t u32[8];
    memcpy(&h->version, in + 8, 4);
    memcpy(&h->flags, in + 12, 4);
    memcpy(&h->step, in + 16, 8);
    memcpy(u32, in + 24, 24);
    h->particles = u32[0];
    h->walls = u32[1];
    h->record_size = u32[2];
    h->pair_contacts = u32[3];
    h->wall_contacts = u32[4];
    h->arrays = u32[5];
    uint64_t u64[6];
    memcpy(u64, in + 48, sizeof u64);
    h->neighbour_builds = u64[0];
    h->normal_clamps = u64[1];
    h->coulomb_slides = u64[2];
    h->fingerprint = u64[3];
    h->body_hash = u64[4];
    h->header_hash = u64[5];
}

/* Byte b of element k goes to plane b: out[b * count + k]. */
static void shuffle8(unsigned char *out, const unsigned char *in, size_t count)
{
    for (size_t k = 0; k < count; k++)
        for (size_t b = 0; b < 8; b++) out[b * count + k] = in[8 * k + b];
}

static void unshuffle8(unsigned char *out, const unsigned char *in, size_t count)
{
    for (size_t k = 0; k < count; k++)
        for (size_t b = 0; b < 8; b++) out[8 * k + b] = in[b * count + k];
}

int dt_snapshot_encode(const dt_world *world, dt_snapshot_buffers *b, dt_error *err)
{
    if (dt_world_require_state(world, "a snapshot", err)) return -1;
    const dt_particles *p = &world->particles;
    size_t n = (size_t)p->count;
    long live = dt_canonical_contacts(world, &b->contacts);
    if (live < 0) return dt_fail(err, DT_ERR_INTERNAL, "snapshot: out of memory");
    long walls_live = 0;
    for (int k = 0; k < world->pw.count; k++) walls_live += world->pw.touching[k] != 0;

    size_t arrays_size = ARRAYS_PER_PARTICLE * n * sizeof(double);
    size_t total = DT_SNAPSHOT_HEADER_SIZE + arrays_size + b->contacts.size;
    b->raw.size = 0;
    if (dt_bytes_reserve(&b->raw, total)) return dt_fail(err, DT_ERR_INTERNAL, "snapshot: out of memory");
    unsigned char *body = b->raw.data + DT_SNAPSHOT_HEADER_SIZE;
    double *arrays[ARRAYS_PER_PARTICLE];
    state_arrays(p, arrays);
    for (unsigned a = 0; a < ARRAYS_PER_PARTICLE; a++)
        shuffle8(body + a * n * sizeof(double), (const unsigned char *)arrays[a], n);
    if (b->contacts.size) memcpy(body + arrays_size, b->contacts.data, b->contacts.size);
    b->raw.size = total;

    snapshot_header h = {
        .version = DT_SNAPSHOT_VERSION,
        .flags = world_flags(world) | FLAG_SHUFFLED,
        .step = world->step,
        .particles = (uint32_t)n,
        .walls = (uint32_t)world->wall_count,
        .record_size = (uint32_t)dt_contact_record_size(world),
        .pair_contacts = (uint32_t)(live - walls_live),
        .wall_contacts = (uint32_t)walls_live,
        .arrays = ARRAYS_PER_PARTICLE,
        .neighbour_builds = world->stats.neighbour_builds,
        .normal_clamps = world->stats.normal_clamps,
        .coulomb_slides = world->stats.coulomb_slides,
        .fingerprint = scene_fingerprint(world),
        .body_hash = XXH3_64bits(body, total - DT_SNAPSHOT_HEADER_SIZE),
    };
    put_header(b->raw.data, &h);
    return 0;
}

int dt_snapshot_take(const dt_world *world, int level, dt_snapshot_buffers *b, dt_error *err)
{
    if (dt_snapshot_encode(world, b, err)) return -1;
    size_t bound = ZSTD_compressBound(b->raw.size);
    b->packed.size = 0;
    if (dt_bytes_reserve(&b->packed, bound)) return dt_fail(err, DT_ERR_INTERNAL, "snapshot: out of memory");
    size_t packed = ZSTD_compress(b->packed.data, bound, b->raw.data, b->raw.size, level);
    if (ZSTD_isError(packed))
        return dt_fail(err, DT_ERR_INTERNAL, "snapshot: zstd compression failed: %s",
                       ZSTD_getErrorName(packed));
    b->packed.size = packed;
    return 0;
}

/* The frame's declared size, or -1 with a message when it is not a frame. */
static int frame_size(const void *bytes, size_t size, unsigned long long *out, dt_error *err)
{
    unsigned long long content = ZSTD_getFrameContentSize(bytes, size);
    if (content == ZSTD_CONTENTSIZE_ERROR)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: not a zstd frame (%zu bytes); expected a "
                       "demtrace snapshot", size);
    if (content == ZSTD_CONTENTSIZE_UNKNOWN || content < DT_SNAPSHOT_HEADER_SIZE)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: the zstd frame declares no usable size; "
                       "expected a demtrace snapshot");
    *out = content;
    return 0;
}

static int decompress(const void *bytes, size_t size, dt_bytes *raw, dt_error *err)
{
    unsigned long long content = 0;
    if (frame_size(bytes, size, &content, err)) return -1;
    raw->size = 0;
    if (dt_bytes_reserve(raw, (size_t)content))
        return dt_fail(err, DT_ERR_INTERNAL, "snapshot: out of memory for %llu bytes", content);
    size_t got = ZSTD_decompress(raw->data, (size_t)content, bytes, size);
    if (ZSTD_isError(got))
        return dt_fail(err, DT_ERR_TRACE, "snapshot: cannot decompress: %s (the blob is truncated "
                       "or altered)", ZSTD_getErrorName(got));
    raw->size = got;
    return 0;
}

/* Magic, header checksum and version; fills h. */
static int check_header(const unsigned char *raw, size_t size, snapshot_header *h, dt_error *err)
{
    if (size < 8 || memcmp(raw, SNAPSHOT_MAGIC, 8) != 0)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: bad magic; expected a demtrace snapshot");
    if (size < DT_SNAPSHOT_HEADER_SIZE)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: truncated header: %zu bytes, expected %u",
                       size, DT_SNAPSHOT_HEADER_SIZE);
    get_header(raw, h);
    if (h->version != DT_SNAPSHOT_VERSION)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: format version %u, this demtrace reads "
                       "version %u", h->version, DT_SNAPSHOT_VERSION);
    if (XXH3_64bits(raw, 88) != h->header_hash)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: the header is corrupt (checksum mismatch)");
    if (h->flags & ~KNOWN_FLAGS)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: unknown flags 0x%x; this demtrace knows 0x%x",
                       h->flags, KNOWN_FLAGS);
    return 0;
}

static const char *physics_name(uint32_t flags)
{
    static const char *const names[4] = {"no rolling resistance and no EEPA", "rolling resistance",
                                         "EEPA", "rolling resistance and EEPA"};
    return names[flags & (FLAG_ROLLING | FLAG_EEPA)];
}

/* Everything that must agree between the snapshot and the world. */
static int check_shape(const dt_world *world, const snapshot_header *h, size_t size, dt_error *err)
{
    const char *const world_was = "the world has";
    if (h->particles != (uint32_t)world->particles.count)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: %u particles, %s %d", h->particles,
                       world_was, world->particles.count);
    if (h->walls != (uint32_t)world->wall_count)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: %u walls, %s %d", h->walls, world_was,
                       world->wall_count);
    uint32_t physics = h->flags & (FLAG_ROLLING | FLAG_EEPA);
    if (physics != world_flags(world))
        return dt_fail(err, DT_ERR_TRACE, "snapshot: taken with %s, %s %s", physics_name(physics),
                       world_was, physics_name(world_flags(world)));
    if (h->arrays != ARRAYS_PER_PARTICLE || h->record_size != dt_contact_record_size(world))
        return dt_fail(err, DT_ERR_TRACE, "snapshot: %u arrays and %u-byte contacts, this "
                       "demtrace expects %u and %zu", h->arrays, h->record_size,
                       ARRAYS_PER_PARTICLE, dt_contact_record_size(world));
    unsigned long long expected = DT_SNAPSHOT_HEADER_SIZE +
        (unsigned long long)ARRAYS_PER_PARTICLE * h->particles * sizeof(double) +
        ((unsigned long long)h->pair_contacts + h->wall_contacts) * h->record_size;
    if (size != expected)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: %s: %zu bytes, expected %llu",
                       size < expected ? "truncated" : "trailing bytes", size, expected);
    return 0;
}

/* Records in canonical order, ids in range: pairs i < j < n strictly
** increasing in (i, j), then wall contacts strictly increasing in (i, w). */
static int check_contacts(const snapshot_header *h, const unsigned char *records, dt_error *err)
{
    uint64_t previous = 0;
    uint32_t total = h->pair_contacts + h->wall_contacts;
    for (uint32_t k = 0; k < total; k++) {
        uint32_t ids[2];
        memcpy(ids, records + (size_t)k * h->record_size, sizeof ids);
        bool wall = k >= h->pair_contacts;
        uint32_t j = ids[1] & ~DT_CONTACT_WALL_FLAG;
        bool flagged = (ids[1] & DT_CONTACT_WALL_FLAG) != 0;
        bool ok = flagged == wall && ids[0] < h->particles &&
                  (wall ? j < h->walls : (ids[0] < j && j < h->particles));
        uint64_t key = ((uint64_t)ids[0] << 32) | j;
        if (k == h->pair_contacts) previous = 0;
        if (ok && k > 0 && k != h->pair_contacts && key <= previous) ok = false;
        if (!ok)
            return dt_fail(err, DT_ERR_TRACE, "snapshot: contact %u (%u, %s%u) is out of order or "
                           "out of range; the snapshot is corrupt", k, ids[0], wall ? "wall " : "", j);
        previous = key;
    }
    return 0;
}

/* Put the live contacts into `list` (CSR over the particles, touching, with
** their history) so that the next neighbour rebuild carries them. */
static int fill_list(dt_world *world, dt_contact_list *list, bool two_sided,
                     const unsigned char *records, uint32_t count, size_t record_size)
{
    int n = world->particles.count;
    if (dt_contact_list_reserve(list, (int)count + 1, world->has_rolling, world->has_eepa, two_sided))
        return -1;
    if (!list->start && !(list->start = malloc(sizeof(int32_t) * (size_t)(n + 1)))) return -1;
    memset(list->start, 0, sizeof(int32_t) * (size_t)(n + 1));
    list->count = (int)count;
    for (uint32_t k = 0; k < count; k++) {
        const unsigned char *r = records + k * record_size;
        uint32_t ids[2];
        memcpy(ids, r, sizeof ids);
        dt_contact_clear(list, (int)k);
        list->i[k] = (int32_t)ids[0];
        list->j[k] = (int32_t)(ids[1] & ~DT_CONTACT_WALL_FLAG);
        list->touching[k] = 1;
        r += sizeof ids;
        memcpy(&list->spring[3 * k], r, 3 * sizeof(double));
        r += 3 * sizeof(double);
        if (world->has_rolling) {
            memcpy(&list->rolling[3 * k], r, 3 * sizeof(double));
            r += 3 * sizeof(double);
        }
        if (world->has_eepa) memcpy(&list->eepa[k], r, sizeof(dt_eepa_state));
        list->start[ids[0] + 1]++;
    }
    for (int i = 0; i < n; i++) list->start[i + 1] += list->start[i];
    return 0;
}

int dt_world_restore_raw_snapshot(dt_world *world, const void *bytes, size_t size, dt_error *err)
{
    const unsigned char *raw = bytes;
    snapshot_header h = {0};
    if (check_header(raw, size, &h, err) || check_shape(world, &h, size, err)) return -1;
    const unsigned char *body = raw + DT_SNAPSHOT_HEADER_SIZE;
    if (XXH3_64bits(body, size - DT_SNAPSHOT_HEADER_SIZE) != h.body_hash)
        return dt_fail(err, DT_ERR_TRACE, "snapshot: the body is corrupt (checksum mismatch)");
    if (h.fingerprint != scene_fingerprint(world))
        return dt_fail(err, DT_ERR_TRACE, "snapshot: taken of another scene (particle radii, "
                       "masses or the time step differ)");
    size_t n = h.particles;
    size_t arrays_size = ARRAYS_PER_PARTICLE * n * sizeof(double);
    const unsigned char *records = body + arrays_size;
    if (check_contacts(&h, records, err)) return -1;

    /* Accepted: from here on the world takes the snapshot's state. */
    double *arrays[ARRAYS_PER_PARTICLE];
    state_arrays(&world->particles, arrays);
    for (unsigned a = 0; a < ARRAYS_PER_PARTICLE; a++) {
        const unsigned char *in = body + a * n * sizeof(double);
        if (h.flags & FLAG_SHUFFLED)
            unshuffle8((unsigned char *)arrays[a], in, n);
        else
            memcpy(arrays[a], in, n * sizeof(double));
    }
    world->step = h.step;
    world->recorded_step = DT_NO_RECORDS;  /* the kept records describe the old state */
    world->state_elsewhere = world->has_remote_hash = false;  /* the whole state is here now */
    if (fill_list(world, &world->pp, true, records, h.pair_contacts, h.record_size) ||
        fill_list(world, &world->pw, false, records + (size_t)h.pair_contacts * h.record_size,
                  h.wall_contacts, h.record_size))
        return dt_fail(err, DT_ERR_INTERNAL, "snapshot: out of memory for %u contacts",
                       h.pair_contacts + h.wall_contacts);
    /* The walls where the last force evaluation put them: the step's time
    ** for an integrator that evaluates after the drift, the step before
    ** otherwise (dt_world_step evaluates at (step + 1) dt or step dt). */
    uint64_t eval_step = world->integrator->forces_after_drift ? world->step
                         : (world->step > 0 ? world->step - 1 : 0);
    world->needs_rebuild = true;
    if (dt_world_prepare_forces(world, eval_step, err)) return -1;
    /* after the build the restore needs, which no step of the run made: the
    ** counts are the snapshot's, as in the run that took it */
    world->stats = (dt_world_stats){h.neighbour_builds, h.normal_clamps, h.coulomb_slides};
    return 0;
}

int dt_world_restore_snapshot(dt_world *world, const void *bytes, size_t size, dt_error *err)
{
    dt_bytes raw = {0};
    int rc = decompress(bytes, size, &raw, err);
    if (rc == 0) rc = dt_world_restore_raw_snapshot(world, raw.data, raw.size, err);
    dt_bytes_free(&raw);
    return rc;
}
