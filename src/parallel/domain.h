/*
** The domain decomposition of an MPI run (parallel.h says why the bits are
** the serial engine's).
**
** A rank's local world holds, in global id order, the particles it owns and
** its ghosts: every particle whose x lies within the halo of its slab. The
** slabs are cut along x at every neighbour-list rebuild, from the counts of
** particles per column of the halo's width, so that each rank owns about
** N / ranks particles (the draw-down moves its bed from one compartment to
** another, and the cuts follow); the counts are summed over the ranks and
** every rank computes the same cuts from them. Between two rebuilds no
** particle moves by half the skin, so the particles a rank holds stay
** enough: the halo is the neighbour cell (the largest diameter and the skin).
**
** At a rebuild (exchange): every rank sends its owned particles, each with
** the live contacts it is particle i of (their history), to their new
** owners; then each owner sends them, with those contacts, to the ranks
** whose halo they are in. A rank keeps a received contact whose partner it
** holds. Every step before the forces, the owners send their ghosts'
** positions, velocities and angular velocities to the ranks that hold them.
**
** The local world's arrays are allocated for the whole bed (its count is
** the local one): simple, and a rank of a bed of 10^8 particles would size
** them by its share instead (docs/scaling.md).
*/
#ifndef DT_PARALLEL_DOMAIN_H
#define DT_PARALLEL_DOMAIN_H

#include <mpi.h>
#include <stdint.h>

#include "common/bytes.h"
#include "engine/world_impl.h"

/* What the ranks exchanged, summed over the run (this rank's sends). */
typedef struct dt_domain_volume {
    uint64_t steps;              /* ghost refreshes */
    uint64_t ghosts_sent;        /* particles sent as ghost refreshes, all steps */
    uint64_t exchanges;          /* rebuilds with migration */
    uint64_t migrated;           /* particles sent to a new owner, all exchanges */
    uint64_t borders;            /* particles sent as new ghosts, all exchanges */
    uint64_t exchange_bytes;     /* bytes of both, contact records included */
    uint64_t gathers;            /* steps whose whole state went to rank 0 */
    uint64_t gather_bytes;       /* bytes of it sent to rank 0 */
    uint64_t hashes;             /* steps hashed on the ranks (block_hash.h) */
    uint64_t digest_bytes;       /* block digests sent to rank 0 */
    uint64_t piece_bytes;        /* pieces of cut hash blocks sent to their holders */
    uint64_t piece_bytes_to_0;   /* those of them sent to rank 0 */
    uint64_t whole_blocks;       /* hash blocks digested from one rank's piece, all hashed steps */
} dt_domain_volume;

typedef struct dt_domain {
    MPI_Comm comm;
    int rank, size;
    dt_world *world;             /* the local world */
    int capacity;                /* particles its arrays hold: the whole bed's */
    int32_t *gid;                /* [capacity]: global id of local particle k (increasing) */
    uint8_t *owned;              /* [capacity]: 1 for an owned particle, 0 for a ghost */
    double halo;                 /* m: the halo's width along x, and the columns' */
    uint64_t ownership;          /* exchanges so far: who owns which particle changes only there */
    /* the slabs of the last exchange: rank r owns columns [cut[r], cut[r+1]) */
    double x0, column;
    int columns;
    int *cut;                    /* [size + 1] */
    /* the ghost refresh: owned particles to send, by destination; ghosts to
    ** fill, by source (local indices, in the order the owner sends them) */
    int *send_counts, *send_displs, *recv_counts, *recv_displs;  /* [size], in doubles */
    dt_bytes send_index, recv_index;   /* int32_t */
    dt_bytes send_buffer, recv_buffer; /* doubles */
    /* scratch of the exchange and the gather */
    dt_bytes rows[3], records[3];
    dt_domain_volume volume;
} dt_domain;

/* Partition `world` (the whole bed, every rank the same state) among the
** ranks and make it this rank's local world; installs the exchange stage.
** eval_step: the step at which the world's last forces were evaluated
** (its lists are rebuilt there). */
int dt_domain_start(dt_domain *d, MPI_Comm comm, dt_world *world, uint64_t eval_step, dt_error *err);
void dt_domain_free(dt_domain *d);

/* After a step: every rank sends its owned particles (and their live
** contacts) to rank 0, which puts them into `whole` (NULL on the other
** ranks): the particles and contacts a serial world would have (the
** caller brings its step, walls and statistics: session.c). */
int dt_domain_gather(dt_domain *d, dt_world *whole, dt_error *err);

#endif
