/*
** Snapshots: the full restartable state of a world as bytes, compressed
** with zstd (docs/trace-schema.md,
** "snapshots": the full state, contact history included, enough to
** restart bit-exactly).
**
** The uncompressed bytes, all little-endian, are
**   header (96 bytes)
**     0  magic "demtsnap"                 8  u32 format version (1)
**    12  u32 flags: 1 rolling, 2 EEPA, 4 arrays byte-shuffled
**    16  u64 step                        24  u32 particle count
**    28  u32 wall count                  32  u32 contact record size
**    36  u32 particle-pair contacts      40  u32 wall contacts
**    44  u32 arrays per particle (15)
**    48  u64 neighbour builds, 56 u64 normal clamps, 64 u64 Coulomb slides
**    72  u64 scene fingerprint: XXH3-64 of radius, mass, inverse inertia
**        and the time step, so that a snapshot is not restored onto another
**        scene that happens to have as many particles
**    80  u64 XXH3-64 of everything after the header
**    88  u64 XXH3-64 of header bytes 0..87
**   arrays: px py pz vx vy vz wx wy wz fx fy fz tx ty tz, each n doubles
**     (the forces because velocity Verlet's next half kick reads them);
**     with flag 4 each array is stored byte-shuffled: byte 0 of each of
**     its n doubles, then byte 1, ... (doubles of one field
**     share sign and exponent bytes, which zstd then finds as runs). A
**     moving bed's mantissas are close to random, so the gain is small:
**     1-2 % on a 300- and a 3000-particle bed, compressed to ~190 bytes
**     per particle at level 3 (raw: 120 per particle + contacts)
**   contacts: the live contacts as the canonical records of canonical.h
**     (particle pairs sorted by (i, j), then wall contacts by (i, wall)).
** Walls are not stored: a wall's state is a pure function of time.
**
** Restoring puts the arrays back, fills the contact lists with exactly the
** live contacts and rebuilds the neighbour lists, which carries their
** history into the new lists. Contact force slots are not stored: they are
** outputs of the next force evaluation, never inputs.
*/
#ifndef DT_TRACE_SNAPSHOT_H
#define DT_TRACE_SNAPSHOT_H

#include <stddef.h>
#include <stdint.h>

#include "engine/world_impl.h"
#include "trace/canonical.h"

#define DT_SNAPSHOT_VERSION 1u
#define DT_SNAPSHOT_HEADER_SIZE 96u
#define DT_SNAPSHOT_DEFAULT_LEVEL 3

/* Reused buffers of a writer that snapshots every so often. */
typedef struct dt_snapshot_buffers {
    dt_bytes raw;        /* the uncompressed snapshot */
    dt_bytes contacts;   /* canonical contact records */
    dt_bytes packed;     /* the zstd frame */
} dt_snapshot_buffers;

void dt_snapshot_buffers_free(dt_snapshot_buffers *b);

/* The world's state into b->raw (uncompressed), then compressed into
** b->packed at zstd `level`. */
int dt_snapshot_encode(const dt_world *world, dt_snapshot_buffers *b, dt_error *err);
int dt_snapshot_take(const dt_world *world, int level, dt_snapshot_buffers *b,
                     dt_error *err);

/* Restore from uncompressed bytes (as dt_snapshot_encode wrote them). */
int dt_world_restore_raw_snapshot(dt_world *world, const void *bytes, size_t size,
                                  dt_error *err);

/* Restore from a compressed snapshot (as dt_snapshot_take wrote it). Refuses,
** with a one-line message starting "snapshot: ", anything it does not
** understand: not zstd, wrong magic or version, another particle or wall
** count or physics, a different scene, a truncated or altered body. */
int dt_world_restore_snapshot(dt_world *world, const void *bytes, size_t size,
                              dt_error *err);

#endif
