/*
** Pieces of the hash blocks (hash_pieces.h): packed from a world's lists,
** digested in place when one piece is the whole block, merged by id
** first when a rank boundary cut the block.
**
** A merged block's contact records are sorted by (i, j): every particle's
** records come from the one piece that owns it, already in that order,
** and (i, j) is unique among pairs and among wall contacts (j carries the
** wall flag), so the sort gives the canonical order whatever the order of
** the pieces.
*/
#include "parallel/hash_pieces.h"

#include "engine/contact_record.h"

#include <stdlib.h>
#include <string.h>

enum { ARRAYS = 9 };  /* px .. wz: the three array groups' slices */

typedef struct piece_header {
    int32_t block, count;
    int64_t pair_bytes, wall_bytes;
} piece_header;

_Static_assert(sizeof(piece_header) == 24, "hash_pieces.h fixes the piece header at 24 bytes");

static piece_header header_of(const unsigned char *piece)
{
    piece_header h;
    memcpy(&h, piece, sizeof h);
    return h;
}

static size_t round_up_8(size_t size) { return (size + 7) & ~(size_t)7; }

int dt_hash_piece_block(const unsigned char *piece) { return header_of(piece).block; }

size_t dt_hash_piece_size(const unsigned char *piece)
{
    piece_header h = header_of(piece);
    return round_up_8(sizeof h + (size_t)h.count * (ARRAYS * sizeof(double) + sizeof(int32_t)) +
                      (size_t)(h.pair_bytes + h.wall_bytes));
}

static int32_t global_id(const int32_t *gid, int k) { return gid ? gid[k] : k; }

static bool packed(const uint8_t *owned, int k) { return !owned || owned[k]; }

/* The live contacts in `list` of the packed particles as particle i, their
** ids made global; `tag` marks wall contacts (whose j is a wall index). */
static int append_records(const dt_world *w, const dt_contact_list *list, uint32_t tag, const int32_t *gid,
                          const uint8_t *owned, int first, int end, dt_bytes *out)
{
    if (!list->count) return 0;
    size_t record = dt_contact_record_size(w);
    for (int k = first; k < end; k++) {
        if (!packed(owned, k)) continue;
        for (int c = list->start[k]; c < list->start[k + 1]; c++) {
            if (!list->touching[c]) continue;
            size_t at = out->size;
            if (dt_bytes_reserve(out, at + record)) return -1;
            dt_contact_record_put(list, c, tag, w->has_rolling, w->has_eepa, out->data + at);
            uint32_t ids[2] = {(uint32_t)global_id(gid, k),
                               tag ? (uint32_t)list->j[c] | tag : (uint32_t)global_id(gid, list->j[c])};
            memcpy(out->data + at, ids, sizeof ids);
            out->size = at + record;
        }
    }
    return 0;
}

int dt_hash_piece_pack(const dt_world *world, const int32_t *gid, const uint8_t *owned, int first, int end,
                       int block, dt_bytes *out)
{
    const dt_particles *p = &world->particles;
    const double *const arrays[ARRAYS] = {p->px, p->py, p->pz, p->vx, p->vy, p->vz, p->wx, p->wy, p->wz};
    int m = 0;
    for (int k = first; k < end; k++) m += packed(owned, k);
    size_t start = out->size, fixed = sizeof(piece_header) + (size_t)m * (ARRAYS * sizeof(double) + sizeof(int32_t));
    if (dt_bytes_reserve(out, start + fixed)) return -1;
    unsigned char *state = out->data + start + sizeof(piece_header);
    unsigned char *ids = state + (size_t)m * ARRAYS * sizeof(double);
    for (int k = first, q = 0; k < end; k++) {
        if (!packed(owned, k)) continue;
        for (int a = 0; a < ARRAYS; a++)
            memcpy(state + ((size_t)a * (size_t)m + (size_t)q) * sizeof(double), &arrays[a][k], sizeof(double));
        int32_t g = global_id(gid, k);
        memcpy(ids + (size_t)q * sizeof g, &g, sizeof g);
        q++;
    }
    out->size = start + fixed;
    piece_header h = {.block = block, .count = m};
    size_t before = out->size;
    if (append_records(world, &world->pp, 0, gid, owned, first, end, out)) return -1;
    h.pair_bytes = (int64_t)(out->size - before);
    before = out->size;
    if (append_records(world, &world->pw, DT_CONTACT_WALL_FLAG, gid, owned, first, end, out)) return -1;
    h.wall_bytes = (int64_t)(out->size - before);
    size_t padded = round_up_8(out->size - start);
    if (dt_bytes_reserve(out, start + padded)) return -1;
    memset(out->data + out->size, 0, start + padded - out->size);
    out->size = start + padded;
    memcpy(out->data + start, &h, sizeof h);
    return 0;
}

void dt_hash_scratch_free(dt_hash_scratch *s)
{
    dt_bytes_free(&s->arrays);
    dt_bytes_free(&s->filled);
    dt_bytes_free(&s->pairs);
    dt_bytes_free(&s->walls);
}

/* The parts of a piece. */
typedef struct piece_view {
    piece_header h;
    const double *state;          /* [9 count] */
    const unsigned char *ids;     /* i32 [count] */
    const unsigned char *pairs, *walls;
} piece_view;

static piece_view view_of(const unsigned char *piece)
{
    piece_view v = {.h = header_of(piece)};
    v.state = (const double *)(const void *)(piece + sizeof v.h);
    v.ids = piece + sizeof v.h + (size_t)v.h.count * ARRAYS * sizeof(double);
    v.pairs = v.ids + (size_t)v.h.count * sizeof(int32_t);
    v.walls = v.pairs + v.h.pair_bytes;
    return v;
}

static int32_t id_at(const piece_view *v, int q)
{
    int32_t g;
    memcpy(&g, v->ids + (size_t)q * sizeof g, sizeof g);
    return g;
}

/* Whether the piece is the whole block [lo, lo + len): then its bytes are
** the block's, as they lie. */
static bool whole_block(const piece_view *v, int lo, int len)
{
    if (v->h.count != len) return false;
    for (int q = 0; q < len; q++)
        if (id_at(v, q) != lo + q) return false;
    return true;
}

static int by_ids(const void *a, const void *b)
{
    uint32_t x[2], y[2];
    memcpy(x, a, sizeof x);
    memcpy(y, b, sizeof y);
    if (x[0] != y[0]) return x[0] < y[0] ? -1 : 1;
    return x[1] < y[1] ? -1 : (x[1] > y[1]);
}

/* The block [lo, lo + len) laid out whole from its pieces, in scratch. */
static int merge(const unsigned char *const *pieces, int count, int block, int lo, int len, size_t record_size,
                 dt_hash_scratch *s, dt_hash_block_bytes *out, dt_error *err)
{
    /* every buffer non-NULL, for memcpy and qsort of no bytes */
    if (dt_bytes_reserve(&s->arrays, (size_t)len * ARRAYS * sizeof(double)) ||
        dt_bytes_reserve(&s->filled, (size_t)len + 1) || dt_bytes_reserve(&s->pairs, 1) ||
        dt_bytes_reserve(&s->walls, 1))
        return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: out of memory", block);
    double *arrays = (double *)(void *)s->arrays.data;
    unsigned char *filled = s->filled.data;
    memset(filled, 0, (size_t)len);
    s->pairs.size = s->walls.size = 0;
    for (int k = 0; k < count; k++) {
        piece_view v = view_of(pieces[k]);
        if (v.h.block != block)
            return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: a piece of block %d among its pieces", block,
                           v.h.block);
        for (int q = 0; q < v.h.count; q++) {
            int32_t g = id_at(&v, q);
            int at = g - lo;
            if (at < 0 || at >= len || filled[at])
                return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: particle %d is %s", block, g,
                               at < 0 || at >= len ? "not in the block" : "in two of its pieces");
            filled[at] = 1;
            for (int a = 0; a < ARRAYS; a++)
                arrays[(size_t)a * (size_t)len + (size_t)at] = v.state[(size_t)a * (size_t)v.h.count + (size_t)q];
        }
        if (dt_bytes_append(&s->pairs, v.pairs, (size_t)v.h.pair_bytes) ||
            dt_bytes_append(&s->walls, v.walls, (size_t)v.h.wall_bytes))
            return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: out of memory", block);
    }
    for (int at = 0; at < len; at++)
        if (!filled[at])
            return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: particle %d is in none of its %d pieces", block,
                           lo + at, count);
    qsort(s->pairs.data, s->pairs.size / record_size, record_size, by_ids);
    qsort(s->walls.data, s->walls.size / record_size, record_size, by_ids);
    if (dt_bytes_append(&s->pairs, s->walls.data, s->walls.size))
        return dt_fail(err, DT_ERR_INTERNAL, "hash block %d: out of memory", block);
    *out = (dt_hash_block_bytes){.count = len, .arrays = {arrays, arrays + 3 * (size_t)len, arrays + 6 * (size_t)len},
                                 .contacts = s->pairs.data, .contact_bytes = s->pairs.size};
    return 0;
}

int dt_hash_pieces_digest(const unsigned char *const *pieces, int count, int block, int particles,
                          size_t record_size, dt_hash_scratch *scratch, uint64_t digest[DT_HASH_BLOCKED_GROUPS],
                          long *live, dt_error *err)
{
    int lo = block * DT_HASH_BLOCK, len = particles - lo < DT_HASH_BLOCK ? particles - lo : DT_HASH_BLOCK;
    dt_hash_block_bytes bytes;
    piece_view first = count == 1 ? view_of(pieces[0]) : (piece_view){0};
    if (count == 1 && first.h.block == block && whole_block(&first, lo, len)) {
        const double *a = first.state;
        bytes = (dt_hash_block_bytes){.count = len, .arrays = {a, a + 3 * (size_t)len, a + 6 * (size_t)len},
                                      .contacts = first.pairs,
                                      .contact_bytes = (size_t)(first.h.pair_bytes + first.h.wall_bytes)};
    } else if (merge(pieces, count, block, lo, len, record_size, scratch, &bytes, err)) {
        return -1;
    }
    dt_hash_block_digests(&bytes, digest);
    *live = (long)(bytes.contact_bytes / record_size);
    return 0;
}
