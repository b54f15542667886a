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
**
** Each particle group is hashed by id blocks (canonical.h): a block of an
** array group is three slices of the arrays; a block of the contacts is,
** in each sorted run of records (a worker's pairs, its walls; or a list),
** the records whose i lies in the block, found by binary search. The
** (group, block) items are split among the workers in contiguous shares
** of about equal bytes; the digests do not depend on the split. A block's
** digests from its bytes laid out whole, and the step hash from every
** block's digests, are functions of their own: an MPI run's ranks compute
** the same value from their parts with them (src/parallel/block_hash.h).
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
/* ... and the one the ranks of an MPI run leave in rank 0's world */
_Static_assert(sizeof(((dt_state_hash *)0)->group) == sizeof(((dt_remote_hash *)0)->group),
               "the state hash and the world's remote hash disagree on the hash groups");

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

/* The particle groups hashed by id blocks (canonical.h), in dt_hash_group
** order: the walls group sits between rotations and contacts and is not
** blocked. */
enum { ARRAY_GROUPS = 3, BLOCKED_GROUPS = DT_HASH_BLOCKED_GROUPS };

int dt_hash_block_count(int particles)
{
    return (particles + DT_HASH_BLOCK - 1) / DT_HASH_BLOCK;
}

/* One sorted run of canonical contact records: a worker's pair or wall
** records, or (from the lists) a whole list. */
typedef struct record_run {
    const unsigned char *data;   /* records; NULL: gathered from `list` */
    const dt_contact_list *list;
    uint32_t tag;
    int32_t *first;              /* [blocks + 1]: the first record (or list row) of each block */
} record_run;

/* What every worker reads and writes while hashing the blocks. */
typedef struct block_task {
    const dt_world *world;
    int blocks;
    size_t record;               /* bytes of a contact record */
    int run_count;
    record_run *runs;            /* [run_count], pairs before walls */
    uint64_t *digest;            /* [BLOCKED_GROUPS * blocks], group-major */
    long *live;                  /* [blocks]: live contacts of each block */
    int item_count;              /* BLOCKED_GROUPS * blocks: (group, block) items */
    int *item_first;             /* [workers + 1]: each worker's items, split by cost */
} block_task;

/* The index of the first record in `data` (`count` records) whose
** particle i is >= i0. */
static int32_t first_record_at(const unsigned char *data, int32_t count, size_t record, uint32_t i0)
{
    int32_t lo = 0, hi = count;
    while (lo < hi) {
        int32_t mid = lo + (hi - lo) / 2;
        uint32_t i;
        memcpy(&i, data + (size_t)mid * record, sizeof i);
        if (i < i0) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

static void find_block_starts(block_task *task, record_run *run, int32_t count)
{
    for (int b = 0; b <= task->blocks; b++) {
        int n = task->world->particles.count;
        int i0 = b * DT_HASH_BLOCK < n ? b * DT_HASH_BLOCK : n;
        if (run->data) run->first[b] = first_record_at(run->data, count, task->record, (uint32_t)i0);
        else run->first[b] = run->list->count ? run->list->start[i0] : 0;
    }
}

/* An array group's block digest: its x, y and z slices of `count` doubles. */
static uint64_t digest_slices(const double *const xyz[3], int count)
{
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    for (int c = 0; c < 3; c++) XXH3_64bits_update(&state, xyz[c], (size_t)count * sizeof(double));
    return XXH3_64bits_digest(&state);
}

static uint64_t hash_array_block(const dt_particles *p, int group, int block)
{
    const double *const arrays[ARRAY_GROUPS][3] = {
        {p->px, p->py, p->pz}, {p->vx, p->vy, p->vz}, {p->wx, p->wy, p->wz}};
    int lo = block * DT_HASH_BLOCK, hi = lo + DT_HASH_BLOCK < p->count ? lo + DT_HASH_BLOCK : p->count;
    const double *const slices[3] = {arrays[group][0] + lo, arrays[group][1] + lo, arrays[group][2] + lo};
    return digest_slices(slices, hi - lo);
}

void dt_hash_block_digests(const dt_hash_block_bytes *block, uint64_t digest[DT_HASH_BLOCKED_GROUPS])
{
    for (int g = 0; g < ARRAY_GROUPS; g++) {
        const double *a = block->arrays[g];
        const double *const slices[3] = {a, a + block->count, a + 2 * block->count};
        digest[g] = digest_slices(slices, block->count);
    }
    /* one call over the bytes an XXH3 stream would take in parts: the same value */
    digest[ARRAY_GROUPS] = XXH3_64bits(block->contact_bytes ? block->contacts : (const unsigned char *)"",
                                       block->contact_bytes);
}

/* A block's contacts: from each run in order, its records in the block. */
static uint64_t hash_contact_block(const block_task *task, int block, long *live)
{
    enum { BATCH = 16384 };
    const dt_world *world = task->world;
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    long count = 0;
    for (int r = 0; r < task->run_count; r++) {
        const record_run *run = &task->runs[r];
        int32_t a = run->first[block], z = run->first[block + 1];
        if (run->data) {
            XXH3_64bits_update(&state, run->data + (size_t)a * task->record, (size_t)(z - a) * task->record);
            count += z - a;
            continue;
        }
        unsigned char batch[BATCH];
        size_t used = 0;
        for (int32_t k = a; k < z; k++) {
            if (!run->list->touching[k]) continue;
            if (used + task->record > BATCH) {
                XXH3_64bits_update(&state, batch, used);
                used = 0;
            }
            dt_contact_record_put(run->list, k, run->tag, world->has_rolling, world->has_eepa, batch + used);
            used += task->record;
            count++;
        }
        XXH3_64bits_update(&state, batch, used);
    }
    *live = count;
    return XXH3_64bits_digest(&state);
}

/* Item k is group k / blocks, block k % blocks. */
static void hash_blocks(void *context, int worker, int workers)
{
    (void)workers;
    block_task *task = context;
    for (int k = task->item_first[worker]; k < task->item_first[worker + 1]; k++) {
        int group = k / task->blocks, block = k % task->blocks;
        task->digest[k] = group < ARRAY_GROUPS
                              ? hash_array_block(&task->world->particles, group, block)
                              : hash_contact_block(task, block, &task->live[block]);
    }
}

/* The bytes item k hashes. */
static double item_cost(const block_task *task, int k)
{
    int n = task->world->particles.count, block = k % task->blocks, lo = block * DT_HASH_BLOCK;
    int hi = lo + DT_HASH_BLOCK < n ? lo + DT_HASH_BLOCK : n;
    if (k / task->blocks < ARRAY_GROUPS) return 3.0 * sizeof(double) * (hi - lo);
    double bytes = 0.0;
    for (int r = 0; r < task->run_count; r++)
        bytes += (double)task->record * (task->runs[r].first[block + 1] - task->runs[r].first[block]);
    return bytes;
}

/* Contiguous shares of the items of about equal bytes: item k goes to the
** worker whose share of the total holds the item's middle. Any split gives
** the same digests; this one keeps the workers equally busy. */
static void split_items(block_task *task, int workers)
{
    double total = 0.0;
    for (int k = 0; k < task->item_count; k++) total += item_cost(task, k);
    task->item_first[0] = 0;
    double done = 0.0;
    int w = 1;
    for (int k = 0; k < task->item_count && w < workers; k++) {
        double c = item_cost(task, k);
        while (w < workers && done + 0.5 * c >= total * w / workers) task->item_first[w++] = k;
        done += c;
    }
    while (w <= workers) task->item_first[w++] = task->item_count;
}

/* The contacts' sorted runs: every worker's pair records then every
** worker's wall records when the kernels kept them for this state, else
** the two lists. */
static int set_up_runs(block_task *task)
{
    const dt_world *world = task->world;
    int workers = dt_pool_size(world->pool);
    bool from_records = records_current(world);
    task->run_count = from_records ? 2 * workers : 2;
    task->runs = calloc((size_t)task->run_count, sizeof *task->runs);
    if (!task->runs) return -1;
    for (int r = 0; r < task->run_count; r++) {
        record_run *run = &task->runs[r];
        run->first = malloc(sizeof(int32_t) * (size_t)(task->blocks + 1));
        if (!run->first) return -1;
        int32_t count;
        if (!from_records) {
            run->list = r == 0 ? &world->pp : &world->pw;
            run->tag = r == 0 ? 0 : DT_CONTACT_WALL_FLAG;
            count = run->list->count;
        } else {
            const dt_bytes *bytes = r < workers ? &world->records[r].pairs : &world->records[r - workers].walls;
            run->data = bytes->data ? bytes->data : (const unsigned char *)"";
            count = (int32_t)(bytes->size / task->record);
        }
        find_block_starts(task, run, count);
    }
    return 0;
}

static void free_task(block_task *task)
{
    for (int r = 0; task->runs && r < task->run_count; r++) free(task->runs[r].first);
    free(task->runs);
    free(task->digest);
    free(task->live);
    free(task->item_first);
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

/* The group slot of blocked group g (0..3): walls sit at DT_HASH_WALLS. */
static int group_slot(int g)
{
    static const int slots[BLOCKED_GROUPS] = {DT_HASH_POSITIONS, DT_HASH_VELOCITIES, DT_HASH_ROTATIONS,
                                              DT_HASH_CONTACTS};
    return slots[g];
}

void dt_state_hash_from_digests(const dt_world *world, int particles, const uint64_t *digest, long live,
                                dt_state_hash *out)
{
    int blocks = dt_hash_block_count(particles);
    for (int g = 0; g < BLOCKED_GROUPS; g++)
        out->group[group_slot(g)] = XXH3_64bits(digest + (size_t)g * (size_t)blocks,
                                                sizeof(uint64_t) * (size_t)blocks);
    out->group[DT_HASH_WALLS] = hash_walls(world);
    out->step = world->step;

    unsigned char header[32];
    uint32_t version = DT_CANONICAL_VERSION, count = (uint32_t)particles;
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
}

int dt_state_hash_compute(const dt_world *world, dt_state_hash *out)
{
    if (world->state_elsewhere) return -1;
    int workers = dt_pool_size(world->pool);
    block_task task = {.world = world, .blocks = dt_hash_block_count(world->particles.count),
                       .record = dt_contact_record_size(world)};
    task.item_count = BLOCKED_GROUPS * task.blocks;
    task.digest = malloc(sizeof(uint64_t) * (size_t)(task.item_count + 1));
    task.live = calloc((size_t)task.blocks + 1, sizeof(long));
    task.item_first = malloc(sizeof(int) * (size_t)(workers + 1));
    if (!task.digest || !task.live || !task.item_first || set_up_runs(&task)) {
        free_task(&task);
        return -1;
    }
    split_items(&task, workers);
    if (task.item_count) dt_pool_run(world->pool, hash_blocks, &task);

    long live = 0;
    for (int b = 0; b < task.blocks; b++) live += task.live[b];
    dt_state_hash_from_digests(world, world->particles.count, task.digest, live, out);
    free_task(&task);
    return 0;
}

bool dt_state_hash_available(const dt_world *world)
{
    return !world->state_elsewhere || (world->has_remote_hash && world->remote_hash.step == world->step);
}

int dt_state_hash_of_step(const dt_world *world, dt_state_hash *out, dt_error *err)
{
    if (!world->state_elsewhere) {
        if (dt_state_hash_compute(world, out) == 0) return 0;
        return dt_fail(err, DT_ERR_INTERNAL, "hashing step %llu: out of memory", (unsigned long long)world->step);
    }
    if (!dt_state_hash_available(world))
        return dt_fail(err, DT_ERR_INTERNAL, "hashing step %llu: its state is on the MPI ranks, which were not "
                       "asked for its hash (the run loop declares each step's needs: demtrace/run.h)",
                       (unsigned long long)world->step);
    out->step = world->remote_hash.step;
    out->state = world->remote_hash.state;
    memcpy(out->group, world->remote_hash.group, sizeof out->group);
    return 0;
}
