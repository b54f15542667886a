/*
** The state hash computed where the state is (block_hash.h).
*/
#include "parallel/block_hash.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void out_of_memory(const dt_domain *d)
{
    fprintf(stderr, "demtrace: rank %d: out of memory for the state hash's blocks\n", d->rank);
    MPI_Abort(d->comm, 2);
}

static void *allocated(const dt_domain *d, size_t count, size_t size)
{
    void *p = calloc(count + 1, size);
    if (!p) out_of_memory(d);
    return p;
}

static void reserve(const dt_domain *d, dt_bytes *b, size_t size)
{
    if (dt_bytes_reserve(b, size + 8)) out_of_memory(d);
}

/* Particles in block b of a bed of n. */
static int block_length(int b, int n)
{
    int lo = b * DT_HASH_BLOCK;
    return n - lo < DT_HASH_BLOCK ? n - lo : DT_HASH_BLOCK;
}

/* Who holds which block, what this rank sends where, and (rank 0) what it
** receives from whom. -1 with err when a block has no holder (its
** particles are not all owned). */
static int make_plan(dt_domain *d, dt_hash_plan *h, dt_error *err)
{
    int P = d->size, n = d->world->particles.count;
    if (!h->made) {
        h->blocks = dt_hash_block_count(d->capacity);
        h->first = allocated(d, (size_t)h->blocks + 1, sizeof(int));
        h->owned = allocated(d, (size_t)h->blocks, sizeof(int));
        h->holder = allocated(d, 2 * (size_t)h->blocks, sizeof(int));
        h->sends = allocated(d, (size_t)h->blocks, sizeof(int));
        h->held = allocated(d, (size_t)h->blocks, sizeof(int));
        h->piece_start = allocated(d, (size_t)h->blocks + 1, sizeof(int));
        h->send_bytes = allocated(d, 6 * (size_t)P, sizeof(int));
        h->send_displs = h->send_bytes + P;
        h->recv_bytes = h->send_bytes + 2 * P;
        h->recv_displs = h->send_bytes + 3 * P;
        h->row_counts = h->send_bytes + 4 * P;
        h->row_displs = h->send_bytes + 5 * P;
        h->made = true;
    }
    int B = h->blocks;
    for (int b = 0, k = 0; b <= B; b++) {
        while (k < n && d->gid[k] < b * DT_HASH_BLOCK) k++;
        h->first[b] = k;
    }
    /* (owned, rank) pairs: MAXLOC keeps the largest count, the lowest
    ** rank among equal ones; rank 0 offers only the blocks it owns whole */
    int *count_rank = h->holder;
    for (int b = 0; b < B; b++) {
        h->owned[b] = 0;
        for (int k = h->first[b]; k < h->first[b + 1]; k++) h->owned[b] += d->owned[k];
        bool offered = d->rank != 0 || h->owned[b] == block_length(b, d->capacity);
        count_rank[2 * b] = offered ? h->owned[b] : 0;
        count_rank[2 * b + 1] = d->rank;
    }
    MPI_Allreduce(MPI_IN_PLACE, count_rank, B, MPI_2INT, MPI_MAXLOC, d->comm);
    int rc = 0;
    for (int b = 0; b < B; b++) {
        bool owned = count_rank[2 * b] > 0;
        h->holder[b] = owned ? count_rank[2 * b + 1] : P;  /* in place: b reads 2 b and 2 b + 1 >= b */
        if (!owned && rc == 0)
            rc = dt_fail(err, DT_ERR_INTERNAL, "MPI: hash block %d has no holder: no rank but 0 owns a particle "
                         "of it, and rank 0 does not own it whole", b);
    }
    /* the pieces to send, grouped by holder (a counting sort: blocks stay
    ** in increasing order within a holder) */
    int *at = h->send_displs;  /* scratch here, set again at every hash */
    memset(at, 0, sizeof(int) * (size_t)P);
    h->send_count = h->held_count = 0;
    for (int b = 0; b < B; b++) {
        if (h->holder[b] == d->rank) h->held[h->held_count++] = b;
        else if (h->owned[b] && h->holder[b] < P) at[h->holder[b]]++, h->send_count++;
    }
    for (int s = 0, sum = 0; s < P; s++) {
        int c = at[s];
        at[s] = sum;
        sum += c;
    }
    for (int b = 0; b < B; b++)
        if (h->owned[b] && h->holder[b] != d->rank && h->holder[b] < P) h->sends[at[h->holder[b]]++] = b;
    if (d->rank == 0) {
        memset(h->row_counts, 0, sizeof(int) * (size_t)P);
        for (int b = 0; b < B; b++)
            if (h->holder[b] < P) h->row_counts[h->holder[b]] += DT_HASH_BLOCKED_GROUPS;
        for (int s = 0, sum = 0; s < P; s++) {
            h->row_displs[s] = sum;
            sum += h->row_counts[s];
        }
    }
    h->ownership = d->ownership;
    return rc;
}

/* The index of held block b, or -1. */
static int held_index(const dt_hash_plan *h, int b)
{
    int lo = 0, hi = h->held_count;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (h->held[mid] < b) lo = mid + 1;
        else hi = mid;
    }
    return lo < h->held_count && h->held[lo] == b ? lo : -1;
}

static void pack(dt_domain *d, const dt_hash_plan *h, int b, dt_bytes *out)
{
    if (dt_hash_piece_pack(d->world, d->gid, d->owned, h->first[b], h->first[b + 1], b, out)) out_of_memory(d);
}

/* The pieces of the other owners to the holders, this rank's own aside. */
static void exchange_pieces(dt_domain *d, dt_hash_plan *h)
{
    int P = d->size;
    h->own.size = h->out.size = 0;
    for (int q = 0; q < h->held_count; q++) pack(d, h, h->held[q], &h->own);
    memset(h->send_bytes, 0, sizeof(int) * (size_t)P);
    for (int q = 0; q < h->send_count; q++) {
        size_t before = h->out.size;
        pack(d, h, h->sends[q], &h->out);
        int holder = h->holder[h->sends[q]];
        h->send_bytes[holder] += (int)(h->out.size - before);
        if (holder == 0) d->volume.piece_bytes_to_0 += h->out.size - before;
    }
    for (int s = 0, sum = 0; s < P; s++) {
        h->send_displs[s] = sum;
        sum += h->send_bytes[s];
    }
    MPI_Alltoall(h->send_bytes, 1, MPI_INT, h->recv_bytes, 1, MPI_INT, d->comm);
    size_t total = 0;
    for (int s = 0; s < P; s++) {
        h->recv_displs[s] = (int)total;
        total += (size_t)h->recv_bytes[s];
    }
    reserve(d, &h->in, total);
    reserve(d, &h->out, 0);
    MPI_Alltoallv(h->out.data, h->send_bytes, h->send_displs, MPI_BYTE, h->in.data, h->recv_bytes, h->recv_displs,
                  MPI_BYTE, d->comm);
    h->in.size = total;
    d->volume.piece_bytes += h->out.size;
}

/* Every piece of `buffer` under its held block; *stray: a piece of a block
** this rank does not hold. The first pass counts, the second places. */
static void sort_pieces(dt_hash_plan *h, const dt_bytes *buffer, bool place, int *stray)
{
    for (size_t at = 0; at < buffer->size; at += dt_hash_piece_size(buffer->data + at)) {
        int q = held_index(h, dt_hash_piece_block(buffer->data + at));
        if (q < 0) {
            *stray = dt_hash_piece_block(buffer->data + at);
            continue;
        }
        if (place) ((const unsigned char **)(void *)h->pieces.data)[h->piece_start[q]++] = buffer->data + at;
        else h->piece_start[q + 1]++;
    }
}

/* The digests of the held blocks into h->rows; *live: their contacts. */
static int digest_held(dt_domain *d, dt_hash_plan *h, long *live, dt_error *err)
{
    int stray = -1;
    memset(h->piece_start, 0, sizeof(int) * ((size_t)h->held_count + 1));
    sort_pieces(h, &h->own, false, &stray);
    sort_pieces(h, &h->in, false, &stray);
    for (int q = 0; q < h->held_count; q++) h->piece_start[q + 1] += h->piece_start[q];
    reserve(d, &h->pieces, sizeof(const unsigned char *) * (size_t)h->piece_start[h->held_count]);
    sort_pieces(h, &h->own, true, &stray);
    sort_pieces(h, &h->in, true, &stray);
    /* placing moved each start to the next block's: back by one */
    for (int q = h->held_count; q > 0; q--) h->piece_start[q] = h->piece_start[q - 1];
    h->piece_start[0] = 0;
    reserve(d, &h->rows, sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS * (size_t)h->held_count);
    uint64_t *rows = (uint64_t *)(void *)h->rows.data;
    *live = 0;
    int rc = stray >= 0 ? dt_fail(err, DT_ERR_INTERNAL, "MPI: rank %d received a piece of hash block %d, which "
                                  "it does not hold", d->rank, stray)
                        : 0;
    for (int q = 0; q < h->held_count; q++) {
        int b = h->held[q], count = h->piece_start[q + 1] - h->piece_start[q];
        long block_live = 0;
        uint64_t *row = rows + (size_t)q * DT_HASH_BLOCKED_GROUPS;
        memset(row, 0, sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS);
        const unsigned char *const *sorted = (const unsigned char *const *)(const void *)h->pieces.data;
        if (rc == 0 && dt_hash_pieces_digest(sorted + h->piece_start[q], count, b, d->capacity,
                                             dt_contact_record_size(d->world), &h->scratch, row, &block_live, err))
            rc = -1;
        *live += block_live;
        if (h->owned[b] == block_length(b, d->capacity)) d->volume.whole_blocks++;
    }
    return rc;
}

int dt_domain_hash(dt_domain *d, dt_hash_plan *h, dt_state_hash *out, dt_error *err)
{
    int rc = 0;
    if (!h->made || h->ownership != d->ownership) rc = make_plan(d, h, err);
    exchange_pieces(d, h);
    long live = 0;
    if (rc == 0) rc = digest_held(d, h, &live, err);
    else reserve(d, &h->rows, sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS * (size_t)h->held_count);

    /* the digests to rank 0, in the order of the blocks each rank holds */
    int P = d->size, B = h->blocks, mine = DT_HASH_BLOCKED_GROUPS * h->held_count;
    if (d->rank == 0) reserve(d, &h->all_rows, sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS * (size_t)B);
    MPI_Gatherv(h->rows.data, mine, MPI_UINT64_T, d->rank == 0 ? h->all_rows.data : NULL, h->row_counts,
                h->row_displs, MPI_UINT64_T, 0, d->comm);
    int64_t contacts = live, all_contacts = 0;
    MPI_Reduce(&contacts, &all_contacts, 1, MPI_INT64_T, MPI_SUM, 0, d->comm);
    int failed = rc ? d->rank : P, first_failed = P;
    MPI_Reduce(&failed, &first_failed, 1, MPI_INT, MPI_MIN, 0, d->comm);
    d->volume.hashes++;
    if (d->rank != 0) {
        d->volume.digest_bytes += sizeof(uint64_t) * (uint64_t)mine;
        return rc;
    }
    if (rc) return rc;
    if (first_failed != P)
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: rank %d of %d found the hash blocks' pieces inconsistent "
                       "(its message is on stderr)", first_failed, P);
    reserve(d, &h->digests, sizeof(uint64_t) * DT_HASH_BLOCKED_GROUPS * (size_t)B);
    const uint64_t *all = (const uint64_t *)(const void *)h->all_rows.data;
    uint64_t *digest = (uint64_t *)(void *)h->digests.data;
    int *cursor = h->send_displs;  /* free until the next hash */
    memcpy(cursor, h->row_displs, sizeof(int) * (size_t)P);
    for (int b = 0; b < B; b++) {
        int s = h->holder[b];
        for (int g = 0; g < DT_HASH_BLOCKED_GROUPS; g++) digest[(size_t)g * (size_t)B + (size_t)b] = all[cursor[s] + g];
        cursor[s] += DT_HASH_BLOCKED_GROUPS;
    }
    dt_state_hash_from_digests(d->world, d->capacity, digest, (long)all_contacts, out);
    return 0;
}

void dt_hash_plan_free(dt_hash_plan *h)
{
    free(h->first);
    free(h->owned);
    free(h->holder);
    free(h->sends);
    free(h->held);
    free(h->piece_start);
    free(h->send_bytes);
    dt_bytes_free(&h->pieces);
    dt_bytes_free(&h->own);
    dt_bytes_free(&h->out);
    dt_bytes_free(&h->in);
    dt_bytes_free(&h->rows);
    dt_bytes_free(&h->all_rows);
    dt_bytes_free(&h->digests);
    dt_hash_scratch_free(&h->scratch);
    memset(h, 0, sizeof *h);
}
