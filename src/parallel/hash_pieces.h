/*
** Pieces of the state hash's id blocks (trace/canonical.h): what the ranks
** of an MPI run send to the rank that digests a block it does not hold
** whole, and what that rank digests.
**
** A piece is one block's canonical bytes restricted to the particles one
** rank owns, with their global ids: so a block held whole is one piece,
** digested where it was packed, and a block a rank boundary cuts is the
** pieces of its owners, merged by id. Layout (host order, which the
** canonical bytes fix as little-endian); a piece's size is a multiple of
** 8, and a piece starts at a multiple of 8 in a buffer of pieces packed
** one after another, so that its doubles are read in place:
**
**   i32 block, i32 particles m, i64 pair-record bytes, i64 wall-record bytes
**   f64 [9 m]   px[m] py[m] pz[m] vx.. vy.. vz.. wx.. wy.. wz.. (id order)
**   i32 [m]     the particles' global ids, increasing
**   the pair records of those particles as particle i, by (i, j), then
**   their wall records by (i, wall), with global ids (engine/contact_record.h)
**   zero bytes up to a multiple of 8
**
** Nothing here knows about MPI (a unit test splits a serial world into
** pieces: tests/unit/test_hash_pieces.c).
*/
#ifndef DT_PARALLEL_HASH_PIECES_H
#define DT_PARALLEL_HASH_PIECES_H

#include <stddef.h>
#include <stdint.h>

#include "common/bytes.h"
#include "demtrace/errors.h"
#include "engine/world_impl.h"
#include "trace/canonical.h"

/* Append to `out` the piece of id block `block` that `world` holds: its
** particles k in [first, end) (local indices, in increasing global id)
** with owned[k] set (owned NULL: all of them), whose global ids are gid[k]
** (gid NULL: k), and their live contacts as particle i. -1 when out of
** memory. */
int dt_hash_piece_pack(const dt_world *world, const int32_t *gid, const uint8_t *owned, int first, int end,
                       int block, dt_bytes *out);

/* The block of the piece at `piece`, and its size in bytes (the next
** piece of a buffer starts there). */
int dt_hash_piece_block(const unsigned char *piece);
size_t dt_hash_piece_size(const unsigned char *piece);

/* Buffers reused from block to block by dt_hash_pieces_digest. */
typedef struct dt_hash_scratch {
    dt_bytes arrays, filled, pairs, walls;
} dt_hash_scratch;
void dt_hash_scratch_free(dt_hash_scratch *s);

/* The digests (DT_HASH_BLOCKED_GROUPS order) of id block `block` of a bed
** of `particles` particles, from its `count` pieces (any order) of a world
** whose contact records are record_size bytes; *live gets its live
** contacts. -1 with err (DT_ERR_INTERNAL) when the pieces do not hold
** every particle of the block exactly once, or when out of memory. */
int dt_hash_pieces_digest(const unsigned char *const *pieces, int count, int block, int particles,
                          size_t record_size, dt_hash_scratch *scratch, uint64_t digest[DT_HASH_BLOCKED_GROUPS],
                          long *live, dt_error *err);

#endif
