/*
** The state hash of an MPI run computed where the state is
** (docs/scaling.md): every rank digests the id blocks of the hash
** (trace/canonical.h) that it holds, and rank 0 receives only the digests,
** 32 bytes a block, instead of the state.
**
** Block b is digested by its holder: the rank that owns it whole, or for a
** block that a slab boundary cuts, the rank other than 0 that owns most of
** its particles (the lowest of those that own as many). A block held whole
** is digested where it is, from a piece packed in place; every other
** owner of a cut block sends its piece (hash_pieces.h) to the holder,
** which merges the pieces by id. The largest owner moves the fewest
** particles; rank 0, which also writes the outputs, receives no piece. Rank
** 0 knows who holds which block, so the digests travel without their block
** numbers, and forms the step hash from them with the walls of its own
** part (every rank has every wall): the serial hash, bit for bit.
**
** Who holds which block depends only on who owns which particle, which
** changes only at an exchange (domain.h): the plan is made again after
** each, with one allreduce of a pair of ints per block.
*/
#ifndef DT_PARALLEL_BLOCK_HASH_H
#define DT_PARALLEL_BLOCK_HASH_H

#include <stdbool.h>
#include <stdint.h>

#include "parallel/domain.h"
#include "parallel/hash_pieces.h"
#include "trace/canonical.h"

typedef struct dt_hash_plan {
    bool made;
    uint64_t ownership;          /* the domain's ownership it was made for */
    int blocks;                  /* the bed's id blocks */
    int *first;                  /* [blocks + 1]: each block's first local particle (local ids follow global ids) */
    int *owned;                  /* [blocks]: the block's particles this rank owns */
    int *holder;                 /* [blocks]: the rank that digests it ([2 blocks]: scratch of the plan) */
    int *sends, send_count;      /* the blocks this rank sends pieces of, grouped by holder in rank order */
    int *held, held_count;       /* the blocks it digests, increasing */
    int *piece_start;            /* [held_count + 1]: each held block's pieces in `pieces` */
    dt_bytes pieces;             /* const unsigned char *: the pieces by held block */
    int *send_bytes, *send_displs, *recv_bytes, *recv_displs;  /* [size] */
    int *row_counts, *row_displs;  /* [size], rank 0: the digests each rank sends, in uint64s */
    dt_bytes own, out, in;       /* pieces: of the blocks it holds, to send, received */
    dt_bytes rows, all_rows, digests;  /* uint64: its digests; rank 0: every rank's, then by group and block */
    dt_hash_scratch scratch;
} dt_hash_plan;

/* Every rank, after a step: the state hash of the ranks' state; rank 0
** gets it in *out (NULL elsewhere). -1 with err when the pieces did not
** add up to the bed (on rank 0 whichever rank found it; on a rank that
** found it, its own finding). Out of memory ends the job (MPI_Abort): a
** rank cannot leave the collectives half-way, and the trace keeps its
** last committed snapshot as when a rank dies. */
int dt_domain_hash(dt_domain *d, dt_hash_plan *plan, dt_state_hash *out, dt_error *err);
void dt_hash_plan_free(dt_hash_plan *plan);

#endif
