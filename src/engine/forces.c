/*
** Contact forces: every listed contact evaluated once (its history and
** slots updated), and each particle's total force summed in the canonical
** order.
**
** The canonical order. Particle k's force is m g, then its particle
** contacts by increasing partner id (the pairs (i, k), i < k, by increasing
** i, then its own pairs (k, j) by increasing j), then its wall contacts by
** wall index. Pairs are listed sorted by (i, j), so walking the rows in
** order and adding each pair's force to both of its particles as it is
** evaluated produces exactly that order, and x + (-y) is exactly x - y.
**
** Deterministic mode, W workers. Worker w owns a contiguous range of rows
** [b, e) (particles; the split follows the workers' measured time, which
** cannot change a bit since the order below holds for any split) and sums its
** particles itself, so no gather pass and no reverse index are needed:
**   A. the "outgoing" pairs, (i, j) with j at or past the end of i's
**      owner's rows, are evaluated (their results kept, not summed); the
**      rows before the last worker's are split among all the workers for
**      this, each keeping a list in list order, so that no worker waits
**      at the barrier while the others evaluate (split_outgoing);
**   -- barrier --
**   B. it starts its particles at m g, adds the outgoing pairs that end in
**      [b, e) (for a given j these come by increasing i: the lists in
**      worker order are in list order), then walks its rows in order, in
**      blocks: a block's touching inner pairs and wall contacts are
**      gathered into batches and evaluated (below), then each row of the
**      block is summed: its inner pairs added to both particles, its
**      outgoing pairs' results added to i, then its wall contacts added
**      to i.
** Every particle receives its terms in the canonical order, so the bits
** are those of one worker (for which A is empty) for any W.
**
** Evaluation. A contact's force depends only on the state before the step,
** never on a sum, so evaluating contacts ahead of the sums changes no bit.
** Touching contacts are gathered into the lanes of a batch
** (engine/contact_batch.h), the pair geometry and the contact law run as
** vector loops over the lanes, and the updated history goes back into the
** contacts. A particle pair's force and torques are copied from the lanes,
** a column at a time, into the worker's results in evaluation order (the
** block's live list, or its outgoing list), and the sums read them there;
** a wall contact's go into its slots, which the sums read.
**
** Non-deterministic mode: workers own contiguous ranges of pairs (and of
** particles for the wall contacts), evaluate them in batches the same way
** and add into the accumulators with atomics, in whatever order the
** schedule produces.
**
** One kernel set per (eepa, rolling) combination is instantiated with
** constant flags; the law is looked up at each evaluation from the world's
** convention rules and flags (contact_batch.c, a table).
**
** On a step the trace will hash, each worker also appends the canonical
** record of every live contact it owns to its own buffer, in list order;
** the workers' ranges are contiguous in list order, so the buffers
** concatenated in worker order are the contacts group's bytes for any
** thread count.
*/
#include "engine/atomic_add.h"
#include "engine/contact_batch.h"
#include "engine/contact_gather.h"
#include "engine/contact_record.h"
#include "common/clock.h"
#include "common/pool.h"
#include "engine/world_impl.h"
#include "models/contact_law.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* Accumulation into the particle: atomic when several workers may add to
** the same particle (non-deterministic mode), plain otherwise. */
__attribute__((always_inline)) static inline void add_to_particle(dt_particles *p, int k, const double f[3], const double t[3], bool atomic)
{
    if (atomic) {
        dt_atomic_add(&p->fx[k], f[0]);
        dt_atomic_add(&p->fy[k], f[1]);
        dt_atomic_add(&p->fz[k], f[2]);
        dt_atomic_add(&p->tx[k], t[0]);
        dt_atomic_add(&p->ty[k], t[1]);
        dt_atomic_add(&p->tz[k], t[2]);
        return;
    }
    p->fx[k] += f[0]; p->fy[k] += f[1]; p->fz[k] += f[2];
    p->tx[k] += t[0]; p->ty[k] += t[1]; p->tz[k] += t[2];
}

/* The results of the particle pairs a pass evaluated, by position in
** evaluation order: nine columns of a worker's buffer (force on i, torque
** on i, torque on j). */
typedef struct pair_results {
    double *fx, *fy, *fz, *tix, *tiy, *tiz, *tjx, *tjy, *tjz;
} pair_results;

/* The columns of a results buffer (none before its first reserve). */
static pair_results results_columns(const dt_bytes *buffer)
{
    double *d = (double *)buffer->data;
    if (!d) return (pair_results){0};
    size_t n = buffer->capacity / (9 * sizeof(double));
    return (pair_results){d, d + n, d + 2 * n, d + 3 * n, d + 4 * n, d + 5 * n, d + 6 * n, d + 7 * n, d + 8 * n};
}

/* Room in `buffer` for `count` pairs' results, and their columns; when it
** cannot grow the worker is marked failed (the evaluation returns -1). A
** reserve may move the columns: only between passes, never while they
** hold results still to be summed. */
static bool reserve_results(dt_force_work *work, dt_bytes *buffer, int count, pair_results *r)
{
    if (dt_bytes_reserve(buffer, 9 * sizeof(double) * (size_t)count)) {
        work->failed = true;
        return false;
    }
    *r = results_columns(buffer);
    return true;
}

/* Result c's share of j: minus the force on i, and the torque on j. */
__attribute__((always_inline)) static inline void add_result_to_j(dt_particles *p, int j, const pair_results *r,
                                                                  int c, bool atomic)
{
    double minus_f[3] = {-r->fx[c], -r->fy[c], -r->fz[c]};
    double t[3] = {r->tjx[c], r->tjy[c], r->tjz[c]};
    add_to_particle(p, j, minus_f, t, atomic);
}

/* Result c's force and torque on i added to i's running sum. */
__attribute__((always_inline)) static inline void add_result(double f[3], double t[3], const pair_results *r, int c)
{
    f[0] += r->fx[c]; f[1] += r->fy[c]; f[2] += r->fz[c];
    t[0] += r->tix[c]; t[1] += r->tiy[c]; t[2] += r->tiz[c];
}

/* Wall contact k's force and torque on i added to i's running sum. */
__attribute__((always_inline)) static inline void add_slot(double f[3], double t[3], const dt_contact_list *list, int k)
{
    const double *fk = &list->force[3 * k], *tk = &list->torque_i[3 * k];
    f[0] += fk[0]; f[1] += fk[1]; f[2] += fk[2];
    t[0] += tk[0]; t[1] += tk[1]; t[2] += tk[2];
}

void dt_gravity_only_range(dt_world *world, int begin, int end)
{
    dt_particles *p = &world->particles;
    const double *g = world->gravity;
    for (int k = begin; k < end; k++) {
        double m = p->mass[k];
        p->fx[k] = m * g[0]; p->fy[k] = m * g[1]; p->fz[k] = m * g[2];
        p->tx[k] = 0; p->ty[k] = 0; p->tz[k] = 0;
    }
}

/* One worker's evaluation: its two batches (particle pairs, wall contacts),
** the law they run, where the pairs' results go, and what it writes
** besides the slots. */
typedef struct force_output {
    dt_contact_batch *pairs, *walls;
    dt_batch_law law;
    pair_results results;    /* the pass's pairs' results ... */
    int evaluated;           /* ... of which this many are in */
    double slides, clamps;   /* counts (exact in a double), summed from the lanes' 0 and 1 */
    unsigned char *pair_record, *wall_record;  /* next record, or NULL: keep none */
} force_output;

/* The particle pairs [k, k_end) of row `a` that touch, appended in list
** order to `live` from position `count`, which has room for them all;
** returns the new count. No branch on each pair: whether a listed pair
** touches follows no pattern a branch predictor can learn. A pair that
** stopped touching has its slots cleared after the loop, the rare row
** that has one being tested again: a call inside the loop would make the
** compiler reload every array pointer for each pair. */
__attribute__((always_inline)) static inline int touching_pairs(dt_world *world, const dt_row_particle *a, int k,
                                                                int k_end, int32_t *live, int count)
{
    dt_contact_list *pp = &world->pp;
    const double *px = world->particles.px, *py = world->particles.py, *pz = world->particles.pz;
    const double *radius = world->particles.radius;
    const int32_t *partner = pp->j;
    const uint8_t *touching = pp->touching;
    bool stopped = false;
    for (int q = k; q < k_end; q++) {
        bool now = dt_touches(px, py, pz, radius, a, partner[q]);
        stopped |= !now & (touching[q] != 0);
        live[count] = q;
        count += now;
    }
    if (stopped)
        for (int q = k; q < k_end; q++)
            if (touching[q] && !dt_touches(px, py, pz, radius, a, partner[q])) dt_contact_clear(pp, q);
    return count;
}

/* Wall contact k of row `a`: its geometry into the next lane of the walls'
** batch (which has room) when it touches (engine/contact_gather.h), its
** slots cleared when it stopped touching. */
__attribute__((always_inline)) static inline void collect_wall(dt_world *world, const dt_row_particle *a, int k,
                                                               const bool rolling, dt_contact_batch *b)
{
    if (!dt_gather_wall(world, a, k, rolling, b) && world->pw.touching[k]) dt_contact_clear(&world->pw, k);
}

/* The law over a batch, the updated history into its contacts (and its
** counts into `out`). The list's arrays are read into locals first: the
** store to `touching`, a byte, might otherwise alias every pointer and
** make the compiler reload them for each contact. */
__attribute__((always_inline)) static inline void evaluate_batch(const dt_world *world, dt_contact_list *list,
                                                                 dt_contact_batch *b, const bool rolling,
                                                                 force_output *out)
{
    out->law(world, list, b);
    uint8_t *touching = list->touching;
    double *spring = list->spring, *moment = list->rolling;
    double *overlap = list->overlap, *fn_elastic = list->fn_elastic, *fn_total = list->fn_total;
    double slides = out->slides, clamps = out->clamps;
    const uint8_t *counted = world->counted;
    const int32_t *first = list->i;
    for (int l = 0; l < b->count; l++) {
        int k = b->contact[l];
        double counts = counted ? (double)counted[first[k]] : 1.0;
        slides += counts * b->slides[l];
        clamps += counts * b->clamps[l];
        double *s = &spring[3 * k];
        s[0] = b->sx[l]; s[1] = b->sy[l]; s[2] = b->sz[l];
        if (rolling) {
            double *m = &moment[3 * k];
            m[0] = b->rx[l]; m[1] = b->ry[l]; m[2] = b->rz[l];
        }
        touching[k] = 1;
        overlap[k] = b->overlap[l];
        fn_elastic[k] = b->fn_elastic[l];
        fn_total[k] = b->fn_total[l];
    }
    out->slides = slides;
    out->clamps = clamps;
}

/* Evaluate the collected particle pairs (their geometry, the law, their
** results copied into out->results) and wall contacts (their results into
** their slots); the batches are then empty. */
__attribute__((always_inline)) static inline void evaluate_batches(dt_world *world, const bool rolling,
                                                                   force_output *out)
{
    dt_contact_batch *b = out->pairs;
    if (b->count) {
        dt_batch_pair_geometry(b);
        evaluate_batch(world, &world->pp, b, rolling, out);
        const pair_results *r = &out->results;
        size_t n = sizeof(double) * (size_t)b->count;
        int at = out->evaluated;
        memcpy(&r->fx[at], b->fx, n); memcpy(&r->fy[at], b->fy, n); memcpy(&r->fz[at], b->fz, n);
        memcpy(&r->tix[at], b->tix, n); memcpy(&r->tiy[at], b->tiy, n); memcpy(&r->tiz[at], b->tiz, n);
        memcpy(&r->tjx[at], b->tjx, n); memcpy(&r->tjy[at], b->tjy, n); memcpy(&r->tjz[at], b->tjz, n);
        out->evaluated += b->count;
        b->count = 0;
    }
    b = out->walls;
    if (b->count) {
        dt_contact_list *pw = &world->pw;
        evaluate_batch(world, pw, b, rolling, out);
        for (int l = 0; l < b->count; l++) {
            double *f = &pw->force[3 * b->contact[l]], *t = &pw->torque_i[3 * b->contact[l]];
            f[0] = b->fx[l]; f[1] = b->fy[l]; f[2] = b->fz[l];
            t[0] = b->tix[l]; t[1] = b->tiy[l]; t[2] = b->tiz[l];
        }
        b->count = 0;
    }
}

/* Split the rows among the workers: worker w ends at the first row whose
** pair count reaches share_end[w] of the list. Any split gives the same
** bits (the canonical order does not depend on it), so the shares may
** follow measured time (rebalance_rows). */
static void split_rows(dt_world *world, int workers)
{
    int n = world->particles.count;
    dt_force_work *work = world->force_work;
    int begin = 0;
    for (int w = 0; w < workers; w++) {
        int end = n;
        if (w < workers - 1) {
            long long target = (long long)(work[w].share_end * world->pp.count);
            int lo = begin, hi = n;  /* the first row r >= begin with start[r] >= target */
            while (lo < hi) {
                int mid = lo + (hi - lo) / 2;
                if (world->pp.start[mid] >= target) hi = mid;
                else lo = mid + 1;
            }
            end = lo;
        }
        work[w].first_row = begin;
        work[w].end_row = end;
        begin = end;
    }
}

/* Split the rows that can have outgoing pairs (all but the last worker's)
** among all the workers for phase A, so that no worker waits at the
** barrier while another evaluates: where the last evaluation put equal
** parts of phase A's cost (measure_outgoing; at the first, worker 0 takes
** them all). Any split gives the same bits: an evaluation depends only on
** the state before the step. */
static void split_outgoing(dt_world *world, int workers)
{
    dt_force_work *work = world->force_work;
    int rows = work[workers - 1].first_row, begin = 0;
    for (int w = 0; w < workers; w++) {
        int end = w < workers - 1 ? rows - work[w + 1].outgoing_split : rows;
        end = end < begin ? begin : end > rows ? rows : end;
        work[w].outgoing_first = begin;
        work[w].outgoing_end = end;
        begin = end;
    }
}

/* Phase A's cost of a touching outgoing pair (its test, evaluation and
** the listed pairs around it that do not touch) in rows scanned for
** outgoing pairs: about 340 and 24 instructions (callgrind, the flowing
** bench bed on two threads). */
#define OUTGOING_PAIR_ROWS 14

/* Worker w's phase A rows start at row `split`, kept between lo and hi,
** in rows below the last worker's first row: the outgoing pairs crowd
** below that boundary while the ids still follow the positions, and the
** boundary moves with the time-balanced shares. */
static void set_split(dt_force_work *work, int w, long long rows, long long split, long long lo, long long hi)
{
    split = split < lo ? lo : split > hi ? hi : split;
    work[w].outgoing_split = (int)(rows - split);
}

/* After phase A: where each worker's phase A rows should start next time,
** at its quantile of phase A's cost, taken as one per row scanned and
** OUTGOING_PAIR_ROWS per touching outgoing pair. */
static void measure_outgoing(dt_world *world, int workers)
{
    dt_force_work *work = world->force_work;
    long long rows = work[workers - 1].first_row, total = rows, m = 0, previous = 0;
    for (int u = 0; u < workers; u++) total += (long long)OUTGOING_PAIR_ROWS * work[u].outgoing_count;
    int w = 1;
    for (int u = 0; u < workers; u++) {
        const int32_t *outgoing = (const int32_t *)work[u].outgoing.data;
        for (int o = 0; o < work[u].outgoing_count; o++, m++) {
            long long row = world->pp.i[outgoing[o]];
            for (; w < workers && row + OUTGOING_PAIR_ROWS * m >= total * w / workers; w++)
                set_split(work, w, rows, total * w / workers - OUTGOING_PAIR_ROWS * m, previous, row);
            previous = row;
        }
    }
    for (; w < workers; w++) set_split(work, w, rows, total * w / workers - OUTGOING_PAIR_ROWS * m, previous, rows);
}

/* Move the shares towards equal time: each worker's share of the list is
** taken to cost its measured seconds uniformly, and the boundaries go half
** way to where that cost model puts equal parts (half way: the cost of a
** row changes as the bed moves, and a full step would chase noise). */
static void rebalance_rows(dt_world *world, int workers)
{
    dt_force_work *work = world->force_work;
    double total = 0.0;
    for (int w = 0; w < workers; w++) total += work[w].seconds;
    if (!(total > 0.0)) return;
    int w = 0;
    double start = 0.0, cost_before = 0.0;
    for (int k = 1; k < workers; k++) {
        double wanted = total * k / workers;
        while (w < workers - 1 && cost_before + work[w].seconds < wanted) {
            cost_before += work[w].seconds;
            start = work[w].share_end;
            w++;
        }
        double width = work[w].share_end - start;
        double into = work[w].seconds > 0.0 ? (wanted - cost_before) / work[w].seconds : 0.0;
        work[k - 1].ideal_end = start + width * (into < 0.0 ? 0.0 : into > 1.0 ? 1.0 : into);
    }
    for (int k = 0; k < workers - 1; k++) work[k].share_end = 0.5 * work[k].share_end + 0.5 * work[k].ideal_end;
}


__attribute__((always_inline)) static inline void collect_wall_room(dt_world *world, const dt_row_particle *a, int k,
                                                                    const bool rolling, force_output *out)
{
    if (out->walls->count == DT_BATCH_LANES) evaluate_batches(world, rolling, out);
    collect_wall(world, a, k, rolling, out->walls);
}

/* Non-deterministic mode: add the evaluated batches with atomics (and keep
** their records, in list order). */
__attribute__((always_inline)) static inline void evaluate_and_add_atomically(dt_world *world, const bool eepa,
                                                                         const bool rolling, force_output *out)
{
    dt_particles *p = &world->particles;
    dt_contact_list *pp = &world->pp, *pw = &world->pw;
    dt_contact_batch *pairs = out->pairs, *walls = out->walls;
    int pair_count = pairs->count, wall_count = walls->count;
    const pair_results *r = &out->results;
    out->evaluated = 0;
    evaluate_batches(world, rolling, out);
    for (int l = 0; l < pair_count; l++) {
        int k = pairs->contact[l];
        double f[3] = {r->fx[l], r->fy[l], r->fz[l]}, t[3] = {r->tix[l], r->tiy[l], r->tiz[l]};
        add_to_particle(p, pp->i[k], f, t, true);
        add_result_to_j(p, pp->j[k], r, l, true);
        if (out->pair_record) out->pair_record = dt_contact_record_put(pp, k, 0, rolling, eepa, out->pair_record);
    }
    for (int l = 0; l < wall_count; l++) {
        int k = walls->contact[l];
        add_to_particle(p, pw->i[k], &pw->force[3 * k], &pw->torque_i[3 * k], true);
        if (out->wall_record)
            out->wall_record = dt_contact_record_put(pw, k, DT_CONTACT_WALL_FLAG, rolling, eepa, out->wall_record);
    }
}

/* Gather touching pair k, evaluating the batches first when the pairs' is
** full (and, in schedule order, adding them with atomics). */
__attribute__((always_inline)) static inline void gather_pair_room(dt_world *world, const dt_row_particle *a, int k,
                                                                   const bool eepa, const bool rolling,
                                                                   const bool atomic, force_output *out)
{
    if (out->pairs->count == DT_BATCH_LANES) {
        if (atomic) evaluate_and_add_atomically(world, eepa, rolling, out);
        else evaluate_batches(world, rolling, out);
    }
    dt_gather_pair(world, a, k, rolling, out->pairs);
}

/* Deterministic phase A: the touching outgoing pairs of rows [begin, end)
** (of whichever workers own them) evaluated, their indices, in list order,
** into this worker's outgoing list and their results into its outgoing
** results, by the same position. */
__attribute__((always_inline)) static inline void outgoing_pairs(dt_world *world, int begin, int end,
                                                                 dt_force_work *work, const bool eepa,
                                                                 const bool rolling, force_output *out)
{
    const dt_contact_list *pp = &world->pp;
    const dt_force_work *owner = world->force_work;
    int32_t *outgoing = (int32_t *)work->outgoing.data;
    int count = 0;
    for (int i = begin; i < end; i++) {
        while (i >= owner->end_row) owner++;
        int row_start = pp->start[i], row_end = pp->start[i + 1], k = row_end, owner_end = owner->end_row;
        if (k == row_start || pp->j[k - 1] < owner_end) continue;
        while (k > row_start && pp->j[k - 1] >= owner_end) k--;
        dt_row_particle a = dt_load_row_particle(world, i);
        int first = count;
        count = touching_pairs(world, &a, k, row_end, outgoing, count);
        for (int o = first; o < count; o++) gather_pair_room(world, &a, outgoing[o], eepa, rolling, false, out);
    }
    evaluate_batches(world, rolling, out);
    work->outgoing_count = count;
}

/* Phase B's walk through the outgoing pairs of its rows: the workers'
** outgoing lists in worker order are every outgoing pair in list order;
** `worker` and `next` point at the next one (worker == workers: none). */
typedef struct outgoing_cursor {
    const dt_force_work *work;
    int workers, worker, next;
    const int32_t *pairs;
    pair_results results;
} outgoing_cursor;

/* Move the cursor to the next pair, across empty lists. */
static inline void cursor_advance(outgoing_cursor *o)
{
    o->next++;
    while (o->worker < o->workers && o->next >= o->work[o->worker].outgoing_count) {
        o->next = 0;
        if (++o->worker < o->workers) {
            o->pairs = (const int32_t *)o->work[o->worker].outgoing.data;
            o->results = results_columns(&o->work[o->worker].outgoing_results);
        }
    }
}

/* A cursor at the first outgoing pair of row `row` or after. */
static outgoing_cursor cursor_at(const dt_world *world, int workers, int row)
{
    outgoing_cursor o = {world->force_work, workers, 0, -1, NULL, {0}};
    o.pairs = (const int32_t *)o.work[0].outgoing.data;
    o.results = results_columns(&o.work[0].outgoing_results);
    cursor_advance(&o);
    while (o.worker < workers && world->pp.i[o.pairs[o.next]] < row) cursor_advance(&o);
    return o;
}

/* Deterministic phase B, rows [first, last) once their contacts are
** evaluated: each particle's sum in the canonical order (the top of the
** file). live: the block's touching inner pairs, in list order, whose
** results are out->results by the same position. */
__attribute__((always_inline)) static inline void sum_rows(dt_world *world, int first, int last,
                                                           const int32_t *live, int live_count,
                                                           outgoing_cursor *own, const bool eepa,
                                                           const bool rolling, force_output *out)
{
    dt_particles *p = &world->particles;
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    const pair_results *r = &out->results;
    unsigned char *pair_record = out->pair_record, *wall_record = out->wall_record;
    int c = 0;
    for (int i = first; i < last; i++) {
        /* i's sum stays in registers over its row: the same additions in
        ** the same order as adding into the arrays */
        double f[3] = {p->fx[i], p->fy[i], p->fz[i]}, t[3] = {p->tx[i], p->ty[i], p->tz[i]};
        for (; c < live_count && pp->i[live[c]] == i; c++) {
            int k = live[c];
            add_result(f, t, r, c);
            add_result_to_j(p, pp->j[k], r, c, false);
            if (pair_record) pair_record = dt_contact_record_put(pp, k, 0, rolling, eepa, pair_record);
        }
        /* then the touching outgoing pairs, the row's tail (j >= end), evaluated in phase A */
        for (; own->worker < own->workers && pp->i[own->pairs[own->next]] == i; cursor_advance(own)) {
            add_result(f, t, &own->results, own->next);
            if (pair_record)
                pair_record = dt_contact_record_put(pp, own->pairs[own->next], 0, rolling, eepa, pair_record);
        }
        for (int k = pw->start[i]; k < pw->start[i + 1]; k++) {
            if (!pw->touching[k]) continue;
            add_slot(f, t, pw, k);
            if (wall_record)
                wall_record = dt_contact_record_put(pw, k, DT_CONTACT_WALL_FLAG, rolling, eepa, wall_record);
        }
        p->fx[i] = f[0]; p->fy[i] = f[1]; p->fz[i] = f[2];
        p->tx[i] = t[0]; p->ty[i] = t[1]; p->tz[i] = t[2];
    }
    out->pair_record = pair_record;
    out->wall_record = wall_record;
}

/* Deterministic phase B (see the top of the file). Rows are taken in
** blocks: a block's inner pairs and wall contacts are collected and
** evaluated, then its rows are summed. A block ends when the next row's
** listed contacts might not fit in the batches (a row with more contacts
** than lanes is evaluated in several batches, and summed after the last). */
__attribute__((always_inline)) static inline void owned_rows(dt_world *world, int worker, int begin, int end,
                                                             const bool eepa, const bool rolling,
                                                             force_output *out)
{
    dt_particles *p = &world->particles;
    dt_contact_list *pp = &world->pp, *pw = &world->pw;
    dt_force_work *work = &world->force_work[worker];
    int workers = dt_pool_size(world->pool);
    dt_gravity_only_range(world, begin, end);
    /* the outgoing pairs that end in [begin, end): their i are all earlier
    ** rows, and the lists in worker order are in list order */
    for (int u = 0; u < workers; u++) {
        const dt_force_work *evaluated = &world->force_work[u];
        const int32_t *outgoing = (const int32_t *)evaluated->outgoing.data;
        pair_results r = results_columns(&evaluated->outgoing_results);
        for (int o = 0; o < evaluated->outgoing_count; o++) {
            int j = pp->j[outgoing[o]];
            if (j >= begin && j < end) add_result_to_j(p, j, &r, o, false);
        }
    }
    outgoing_cursor own = cursor_at(world, workers, begin);
    int32_t *live = (int32_t *)work->live.data;
    int row = begin;
    while (row < end) {
        /* room for the block's results: its first row's pairs and a batch
        ** (later rows join only while the batch has room for them) */
        if (!reserve_results(work, &work->results, pp->start[row + 1] - pp->start[row] + DT_BATCH_LANES,
                             &out->results))
            return;
        out->evaluated = 0;
        int first = row, live_count = 0;
        do {
            /* the row's touching inner pairs onto the live list, without a
            ** branch on each (whether a listed pair touches follows no
            ** pattern a branch predictor can learn), then into lanes */
            dt_row_particle a = dt_load_row_particle(world, row);
            int row_live = live_count, k = pp->start[row], inner_end = pp->start[row + 1];
            while (inner_end > k && pp->j[inner_end - 1] >= end) inner_end--;
            live_count = touching_pairs(world, &a, k, inner_end, live, live_count);
            for (int c = row_live; c < live_count; c++)
                gather_pair_room(world, &a, live[c], eepa, rolling, false, out);
            for (int k = pw->start[row]; k < pw->start[row + 1]; k++) collect_wall_room(world, &a, k, rolling, out);
            row++;
        } while (row < end && out->pairs->count + (pp->start[row + 1] - pp->start[row]) <= DT_BATCH_LANES &&
                 out->walls->count + (pw->start[row + 1] - pw->start[row]) <= DT_BATCH_LANES);
        evaluate_batches(world, rolling, out);
        sum_rows(world, first, row, live, live_count, &own, eepa, rolling, out);
    }
}


/* Non-deterministic mode: pair range [pairs_begin, pairs_end), then the wall
** contacts of particles [begin, end), added with atomics. */
__attribute__((always_inline)) static inline void schedule_order(dt_world *world, int pairs_begin, int pairs_end,
                                                                 int begin, int end, int32_t *live,
                                                                 const bool eepa, const bool rolling,
                                                                 force_output *out)
{
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    for (int k = pairs_begin; k < pairs_end;) {
        int i = pp->i[k], row_end = pp->start[i + 1] < pairs_end ? pp->start[i + 1] : pairs_end;
        dt_row_particle a = dt_load_row_particle(world, i);
        int live_count = touching_pairs(world, &a, k, row_end, live, 0);
        for (int c = 0; c < live_count; c++) gather_pair_room(world, &a, live[c], eepa, rolling, true, out);
        k = row_end;
    }
    evaluate_and_add_atomically(world, eepa, rolling, out);
    for (int i = begin; i < end; i++) {
        if (pw->start[i] == pw->start[i + 1]) continue;
        dt_row_particle a = dt_load_row_particle(world, i);
        for (int k = pw->start[i]; k < pw->start[i + 1]; k++) {
            if (out->walls->count == DT_BATCH_LANES) evaluate_and_add_atomically(world, eepa, rolling, out);
            collect_wall(world, &a, k, rolling, out->walls);
        }
    }
    evaluate_and_add_atomically(world, eepa, rolling, out);
}

/* Point `out` at worker w's record buffers, with room for a record per
** listed contact it may keep; no records when the buffers cannot grow. */
static void start_records(dt_contact_records *records, size_t record_size, int pairs, int walls,
                          force_output *out)
{
    out->pair_record = out->wall_record = NULL;
    if (!records) return;
    records->failed = dt_bytes_reserve(&records->pairs, record_size * (size_t)pairs) ||
                      dt_bytes_reserve(&records->walls, record_size * (size_t)walls);
    if (records->failed) return;
    out->pair_record = records->pairs.data;
    out->wall_record = records->walls.data;
}

static void finish_records(dt_contact_records *records, const force_output *out)
{
    if (!records || records->failed) return;
    records->pairs.size = (size_t)(out->pair_record - records->pairs.data);
    records->walls.size = (size_t)(out->wall_record - records->walls.data);
}

/* Room in `buffer` for `pairs` pair indices; when it cannot grow the
** worker is marked failed (the evaluation returns -1). */
static bool reserve_pair_indices(dt_force_work *work, dt_bytes *buffer, int pairs)
{
    if (!dt_bytes_reserve(buffer, sizeof(int32_t) * (size_t)pairs)) return true;
    work->failed = true;
    return false;
}

typedef void (*force_phase)(dt_world *world, int worker, int workers, force_output *out,
                            dt_contact_records *records);

typedef struct force_kernels {
    force_phase outgoing, owned, schedule;
} force_kernels;

/* The three phases for one (eepa, rolling) combination. */
#define DT_FORCE_KERNELS(name, eepa, rolling)                                                        \
    static void name##_outgoing(dt_world *world, int worker, int workers, force_output *out,         \
                                dt_contact_records *records)                                        \
    {                                                                                               \
        (void)records;                                                                              \
        (void)workers;                                                                              \
        dt_force_work *work = &world->force_work[worker];                                           \
        int pairs = world->pp.start[work->outgoing_end] - world->pp.start[work->outgoing_first];    \
        work->outgoing_count = 0;                                                                   \
        if (!reserve_pair_indices(work, &work->outgoing, pairs) ||                                  \
            !reserve_results(work, &work->outgoing_results, pairs, &out->results))                  \
            return;                                                                                 \
        outgoing_pairs(world, work->outgoing_first, work->outgoing_end, work, eepa, rolling, out);  \
    }                                                                                               \
    static void name##_owned(dt_world *world, int worker, int workers, force_output *out,            \
                             dt_contact_records *records)                                           \
    {                                                                                               \
        (void)workers;                                                                              \
        dt_force_work *work = &world->force_work[worker];                                           \
        int begin = work->first_row, end = work->end_row;                                           \
        if (!reserve_pair_indices(work, &work->live, world->pp.start[end] - world->pp.start[begin])) \
            return;                                                                                 \
        start_records(records, dt_contact_record_bytes(rolling, eepa),                              \
                      world->pp.start[end] - world->pp.start[begin],                                \
                      world->pw.start[end] - world->pw.start[begin], out);                          \
        owned_rows(world, worker, begin, end, eepa, rolling, out);                                  \
        finish_records(records, out);                                                               \
    }                                                                                               \
    static void name##_schedule(dt_world *world, int worker, int workers, force_output *out,         \
                                dt_contact_records *records)                                        \
    {                                                                                               \
        int pairs_begin, pairs_end, begin, end;                                                     \
        dt_pool_range(world->pp.count, worker, workers, &pairs_begin, &pairs_end);                  \
        dt_pool_range(world->particles.count, worker, workers, &begin, &end);                       \
        start_records(records, dt_contact_record_bytes(rolling, eepa), pairs_end - pairs_begin,     \
                      world->pw.start[end] - world->pw.start[begin], out);                          \
        dt_force_work *work = &world->force_work[worker];                                           \
        if (!reserve_pair_indices(work, &work->live, pairs_end - pairs_begin) ||                    \
            !reserve_results(work, &work->results, DT_BATCH_LANES, &out->results))                  \
            return;                                                                                 \
        schedule_order(world, pairs_begin, pairs_end, begin, end, (int32_t *)work->live.data, eepa, \
                       rolling, out);                                                               \
        finish_records(records, out);                                                               \
    }
DT_FORCE_KERNELS(hertz, false, false)
DT_FORCE_KERNELS(hertz_rolling, false, true)
DT_FORCE_KERNELS(eepa, true, false)
DT_FORCE_KERNELS(eepa_rolling, true, true)

/* Indexed by [has_eepa][has_rolling]. */
static const force_kernels kernel_table[2][2] = {
    {{hertz_outgoing, hertz_owned, hertz_schedule},
     {hertz_rolling_outgoing, hertz_rolling_owned, hertz_rolling_schedule}},
    {{eepa_outgoing, eepa_owned, eepa_schedule},
     {eepa_rolling_outgoing, eepa_rolling_owned, eepa_rolling_schedule}},
};

typedef struct force_task {
    dt_world *world;
    force_phase phase;
    bool keep_records;
    bool timed;     /* record each worker's wall time (for rebalance_rows) */
    dt_batch_law law;
} force_task;

static void run_phase(void *context, int worker, int workers)
{
    force_task *task = context;
    dt_world *world = task->world;
    dt_contact_batch *batches = world->force_work[worker].batches;
    force_output out = {.pairs = &batches[0], .walls = &batches[1], .law = task->law};
    double started = task->timed ? dt_monotonic_seconds() : 0.0;
    task->phase(world, worker, workers, &out, task->keep_records ? &world->records[worker] : NULL);
    if (task->timed) world->force_work[worker].seconds = dt_monotonic_seconds() - started;
    world->worker[worker].slides += (uint64_t)out.slides;
    world->worker[worker].clamps += (uint64_t)out.clamps;
}

int dt_forces_evaluate(dt_world *world, bool keep_records)
{
    const force_kernels *k = &kernel_table[world->has_eepa][world->has_rolling];
    int workers = dt_pool_size(world->pool);
    force_task task = {world, NULL, keep_records && world->records, false, dt_batch_law_for(world)};
    for (int w = 0; w < workers; w++) world->force_work[w].failed = false;
    if (world->options.nondeterministic) {
        task.phase = k->schedule;
    } else {
        split_rows(world, workers);
        if (workers > 1) {
            split_outgoing(world, workers);
            task.phase = k->outgoing;
            dt_pool_run(world->pool, run_phase, &task);
            for (int w = 0; w < workers; w++)
                if (world->force_work[w].failed) return -1;
            measure_outgoing(world, workers);
        }
        task.phase = k->owned;
        task.timed = workers > 1;
    }
    dt_pool_run(world->pool, run_phase, &task);
    for (int w = 0; w < workers; w++)
        if (world->force_work[w].failed) return -1;
    /* every live contact was evaluated once, by one worker, in one of the
    ** phases: the run's counts are the workers' sums (integers, so the
    ** order of the additions does not matter) */
    for (int w = 0; w < workers; w++) {
        world->stats.coulomb_slides += world->worker[w].slides;
        world->stats.normal_clamps += world->worker[w].clamps;
        world->worker[w].slides = world->worker[w].clamps = 0;
    }
    if (task.timed) rebalance_rows(world, workers);
    if (!task.keep_records) return 0;
    for (int w = 0; w < workers; w++)
        if (world->records[w].failed) return 0;
    return 1;
}
