/*
** The domain decomposition (domain.h): slab cuts, migration with the
** contacts' history, ghost layers and their refresh, the gather to rank 0.
**
** Particles travel as rows of doubles (global id, the bytes of contact
** records that follow it, the 15 state arrays, the constants) and their
** contacts as the canonical records of engine/contact_record.h with global
** ids, each followed by the contact's slots (overlap, normal forces, a wall
** contact's force and torque): not state, but what the outputs read from
** the last evaluation (the KPIs' overlaps, the validity checks' wall power).
*/
#include "parallel/domain.h"

#include "engine/contact_record.h"
#include "common/pool.h"
#include "engine/step.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum {
    STATE = 15,             /* px .. tz: the arrays a snapshot holds */
    ROW = 2 + STATE + 5,    /* gid, record bytes, state, radius, mass, inv_mass, inv_inertia, material */
    REFRESH = 9,            /* a ghost's refresh: position, velocity, angular velocity */
    SLOTS = 9,              /* overlap, fn_elastic, fn_total, force[3], torque_i[3] */
    MAX_COLUMNS = 1 << 16,
};

static void state_arrays(dt_particles *p, double *a[STATE])
{
    double *all[STATE] = {p->px, p->py, p->pz, p->vx, p->vy, p->vz, p->wx, p->wy, p->wz,
                          p->fx, p->fy, p->fz, p->tx, p->ty, p->tz};
    memcpy(a, all, sizeof all);
}

static size_t record_bytes(const dt_world *w)
{
    return dt_contact_record_bytes(w->has_rolling, w->has_eepa);
}

static size_t transit_bytes(const dt_world *w)
{
    return record_bytes(w) + SLOTS * sizeof(double);
}

/* Contact k of `list` as a transit record with ids (i, j_tagged). */
static int append_contact(dt_bytes *out, const dt_world *w, const dt_contact_list *list, int k, uint32_t i,
                          uint32_t j_tagged)
{
    size_t at = out->size, rsize = record_bytes(w);
    if (dt_bytes_reserve(out, at + transit_bytes(w))) return -1;
    dt_contact_record_put(list, k, 0, w->has_rolling, w->has_eepa, out->data + at);
    uint32_t ids[2] = {i, j_tagged};
    memcpy(out->data + at, ids, sizeof ids);
    double slots[SLOTS] = {list->overlap[k], list->fn_elastic[k], list->fn_total[k]};
    if (list->force) memcpy(slots + 3, &list->force[3 * k], 3 * sizeof(double));
    if (list->torque_i) memcpy(slots + 6, &list->torque_i[3 * k], 3 * sizeof(double));
    memcpy(out->data + at + rsize, slots, sizeof slots);
    out->size = at + transit_bytes(w);
    return 0;
}

/* A transit record into contact k of `list`, between local i and j. */
static void put_contact(const dt_world *w, dt_contact_list *list, int k, const unsigned char *rec, int32_t i,
                        int32_t j)
{
    dt_contact_clear(list, k);
    list->i[k] = i;
    list->j[k] = j;
    list->touching[k] = 1;
    const unsigned char *r = rec + 2 * sizeof(uint32_t);
    memcpy(&list->spring[3 * k], r, 3 * sizeof(double));
    r += 3 * sizeof(double);
    if (w->has_rolling) {
        memcpy(&list->rolling[3 * k], r, 3 * sizeof(double));
        r += 3 * sizeof(double);
    }
    if (w->has_eepa) memcpy(&list->eepa[k], r, sizeof(dt_eepa_state));
    double slots[SLOTS];
    memcpy(slots, rec + record_bytes(w), sizeof slots);
    list->overlap[k] = slots[0];
    list->fn_elastic[k] = slots[1];
    list->fn_total[k] = slots[2];
    if (list->force) memcpy(&list->force[3 * k], slots + 3, 3 * sizeof(double));
    if (list->torque_i) memcpy(&list->torque_i[3 * k], slots + 6, 3 * sizeof(double));
}

/* The owned particles as rows, each followed in `records` by its live
** contacts as particle i, pairs by j then walls (the canonical order). */
static int pack_owned(dt_domain *d, dt_bytes *rows, dt_bytes *records, int *count)
{
    dt_world *w = d->world;
    dt_particles *p = &w->particles;
    double *a[STATE];
    state_arrays(p, a);
    rows->size = records->size = 0;
    int n = 0;
    for (int k = 0; k < p->count; k++) {
        if (!d->owned[k]) continue;
        size_t before = records->size;
        if (w->pp.count)
            for (int c = w->pp.start[k]; c < w->pp.start[k + 1]; c++)
                if (w->pp.touching[c] &&
                    append_contact(records, w, &w->pp, c, (uint32_t)d->gid[k], (uint32_t)d->gid[w->pp.j[c]]))
                    return -1;
        if (w->pw.count)
            for (int c = w->pw.start[k]; c < w->pw.start[k + 1]; c++)
                if (w->pw.touching[c] && append_contact(records, w, &w->pw, c, (uint32_t)d->gid[k],
                                                        (uint32_t)w->pw.j[c] | DT_CONTACT_WALL_FLAG))
                    return -1;
        double row[ROW];
        row[0] = d->gid[k];
        row[1] = (double)(records->size - before);
        for (int s = 0; s < STATE; s++) row[2 + s] = a[s][k];
        row[17] = p->radius[k];
        row[18] = p->mass[k];
        row[19] = p->inv_mass[k];
        row[20] = p->inv_inertia[k];
        row[21] = p->material[k];
        if (dt_bytes_append(rows, row, sizeof row)) return -1;
        n++;
    }
    *count = n;
    return 0;
}

static void put_row(dt_particles *p, int k, const double *row, bool constants)
{
    double *a[STATE];
    state_arrays(p, a);
    for (int s = 0; s < STATE; s++) a[s][k] = row[2 + s];
    if (!constants) return;
    p->radius[k] = row[17];
    p->mass[k] = row[18];
    p->inv_mass[k] = row[19];
    p->inv_inertia[k] = row[20];
    p->material[k] = (int32_t)row[21];
}

static int32_t row_gid(const double *row) { return (int32_t)row[0]; }

/* ---- slabs ---- */

static int column_of(const dt_domain *d, double x)
{
    double c = floor((x - d->x0) / d->column);
    if (!(c >= 0)) return 0;  /* NaN too: the non-finite check reports it */
    if (c >= d->columns) return d->columns - 1;
    return (int)c;
}

static int owner_of(const dt_domain *d, double x)
{
    int c = column_of(d, x);
    for (int r = 0; r < d->size; r++)
        if (c < d->cut[r + 1]) return r;
    return d->size - 1;
}

/* Whether x lies within the halo of rank s's slab. */
static bool in_halo(const dt_domain *d, int s, double x)
{
    double lo = s == 0 ? -INFINITY : d->x0 + d->cut[s] * d->column - d->halo;
    double hi = s == d->size - 1 ? INFINITY : d->x0 + d->cut[s + 1] * d->column + d->halo;
    return x >= lo && x < hi;
}

/* The cuts from the particles per column, summed over the ranks: rank r's
** slab starts at the first column before which r N / ranks particles lie.
** Every rank computes them from the same sums. */
static int cut_slabs(dt_domain *d, const double *rows, int n, dt_error *err)
{
    double range[2] = {INFINITY, INFINITY};  /* min x, -max x */
    for (int i = 0; i < n; i++) {
        double x = rows[i * ROW + 2];
        if (!isfinite(x)) continue;
        if (x < range[0]) range[0] = x;
        if (-x < range[1]) range[1] = -x;
    }
    MPI_Allreduce(MPI_IN_PLACE, range, 2, MPI_DOUBLE, MPI_MIN, d->comm);
    double lo = range[0], hi = -range[1];
    if (!(lo <= hi)) lo = hi = 0.0;
    d->x0 = lo;
    d->column = d->halo;
    if ((hi - lo) / d->column > MAX_COLUMNS - 1) d->column = (hi - lo) / (MAX_COLUMNS - 1);
    d->columns = (int)floor((hi - lo) / d->column) + 1;
    if (d->columns > MAX_COLUMNS) d->columns = MAX_COLUMNS;
    int64_t *counts = calloc((size_t)d->columns, sizeof *counts);
    if (!counts) return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for the slab cuts");
    for (int i = 0; i < n; i++) counts[column_of(d, rows[i * ROW + 2])]++;
    MPI_Allreduce(MPI_IN_PLACE, counts, d->columns, MPI_INT64_T, MPI_SUM, d->comm);
    int64_t total = 0;
    for (int c = 0; c < d->columns; c++) total += counts[c];
    d->cut[0] = 0;
    int c = 0;
    int64_t before = 0;
    for (int r = 1; r < d->size; r++) {
        int64_t target = total * r / d->size;
        while (c < d->columns && before < target) before += counts[c++];
        d->cut[r] = c;
    }
    d->cut[d->size] = d->columns;
    free(counts);
    return 0;
}

/* ---- moving particles ---- */

/* Items (rows and their records) to the ranks `mark` names (mark[i size +
** s]); what this rank receives into rows_out and records_out, grouped by
** source rank in rank order, each source's in its order; *received items,
** (*from)[k] the source of item k (the caller frees it). *sent: items sent
** to other ranks; *bytes: their bytes. */
static int route(dt_domain *d, const double *rows, const unsigned char *records, int n, const uint8_t *mark,
                 dt_bytes *rows_out, dt_bytes *records_out, int *received, int **from, uint64_t *sent,
                 uint64_t *bytes, dt_error *err)
{
    int P = d->size;
    size_t *offset = malloc(sizeof(size_t) * (size_t)(n + 1));
    int *plan = calloc((size_t)(8 * P), sizeof(int));
    if (!offset || !plan) {
        free(offset);
        free(plan);
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for an exchange");
    }
    int *send = plan, *recv = plan + 2 * P;                     /* (items, bytes) per rank */
    int *row_counts = plan + 4 * P, *row_displs = plan + 5 * P;  /* in doubles */
    int *rec_counts = plan + 6 * P, *rec_displs = plan + 7 * P;
    offset[0] = 0;
    for (int i = 0; i < n; i++) offset[i + 1] = offset[i] + (size_t)rows[i * ROW + 1];
    size_t items = 0, total = 0;
    for (int i = 0; i < n; i++)
        for (int s = 0; s < P; s++)
            if (mark[(size_t)i * P + s]) {
                send[2 * s]++;
                send[2 * s + 1] += (int)(offset[i + 1] - offset[i]);
                items++;
                total += offset[i + 1] - offset[i];
                if (s != d->rank) {
                    *sent += 1;
                    *bytes += ROW * sizeof(double) + offset[i + 1] - offset[i];
                }
            }
    double *send_rows = malloc(sizeof(double) * ROW * (items + 1));
    unsigned char *send_records = malloc(total + 1);
    int rc = 0;
    if (!send_rows || !send_records) {
        rc = dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for an exchange");
        goto done;
    }
    size_t r_at = 0, b_at = 0;
    for (int s = 0; s < P; s++)
        for (int i = 0; i < n; i++)
            if (mark[(size_t)i * P + s]) {
                memcpy(send_rows + r_at, rows + (size_t)i * ROW, ROW * sizeof(double));
                r_at += ROW;
                memcpy(send_records + b_at, records + offset[i], offset[i + 1] - offset[i]);
                b_at += offset[i + 1] - offset[i];
            }
    MPI_Alltoall(send, 2, MPI_INT, recv, 2, MPI_INT, d->comm);
    int *send_row_counts = malloc(sizeof(int) * 4 * (size_t)P);
    if (!send_row_counts) {
        rc = dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for an exchange");
        goto done;
    }
    int *send_row_displs = send_row_counts + P, *send_rec_counts = send_row_counts + 2 * P,
        *send_rec_displs = send_row_counts + 3 * P;
    int got = 0, got_bytes = 0, at_rows = 0, at_recs = 0;
    for (int s = 0; s < P; s++) {
        send_row_counts[s] = send[2 * s] * ROW;
        send_row_displs[s] = at_rows;
        at_rows += send_row_counts[s];
        send_rec_counts[s] = send[2 * s + 1];
        send_rec_displs[s] = at_recs;
        at_recs += send_rec_counts[s];
        row_counts[s] = recv[2 * s] * ROW;
        row_displs[s] = got * ROW;
        rec_counts[s] = recv[2 * s + 1];
        rec_displs[s] = got_bytes;
        got += recv[2 * s];
        got_bytes += recv[2 * s + 1];
    }
    *from = malloc(sizeof(int) * (size_t)(got + 1));
    if (!*from || dt_bytes_reserve(rows_out, sizeof(double) * ROW * (size_t)(got + 1)) ||
        dt_bytes_reserve(records_out, (size_t)got_bytes + 1)) {
        free(send_row_counts);
        rc = dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for an exchange");
        goto done;
    }
    for (int s = 0, k = 0; s < P; s++)
        for (int q = 0; q < recv[2 * s]; q++) (*from)[k++] = s;
    MPI_Alltoallv(send_rows, send_row_counts, send_row_displs, MPI_DOUBLE, rows_out->data, row_counts, row_displs,
                  MPI_DOUBLE, d->comm);
    MPI_Alltoallv(send_records, send_rec_counts, send_rec_displs, MPI_BYTE, records_out->data, rec_counts,
                  rec_displs, MPI_BYTE, d->comm);
    rows_out->size = sizeof(double) * ROW * (size_t)got;
    records_out->size = (size_t)got_bytes;
    *received = got;
    free(send_row_counts);
done:
    free(offset);
    free(plan);
    free(send_rows);
    free(send_records);
    return rc;
}

/* The items of a received set, by global id: order[] (indices into the
** set) and each item's record offset. */
typedef struct item_set {
    const double *rows;
    const unsigned char *records;
    int count;
    size_t *offset;   /* [count + 1] */
    int *order;       /* [count]: by increasing global id */
} item_set;

static const double *sort_rows;

static int by_gid(const void *a, const void *b)
{
    int32_t x = row_gid(sort_rows + (size_t)*(const int *)a * ROW);
    int32_t y = row_gid(sort_rows + (size_t)*(const int *)b * ROW);
    return (x > y) - (x < y);
}

static int index_set(item_set *set, const dt_bytes *rows, const dt_bytes *records, int count)
{
    set->rows = (const double *)rows->data;
    set->records = records->data;
    set->count = count;
    set->offset = malloc(sizeof(size_t) * (size_t)(count + 1));
    set->order = malloc(sizeof(int) * (size_t)(count + 1));
    if (!set->offset || !set->order) return -1;
    set->offset[0] = 0;
    for (int i = 0; i < count; i++) {
        set->offset[i + 1] = set->offset[i] + (size_t)set->rows[(size_t)i * ROW + 1];
        set->order[i] = i;
    }
    sort_rows = set->rows;
    qsort(set->order, (size_t)count, sizeof(int), by_gid);
    return 0;
}

static void free_set(item_set *set)
{
    free(set->offset);
    free(set->order);
}

/* The local index of global id g, or -1 (gid is increasing). */
static int local_of(const dt_domain *d, int n, int32_t g)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (d->gid[mid] < g) lo = mid + 1;
        else hi = mid;
    }
    return lo < n && d->gid[lo] == g ? lo : -1;
}

/* The lists of `w` from each particle's transit records: particle k's
** records are recs[k] (bytes[k] of them). map: global partner id to its
** index in w, NULL for the identity (the whole bed). Pairs whose partner
** w does not hold are dropped. */
static int fill_lists(const dt_domain *map, dt_world *w, int n, const unsigned char *const *recs,
                      const size_t *bytes)
{
    size_t tsize = transit_bytes(w);
    size_t all = 0;
    for (int k = 0; k < n; k++) all += bytes[k] / tsize;
    if (dt_contact_list_reserve(&w->pp, (int)all + 1, w->has_rolling, w->has_eepa, true) ||
        dt_contact_list_reserve(&w->pw, (int)all + 1, w->has_rolling, w->has_eepa, false))
        return -1;
    int pairs = 0, walls = 0;
    w->pp.start[0] = w->pw.start[0] = 0;
    for (int k = 0; k < n; k++) {
        for (size_t at = 0; at < bytes[k]; at += tsize) {
            const unsigned char *rec = recs[k] + at;
            uint32_t ids[2];
            memcpy(ids, rec, sizeof ids);
            if (ids[1] & DT_CONTACT_WALL_FLAG) {
                put_contact(w, &w->pw, walls++, rec, k, (int32_t)(ids[1] & ~DT_CONTACT_WALL_FLAG));
                continue;
            }
            int j = map ? local_of(map, n, (int32_t)ids[1]) : (int)ids[1];
            if (j >= 0) put_contact(w, &w->pp, pairs++, rec, k, j);
        }
        w->pp.start[k + 1] = pairs;
        w->pw.start[k + 1] = walls;
    }
    w->pp.count = pairs;
    w->pw.count = walls;
    w->recorded_step = DT_NO_RECORDS;
    return 0;
}

static int reserve_plan(dt_bytes *b, size_t size)
{
    b->size = 0;
    return dt_bytes_reserve(b, size + 1);
}

/* Migration and borders (domain.h): the local world rebuilt from what
** the ranks sent, its lists to be rebuilt by the step. */
static int exchange(dt_domain *d, dt_error *err)
{
    dt_world *w = d->world;
    int P = d->size, n0, n1, n2, rc = -1;
    int *from1 = NULL, *from2 = NULL, *local1 = NULL, *local2 = NULL;
    uint8_t *mark = NULL;
    item_set s1 = {0}, s2 = {0};
    const unsigned char **recs = NULL;
    size_t *bytes = NULL;
    if (pack_owned(d, &d->rows[0], &d->records[0], &n0)) {
        dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory packing the particles");
        goto done;
    }
    if (cut_slabs(d, (const double *)d->rows[0].data, n0, err)) goto done;
    d->volume.exchanges++;
    d->ownership++;

    /* 1. each owned particle to its owner */
    mark = calloc((size_t)(n0 + 1) * (size_t)P, 1);
    if (!mark) goto oom;
    for (int i = 0; i < n0; i++) mark[(size_t)i * P + owner_of(d, ((const double *)d->rows[0].data)[i * ROW + 2])] = 1;
    uint64_t moved = 0;
    if (route(d, (const double *)d->rows[0].data, d->records[0].data, n0, mark, &d->rows[1], &d->records[1], &n1,
              &from1, &moved, &d->volume.exchange_bytes, err))
        goto done;
    d->volume.migrated += moved;
    if (index_set(&s1, &d->rows[1], &d->records[1], n1)) goto oom;

    /* 2. the owned set, by id, to the ranks whose halo holds it */
    d->rows[0].size = d->records[0].size = 0;
    for (int q = 0; q < n1; q++) {
        int i = s1.order[q];
        if (dt_bytes_append(&d->rows[0], s1.rows + (size_t)i * ROW, ROW * sizeof(double)) ||
            dt_bytes_append(&d->records[0], s1.records + s1.offset[i], s1.offset[i + 1] - s1.offset[i]))
            goto oom;
    }
    free(mark);
    mark = calloc((size_t)(n1 + 1) * (size_t)P, 1);
    if (!mark) goto oom;
    const double *sorted1 = (const double *)d->rows[0].data;
    for (int q = 0; q < n1; q++)
        for (int s = 0; s < P; s++)
            if (s != d->rank && in_halo(d, s, sorted1[q * ROW + 2])) mark[(size_t)q * P + s] = 1;
    uint64_t bordered = 0;
    if (route(d, sorted1, d->records[0].data, n1, mark, &d->rows[2], &d->records[2], &n2, &from2, &bordered,
              &d->volume.exchange_bytes, err))
        goto done;
    d->volume.borders += bordered;
    if (index_set(&s2, &d->rows[2], &d->records[2], n2)) goto oom;

    /* 3. the local world: both sets merged by global id */
    int m = n1 + n2;
    if (m > d->capacity) {
        dt_fail(err, DT_ERR_INTERNAL, "MPI: rank %d received %d particles, more than the bed's %d", d->rank, m,
                d->capacity);
        goto done;
    }
    local1 = malloc(sizeof(int) * (size_t)(n1 + 1));
    local2 = malloc(sizeof(int) * (size_t)(n2 + 1));
    recs = malloc(sizeof *recs * (size_t)(m + 1));
    bytes = malloc(sizeof *bytes * (size_t)(m + 1));
    if (!local1 || !local2 || !recs || !bytes) goto oom;
    dt_particles *p = &w->particles;
    const unsigned char *records1 = d->records[0].data;  /* sorted1's records, in order */
    size_t at1 = 0;
    for (int a = 0, b = 0, k = 0; k < m; k++) {
        bool take1 = b >= n2 || (a < n1 && row_gid(sorted1 + (size_t)a * ROW) <
                                               row_gid(s2.rows + (size_t)s2.order[b] * ROW));
        const double *row;
        if (take1) {
            row = sorted1 + (size_t)a * ROW;
            recs[k] = records1 + at1;
            bytes[k] = (size_t)row[1];
            at1 += bytes[k];
            local1[a++] = k;
        } else {
            int i = s2.order[b++];
            row = s2.rows + (size_t)i * ROW;
            recs[k] = s2.records + s2.offset[i];
            bytes[k] = s2.offset[i + 1] - s2.offset[i];
            local2[i] = k;
        }
        put_row(p, k, row, true);
        d->gid[k] = row_gid(row);
        d->owned[k] = take1;
    }
    p->count = m;
    if (fill_lists(d, w, m, recs, bytes)) goto oom;
    w->needs_rebuild = true;

    /* 4. the ghost refresh's plan: what was sent in 2., in the same order */
    if (reserve_plan(&d->send_index, sizeof(int32_t) * (size_t)bordered) ||
        reserve_plan(&d->recv_index, sizeof(int32_t) * (size_t)n2) ||
        reserve_plan(&d->send_buffer, sizeof(double) * REFRESH * (size_t)bordered) ||
        reserve_plan(&d->recv_buffer, sizeof(double) * REFRESH * (size_t)n2))
        goto oom;
    int32_t *send_index = (int32_t *)d->send_index.data, *recv_index = (int32_t *)d->recv_index.data;
    int sent = 0;
    for (int s = 0; s < P; s++) {
        d->send_displs[s] = sent * REFRESH;
        for (int q = 0; q < n1; q++)
            if (mark[(size_t)q * P + s]) send_index[sent++] = local1[q];
        d->send_counts[s] = sent * REFRESH - d->send_displs[s];
    }
    d->send_index.size = sizeof(int32_t) * (size_t)sent;
    for (int s = 0; s < P; s++) d->recv_counts[s] = 0;
    for (int k = 0; k < n2; k++) {
        recv_index[k] = local2[k];
        d->recv_counts[from2[k]] += REFRESH;
    }
    d->recv_index.size = sizeof(int32_t) * (size_t)n2;
    for (int s = 0, at = 0; s < P; s++) {
        d->recv_displs[s] = at;
        at += d->recv_counts[s];
    }
    rc = 0;
    goto done;
oom:
    dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory in an exchange");
done:
    free(mark);
    free(from1);
    free(from2);
    free(local1);
    free(local2);
    free(recs);
    free(bytes);
    free_set(&s1);
    free_set(&s2);
    return rc;
}

/* Before every force evaluation: the ghosts take their owners' state. */
static void refresh_ghosts(dt_domain *d)
{
    double *a[STATE];
    state_arrays(&d->world->particles, a);
    const int32_t *send = (const int32_t *)d->send_index.data, *recv = (const int32_t *)d->recv_index.data;
    int sends = (int)(d->send_index.size / sizeof(int32_t)), recvs = (int)(d->recv_index.size / sizeof(int32_t));
    double *out = (double *)d->send_buffer.data, *in = (double *)d->recv_buffer.data;
    for (int q = 0; q < sends; q++)
        for (int c = 0; c < REFRESH; c++) out[q * REFRESH + c] = a[c][send[q]];
    MPI_Alltoallv(out, d->send_counts, d->send_displs, MPI_DOUBLE, in, d->recv_counts, d->recv_displs,
                  MPI_DOUBLE, d->comm);
    for (int q = 0; q < recvs; q++)
        for (int c = 0; c < REFRESH; c++) a[c][recv[q]] = in[q * REFRESH + c];
    d->volume.steps++;
    d->volume.ghosts_sent += (uint64_t)sends;
}

/* The world's exchange stage (world_impl.h): ghosts refreshed; the lists'
** rebuild decided for all ranks at once from the largest displacement of
** any owned particle, and made an exchange. */
static int exchange_stage(void *context, dt_world *world, uint64_t eval_step, dt_error *err)
{
    dt_domain *d = context;
    refresh_ghosts(d);
    const dt_particles *p = &world->particles;
    double max2 = 0.0;
    for (int k = 0; k < p->count; k++) {
        if (!d->owned[k]) continue;
        double dx = p->px[k] - p->ref_x[k], dy = p->py[k] - p->ref_y[k], dz = p->pz[k] - p->ref_z[k];
        double d2 = dx * dx + dy * dy + dz * dz;
        if (d2 > max2) max2 = d2;
    }
    MPI_Allreduce(MPI_IN_PLACE, &max2, 1, MPI_DOUBLE, MPI_MAX, d->comm);
    for (int w = 0; w < dt_pool_size(world->pool); w++) world->worker[w].max_displacement2 = w == 0 ? max2 : 0.0;
    dt_walls_update(world, (double)eval_step * world->dt);
    if (world->needs_rebuild || dt_world_lists_outdated(world)) return exchange(d, err);
    return 0;
}

int dt_domain_start(dt_domain *d, MPI_Comm comm, dt_world *world, uint64_t eval_step, dt_error *err)
{
    memset(d, 0, sizeof *d);
    d->comm = comm;
    MPI_Comm_rank(comm, &d->rank);
    MPI_Comm_size(comm, &d->size);
    d->world = world;
    int n = world->particles.count;
    d->capacity = n;
    d->gid = malloc(sizeof(int32_t) * (size_t)(n + 1));
    d->owned = malloc((size_t)(n + 1));
    d->cut = calloc((size_t)(d->size + 1), sizeof(int));
    d->send_counts = calloc((size_t)(4 * d->size), sizeof(int));
    if (!d->gid || !d->owned || !d->cut || !d->send_counts)
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for the domain");
    d->send_displs = d->send_counts + d->size;
    d->recv_counts = d->send_counts + 2 * d->size;
    d->recv_displs = d->send_counts + 3 * d->size;
    /* to begin with, rank r owns ids [r n / ranks, (r + 1) n / ranks) of
    ** the whole bed every rank holds; the first exchange sorts them out */
    long long lo = (long long)n * d->rank / d->size, hi = (long long)n * (d->rank + 1) / d->size;
    double largest = 0.0;
    for (int k = 0; k < n; k++) {
        d->gid[k] = k;
        d->owned[k] = k >= lo && k < hi;
        if (world->particles.radius[k] > largest) largest = world->particles.radius[k];
    }
    d->halo = (2.0 * largest + world->skin) * 1.0625;
    /* the lists' CSR arrays for the whole bed, which a rebuild over the
    ** local particles would otherwise size by the local count */
    dt_contact_list *lists[4] = {&world->pp, &world->pw, &world->pp_old, &world->pw_old};
    for (int l = 0; l < 4; l++) {
        if (lists[l]->start) continue;
        lists[l]->start = calloc((size_t)(n + 1), sizeof(int32_t));
        lists[l]->count = 0;
        if (!lists[l]->start) return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for the domain");
    }
    world->exchange = exchange_stage;
    world->exchange_context = d;
    world->counted = d->owned;
    if (exchange(d, err)) return -1;
    /* what the run moves, not the first partition of the whole bed */
    memset(&d->volume, 0, sizeof d->volume);
    return dt_world_prepare_forces(world, eval_step, err);
}

void dt_domain_free(dt_domain *d)
{
    if (d->world) {
        d->world->exchange = NULL;
        d->world->exchange_context = NULL;
        d->world->counted = NULL;
    }
    free(d->gid);
    free(d->owned);
    free(d->cut);
    free(d->send_counts);
    dt_bytes_free(&d->send_index);
    dt_bytes_free(&d->recv_index);
    dt_bytes_free(&d->send_buffer);
    dt_bytes_free(&d->recv_buffer);
    for (int k = 0; k < 3; k++) {
        dt_bytes_free(&d->rows[k]);
        dt_bytes_free(&d->records[k]);
    }
    memset(d, 0, sizeof *d);
}

int dt_domain_gather(dt_domain *d, dt_world *whole, dt_error *err)
{
    int n, P = d->size, rc = 0;
    if (pack_owned(d, &d->rows[0], &d->records[0], &n))
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory packing the particles");
    int mine[2] = {n * ROW, (int)d->records[0].size};
    int *plan = d->rank == 0 ? calloc((size_t)(6 * P), sizeof(int)) : NULL;
    int *all = plan, *row_displs = plan ? plan + 2 * P : NULL, *rec_counts = plan ? plan + 3 * P : NULL,
        *rec_displs = plan ? plan + 4 * P : NULL, *row_counts = plan ? plan + 5 * P : NULL;
    if (d->rank == 0 && !plan) return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory gathering the state");
    MPI_Gather(mine, 2, MPI_INT, all, 2, MPI_INT, 0, d->comm);
    int got = 0, got_bytes = 0;
    if (d->rank == 0) {
        for (int s = 0; s < P; s++) {
            row_counts[s] = all[2 * s];
            row_displs[s] = got;
            got += all[2 * s];
            rec_counts[s] = all[2 * s + 1];
            rec_displs[s] = got_bytes;
            got_bytes += all[2 * s + 1];
        }
        if (dt_bytes_reserve(&d->rows[1], sizeof(double) * (size_t)(got + 1)) ||
            dt_bytes_reserve(&d->records[1], (size_t)got_bytes + 1))
            rc = -1;  /* the collectives still run: every rank calls them */
    }
    d->volume.gathers++;
    if (d->rank != 0) d->volume.gather_bytes += (uint64_t)(n * ROW) * sizeof(double) + d->records[0].size;
    MPI_Gatherv(d->rows[0].data, n * ROW, MPI_DOUBLE, rc ? NULL : d->rows[1].data, row_counts, row_displs,
                MPI_DOUBLE, 0, d->comm);
    MPI_Gatherv(d->records[0].data, mine[1], MPI_BYTE, rc ? NULL : d->records[1].data, rec_counts, rec_displs,
                MPI_BYTE, 0, d->comm);
    free(plan);
    if (d->rank != 0) return 0;
    if (rc) return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory gathering the state");

    int items = got / ROW, total = whole->particles.count;
    if (items != total)
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: the ranks own %d particles, the bed has %d", items, total);
    const double *rows = (const double *)d->rows[1].data;
    const unsigned char **recs = calloc((size_t)total + 1, sizeof *recs);
    size_t *bytes = calloc((size_t)total + 1, sizeof *bytes);
    if (!recs || !bytes) {
        free(recs);
        free(bytes);
        return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory gathering the state");
    }
    size_t at = 0;
    for (int i = 0; i < items; i++) {
        const double *row = rows + (size_t)i * ROW;
        int32_t g = row_gid(row);
        if (g < 0 || g >= total || recs[g]) {
            free(recs);
            free(bytes);
            return dt_fail(err, DT_ERR_INTERNAL, "MPI: particle %d is owned by no rank or by two", g);
        }
        put_row(&whole->particles, g, row, false);
        recs[g] = d->records[1].data + at;
        bytes[g] = (size_t)row[1];
        at += bytes[g];
    }
    rc = fill_lists(NULL, whole, total, recs, bytes);
    free(recs);
    free(bytes);
    if (rc) return dt_fail(err, DT_ERR_INTERNAL, "MPI: out of memory for the gathered contacts");
    return 0;
}
