/*
** The hash blocks' pieces (src/parallel/hash_pieces.h) without MPI: a
** serial world's particles dealt to pretend ranks, each rank's piece of
** every block packed, the pieces digested (in reverse order, so that a
** merge that depended on it would show) and the step hash formed from the
** digests equal dt_state_hash_compute's, whether the blocks are cut into
** interleaved ids (scattered owners) or held whole (contiguous owners). A
** block missing a particle, or holding one twice, is refused.
*/
#include "engine/world_impl.h"
#include "fixtures.h"
#include "harness.h"
#include "parallel/hash_pieces.h"
#include "trace/canonical.h"

#include <stdlib.h>
#include <string.h>

enum { RANKS = 3 };

/* The pretend rank that owns particle k. */
typedef int (*owner_fn)(int k, int n);

static int scattered(int k, int n)
{
    (void)n;
    return (int)(((uint32_t)k * 2654435761u >> 13) % RANKS);
}

static int contiguous(int k, int n) { return (int)((long long)k * RANKS / n); }

/* The step hash from every rank's pieces; *cut: blocks of several pieces.
** missing: a rank whose pieces are left out (-1: none); twice: a rank
** whose pieces are given twice (-1: none). 0, or -1 with err. */
static int hash_from_pieces(const dt_world *w, owner_fn owner, int missing, int twice, dt_state_hash *out,
                            int *cut, dt_error *err)
{
    int n = w->particles.count, blocks = dt_hash_block_count(n);
    uint8_t *owned = malloc((size_t)n * RANKS);
    uint64_t *digest = malloc(sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS * (size_t)blocks);
    dt_bytes buffer[RANKS];
    dt_hash_scratch scratch;
    memset(buffer, 0, sizeof buffer);
    memset(&scratch, 0, sizeof scratch);
    long live = 0;
    int rc = owned && digest ? 0 : dt_fail(err, DT_ERR_INTERNAL, "test: out of memory");
    for (int r = 0; r < RANKS && rc == 0; r++)
        for (int k = 0; k < n; k++) owned[(size_t)r * n + k] = owner(k, n) == r;
    *cut = 0;
    for (int b = 0; b < blocks && rc == 0; b++) {
        int lo = b * DT_HASH_BLOCK, hi = lo + DT_HASH_BLOCK < n ? lo + DT_HASH_BLOCK : n;
        const unsigned char *pieces[2 * RANKS];
        int count = 0;
        for (int r = 0; r < RANKS && rc == 0; r++) {
            buffer[r].size = 0;
            if (dt_hash_piece_pack(w, NULL, owned + (size_t)r * n, lo, hi, b, &buffer[r]))
                rc = dt_fail(err, DT_ERR_INTERNAL, "test: out of memory packing a piece");
            else if (dt_hash_piece_block(buffer[r].data) != b || dt_hash_piece_size(buffer[r].data) != buffer[r].size)
                rc = dt_fail(err, DT_ERR_INTERNAL, "test: block %d's piece of rank %d says block %d, %zu bytes, "
                             "packed %zu", b, r, dt_hash_piece_block(buffer[r].data),
                             dt_hash_piece_size(buffer[r].data), buffer[r].size);
        }
        if (rc) break;
        /* in reverse rank order; a rank that owns none of the block sends nothing */
        for (int r = RANKS - 1; r >= 0; r--) {
            bool has = false;
            for (int k = lo; k < hi; k++) has |= owned[(size_t)r * n + k] != 0;
            if (!has || r == missing) continue;
            pieces[count++] = buffer[r].data;
            if (r == twice) pieces[count++] = buffer[r].data;
        }
        *cut += count > 1;
        uint64_t d[DT_HASH_BLOCKED_GROUPS];
        long block_live = 0;
        rc = dt_hash_pieces_digest(pieces, count, b, n, dt_contact_record_size(w), &scratch, d, &block_live, err);
        for (int g = 0; g < DT_HASH_BLOCKED_GROUPS; g++) digest[(size_t)g * blocks + b] = d[g];
        live += block_live;
    }
    if (rc == 0) dt_state_hash_from_digests(w, n, digest, live, out);
    for (int r = 0; r < RANKS; r++) dt_bytes_free(&buffer[r]);
    dt_hash_scratch_free(&scratch);
    free(owned);
    free(digest);
    return rc;
}

static void pieces_give_the_serial_hash(dt_model_kind model, bool rolling, const char *what)
{
    dt_scene scene;
    falling_bed(&scene, 2600, model, rolling, 11);
    dt_run_options options = {.threads = 1};
    dt_error err;
    dt_world *w = dt_world_create(&scene, &options, &err);
    CHECK_MSG(w != NULL, "%s", w ? "" : err.message);
    for (int s = 0; s < 600; s++) CHECK(dt_world_step(w, &err) == 0);
    dt_state_hash serial, pieced;
    CHECK(dt_state_hash_compute(w, &serial) == 0);
    long contacts = 0;
    for (int k = 0; k < w->pp.count; k++) contacts += w->pp.touching[k] != 0;
    for (int k = 0; k < w->pw.count; k++) contacts += w->pw.touching[k] != 0;
    CHECK_MSG(contacts > 100, "%s: only %ld live contacts: the contacts group is hardly exercised", what, contacts);
    const struct { const char *name; owner_fn owner; } splits[] = {{"scattered", scattered},
                                                                   {"contiguous", contiguous}};
    int cuts[2];
    for (int s = 0; s < 2; s++) {
        CHECK_MSG(hash_from_pieces(w, splits[s].owner, -1, -1, &pieced, &cuts[s], &err) == 0, "%s, %s: %s", what,
                  splits[s].name, err.message);
        CHECK_MSG(memcmp(&pieced, &serial, sizeof serial) == 0,
                  "%s, %s owners: the hash from pieces %016llx differs from the serial %016llx", what,
                  splits[s].name, (unsigned long long)pieced.state, (unsigned long long)serial.state);
    }
    int blocks = dt_hash_block_count(w->particles.count);
    CHECK_MSG(cuts[0] == blocks && cuts[1] > 0 && cuts[1] < blocks,
              "%s: %d and %d of %d blocks cut: both the merge and the whole block must be exercised", what, cuts[0],
              cuts[1], blocks);
    /* a block whose pieces miss a particle, or hold one twice */
    int cut;
    CHECK(hash_from_pieces(w, scattered, 1, -1, &pieced, &cut, &err) == -1 && strstr(err.message, "in none"));
    CHECK(hash_from_pieces(w, scattered, -1, 2, &pieced, &cut, &err) == -1 && strstr(err.message, "in two"));
    dt_test_report("%s, %d particles, %ld live contacts: the hash from the pieces of %d pretend ranks is the serial "
                   "hash with every block cut (scattered owners) and with %d of %d cut (contiguous); a missing or "
                   "doubled particle refused", what, w->particles.count, contacts, RANKS, cuts[1], blocks);
    dt_world_destroy(w);
    dt_scene_free(&scene);
}

static void hertz_mindlin_with_rolling(void) { pieces_give_the_serial_hash(DT_MODEL_HERTZ_MINDLIN, true, "Hertz-Mindlin with rolling"); }
static void eepa(void) { pieces_give_the_serial_hash(DT_MODEL_EEPA, false, "EEPA"); }

DT_TESTS(DT_TEST(hertz_mindlin_with_rolling), DT_TEST(eepa))
