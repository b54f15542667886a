/*
** Canonical state bytes and the per-step state hash (docs/trace-schema.md, "steps").
**
** The canonical bytes of a state are five field groups, each a fixed layout
** of little-endian values in particle-id order:
**   positions   px[0..n), py[0..n), pz[0..n)                 (doubles)
**   velocities  vx.., vy.., vz..
**   rotations   wx.., wy.., wz..
**   walls       per wall: point[3], velocity[3]
**   contacts    every live contact, particle pairs first sorted by (i, j),
**               then wall contacts sorted by (i, wall): u32 i, u32 j (wall
**               contacts: j | 0x80000000), spring[3], then rolling[3] when
**               the scene has rolling resistance, then the EEPA history
**               (delta_e, delta_p^m, delta_prev, F_min, k_a: doubles;
**               branch: i32; 4 zero bytes) when it has EEPA.
** The particle groups (positions, velocities, rotations, contacts) are
** hashed by id blocks, so that a group's hash can be computed in parts (by
** several workers, or by ranks that each hold some blocks): block b holds
** particles [b B, (b + 1) B) with B = DT_HASH_BLOCK, the last block the
** rest (a state of n particles has ceil(n / B) blocks, none when n = 0).
** A block's digest is XXH3-64 of the group's bytes restricted to the block:
** for an array group the three slices (px[lo..hi), py[lo..hi), pz[lo..hi)),
** for the contacts the records whose particle i lies in the block (its
** particle pairs by (i, j), then its wall contacts by (i, wall)). The
** group's hash is XXH3-64 of the sequence of its blocks' digests (u64
** little-endian, block order). The walls group is XXH3-64 of its bytes.
** The step hash is XXH3-64 of a 32-byte
** header (the ASCII tag "demtrace", format version u32, particle count u32,
** step u64, wall count u32, live contact count u32) followed by the five
** group hashes in the order above: a two-level hash, so that a divergence
** can be attributed to the group that diverged while each byte is hashed
** once.
**
** Version 1 hashed each group as one XXH3 stream over all of its bytes,
** which only a process holding the whole state can compute; version 2
** (the id blocks) hashes the same canonical bytes, so a state has the same
** bytes, snapshots and dt_canonical_contacts() output under both.
**
** Floating-point values are hashed as their IEEE-754 bits, so -0.0 and 0.0
** differ and every NaN payload is itself.
*/
#ifndef DT_TRACE_CANONICAL_H
#define DT_TRACE_CANONICAL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/bytes.h"
#include "demtrace/errors.h"
#include "demtrace/trace.h"
#include "engine/contact_record.h"
#include "engine/world_impl.h"

#define DT_CANONICAL_VERSION 2u

/* Particles per id block of the hash (above). A power of two, fixed by the
** format: changing it changes every hash. 1024 gives the 1,750-pellet
** draw-down two blocks per group, so that two workers share each group. */
#define DT_HASH_BLOCK 1024

typedef struct dt_state_hash {
    uint64_t step;
    uint64_t state;                   /* the step hash */
    uint64_t group[DT_HASH_GROUPS];   /* dt_hash_group order */
} dt_state_hash;

/* Bytes of one live-contact record of this world. */
size_t dt_contact_record_size(const dt_world *world);

/* The contacts group's bytes into `out` (cleared first); returns the number
** of live contacts, or -1 when out of memory. */
long dt_canonical_contacts(const dt_world *world, dt_bytes *out);

/* Hash the world's current state. The contacts group is hashed as the
** XXH3 stream of the same bytes dt_canonical_contacts() writes: from the
** records the force kernels kept for this step when there are any, from
** the lists otherwise. With several workers the blocks are hashed on
** different workers (a block's digest does not depend on which). Returns
** 0, or -1 when out of memory or when the world's state is not in it (an
** MPI run's rank 0 between gathers: world_impl.h, state_elsewhere). */
int dt_state_hash_compute(const dt_world *world, dt_state_hash *out);

/* The hash of the world's step as the trace records it: computed from the
** world, or, when its state is on the ranks of an MPI run, the one the
** ranks computed for this step (world->remote_hash). -1 with err when out
** of memory, or when the ranks computed none for this step: an output
** read a step whose needs the run loop did not declare (demtrace/run.h). */
int dt_state_hash_of_step(const dt_world *world, dt_state_hash *out, dt_error *err);
/* Whether dt_state_hash_of_step can answer for the world's step. */
bool dt_state_hash_available(const dt_world *world);

/* ---- the hash from parts of the state (an MPI run's ranks) ----
** A process that holds only some particles digests the blocks it holds
** whole and the blocks it assembled from the pieces the others sent
** (src/parallel/hash_pieces.h); one process forms the step hash from all
** the digests. These are the two levels of dt_state_hash_compute, so the
** result is its value bit for bit. */

/* The blocked groups in the order of a block's digests: positions,
** velocities, rotations, contacts (the walls group is not blocked). */
#define DT_HASH_BLOCKED_GROUPS 4

/* Id blocks of a state of `particles` particles. */
int dt_hash_block_count(int particles);

/* One id block's canonical bytes laid out whole: for each array group its
** slices x[count], y[count], z[count] one after the other, and the
** block's contact records (its pairs by (i, j), then its wall contacts by
** (i, wall)) with global ids. */
typedef struct dt_hash_block_bytes {
    int count;                      /* particles in the block */
    const double *arrays[3];        /* positions, velocities, rotations: [3 count] each */
    const unsigned char *contacts;
    size_t contact_bytes;
} dt_hash_block_bytes;

/* The block's digests, in DT_HASH_BLOCKED_GROUPS order. */
void dt_hash_block_digests(const dt_hash_block_bytes *block, uint64_t digest[DT_HASH_BLOCKED_GROUPS]);

/* The step hash from the digests of every block of a bed of `particles`
** particles (digest[g * blocks + b]: group g, block b) with `live` live
** contacts, and the walls and step of `world` (any world of the run at
** this step: walls are on every rank). */
void dt_state_hash_from_digests(const dt_world *world, int particles, const uint64_t *digest, long live,
                                dt_state_hash *out);

#endif
