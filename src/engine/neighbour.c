/*
** Neighbour search: a cell grid and Verlet lists with a skin.
**
** A pair (i, j) is listed when the gap between the two surfaces is below the
** skin at build time; the lists stay valid until a particle has moved skin/2
** (two particles closing on each other) or a particle and a wall together
** have moved the skin. Each build:
**   1. bins the particles into cells (counting sort, stable in id order);
**   2. per worker, over a contiguous range of i, collects the candidates
**      j > i from the 27 surrounding cells and sorts them by j, and the walls
**      within reach;
**   3. concatenates the workers' lists in worker order (so the list is sorted
**      by (i, j) whatever the number of workers) and carries the history of
**      every pair that was touching from the old list (a merge per i).
** The result does not depend on the number of workers.
*/
#include "common/pool.h"
#include "engine/world_impl.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct worker_buffer {
    int32_t *pairs;       /* j of every candidate pair, i in worker order */
    int pair_count, pair_capacity;
    int32_t *walls;
    int wall_count, wall_capacity;
    int oom;
} worker_buffer;

typedef struct dt_neighbour_work {
    int workers;
    worker_buffer *buffer;
    int32_t *pair_count_of;   /* [particles] candidates of each i */
    int32_t *wall_count_of;
    int capacity;             /* of the per-particle arrays */
} dt_neighbour_work;

static int push(int32_t **array, int *count, int *capacity, int32_t value)
{
    if (*count == *capacity) {
        int bigger = *capacity ? 2 * *capacity : 1024;
        int32_t *grown = realloc(*array, sizeof(int32_t) * (size_t)bigger);
        if (!grown) return -1;
        *array = grown;
        *capacity = bigger;
    }
    (*array)[(*count)++] = value;
    return 0;
}

static void sort_ascending(int32_t *a, int n)
{
    for (int k = 1; k < n; k++) {
        int32_t v = a[k];
        int m = k - 1;
        while (m >= 0 && a[m] > v) { a[m + 1] = a[m]; m--; }
        a[m + 1] = v;
    }
}

static double largest_radius(const dt_particles *p)
{
    double r = 0;
    for (int k = 0; k < p->count; k++)
        if (p->radius[k] > r) r = p->radius[k];
    return r;
}

/* The bounding box of the positions into lo, hi. A position that is not
** finite, or a box wider than a double can hold, has no cell: -1 with err
** naming the particle (the state has stopped meaning anything). */
static int bounding_box(const dt_particles *p, double lo[3], double hi[3], dt_error *err)
{
    const double *pos[3] = {p->px, p->py, p->pz};
    int lowest[3] = {0, 0, 0}, highest[3] = {0, 0, 0};
    for (int c = 0; c < 3; c++) {
        lo[c] = INFINITY;
        hi[c] = -INFINITY;
    }
    for (int k = 0; k < p->count; k++)
        for (int c = 0; c < 3; c++) {
            double x = pos[c][k];
            if (!isfinite(x))
                return dt_fail(err, DT_ERR_NUMERIC, "particle %d has a non-finite position (%g, %g, %g) m; "
                               "the neighbour search cannot place it in a cell", k, p->px[k], p->py[k], p->pz[k]);
            if (x < lo[c]) { lo[c] = x; lowest[c] = k; }
            if (x > hi[c]) { hi[c] = x; highest[c] = k; }
        }
    for (int c = 0; c < 3; c++)
        if (!isfinite(hi[c] - lo[c])) {
            int a = lowest[c], b = highest[c];
            return dt_fail(err, DT_ERR_NUMERIC, "particles %d at (%g, %g, %g) m and %d at (%g, %g, %g) m are "
                           "farther apart in %c than a double holds; the neighbour search cannot place them "
                           "in cells", a, p->px[a], p->py[a], p->pz[a], b, p->px[b], p->py[b], p->pz[b], "xyz"[c]);
        }
    return 0;
}

/* Step 1. Returns -1 with err when out of memory or when the positions
** cannot be binned. */
static int bin_particles(dt_world *world, dt_error *err)
{
    dt_particles *p = &world->particles;
    dt_neighbour_grid *g = &world->grid;
    int n = p->count;
    double lo[3], hi[3];
    if (bounding_box(p, lo, hi, err)) return -1;
    double cell = 2 * largest_radius(p) + world->skin;
    /* Keep the grid at most ~2 cells per particle: a bed spread thinly over
    ** a large box would otherwise allocate mostly empty cells, and one
    ** particle flung far away would ask for more cells than an int counts.
    ** The sizes are doubles until they are known to be that small, so that
    ** any finite box ends in a grid (the cells grow until it fits). */
    double most = 2.0 * n + 64;
    if (most > INT_MAX - 1) most = INT_MAX - 1;
    double dims[3];
    for (;;) {
        double cells = 1;
        for (int c = 0; c < 3; c++) {
            dims[c] = floor((hi[c] - lo[c]) / cell) + 1;
            cells *= dims[c];
        }
        if (cells <= most) break;
        cell *= 1.25;
    }
    for (int c = 0; c < 3; c++) g->dims[c] = (int)dims[c];
    for (int c = 0; c < 3; c++) g->origin[c] = lo[c];
    g->cell_size = cell;
    g->cell_count = g->dims[0] * g->dims[1] * g->dims[2];
    if (g->cell_count + 1 > g->cell_capacity) {
        int capacity = g->cell_count + 1;
        int32_t *start = realloc(g->cell_start, sizeof(int32_t) * (size_t)capacity);
        if (start) g->cell_start = start;
        int32_t *cursor = realloc(g->cell_cursor, sizeof(int32_t) * (size_t)capacity);
        if (cursor) g->cell_cursor = cursor;
        if (!start || !cursor) return dt_fail(err, DT_ERR_INTERNAL, "neighbour search: out of memory");
        g->cell_capacity = capacity;
    }
    memset(g->cell_start, 0, sizeof(int32_t) * (size_t)(g->cell_count + 1));
    double inv = 1.0 / cell;
    /* (x - lo) / cell is below dims; times the rounded inverse it can reach
    ** dims at the far edge: the clamp */
    for (int k = 0; k < n; k++) {
        int cx = (int)((p->px[k] - lo[0]) * inv);
        int cy = (int)((p->py[k] - lo[1]) * inv);
        int cz = (int)((p->pz[k] - lo[2]) * inv);
        if (cx >= g->dims[0]) cx = g->dims[0] - 1;
        if (cy >= g->dims[1]) cy = g->dims[1] - 1;
        if (cz >= g->dims[2]) cz = g->dims[2] - 1;
        int id = (cz * g->dims[1] + cy) * g->dims[0] + cx;
        g->particle_cell[k] = id;
        g->cell_start[id + 1]++;
    }
    for (int c = 0; c < g->cell_count; c++) g->cell_start[c + 1] += g->cell_start[c];
    int32_t *fill = g->cell_cursor;
    memcpy(fill, g->cell_start, sizeof(int32_t) * (size_t)g->cell_count);
    for (int k = 0; k < n; k++) g->cell_particle[fill[g->particle_cell[k]]++] = k;
    return 0;
}

/* Step 2 for one worker. */
static void collect_candidates(void *context, int worker, int workers)
{
    dt_world *world = context;
    const dt_particles *p = &world->particles;
    const dt_neighbour_grid *g = &world->grid;
    dt_neighbour_work *work = world->neighbour_work;
    worker_buffer *buf = &work->buffer[worker];
    buf->pair_count = buf->wall_count = 0;
    buf->oom = 0;
    int begin, end;
    dt_pool_range(p->count, worker, workers, &begin, &end);
    double skin = world->skin;
    for (int i = begin; i < end; i++) {
        int cell = g->particle_cell[i];
        int cx = cell % g->dims[0];
        int cy = (cell / g->dims[0]) % g->dims[1];
        int cz = cell / (g->dims[0] * g->dims[1]);
        int first = buf->pair_count;
        for (int z = cz - 1; z <= cz + 1; z++) {
            if (z < 0 || z >= g->dims[2]) continue;
            for (int y = cy - 1; y <= cy + 1; y++) {
                if (y < 0 || y >= g->dims[1]) continue;
                for (int x = cx - 1; x <= cx + 1; x++) {
                    if (x < 0 || x >= g->dims[0]) continue;
                    int c = (z * g->dims[1] + y) * g->dims[0] + x;
                    for (int s = g->cell_start[c]; s < g->cell_start[c + 1]; s++) {
                        int j = g->cell_particle[s];
                        if (j <= i) continue;
                        double dx = p->px[j] - p->px[i];
                        double dy = p->py[j] - p->py[i];
                        double dz = p->pz[j] - p->pz[i];
                        double reach = p->radius[i] + p->radius[j] + skin;
                        if (dx * dx + dy * dy + dz * dz < reach * reach)
                            buf->oom |= push(&buf->pairs, &buf->pair_count, &buf->pair_capacity, j);
                    }
                }
            }
        }
        /* pairs is still NULL before the first push, and NULL + 0 is undefined */
        if (buf->pair_count > first) sort_ascending(buf->pairs + first, buf->pair_count - first);
        work->pair_count_of[i] = buf->pair_count - first;

        int first_wall = buf->wall_count;
        double x[3] = {p->px[i], p->py[i], p->pz[i]}, nearest[3];
        for (int w = 0; w < world->wall_count; w++) {
            double distance = dt_wall_nearest_point(&world->walls[w], x, nearest);
            if (distance < p->radius[i] + skin)
                buf->oom |= push(&buf->walls, &buf->wall_count, &buf->wall_capacity, w);
        }
        work->wall_count_of[i] = buf->wall_count - first_wall;
    }
}

static int prefix_starts(dt_contact_list *list, const int32_t *count_of, int n)
{
    if (!list->start) {
        list->start = malloc(sizeof(int32_t) * (size_t)(n + 1));
        if (!list->start) return -1;
    }
    list->start[0] = 0;
    for (int k = 0; k < n; k++) list->start[k + 1] = list->start[k] + count_of[k];
    list->count = list->start[n];
    return 0;
}

/* Carry history into `to` (new list, pairs of particle i) from `from`
** (old list), both sorted by j within i. */
static void carry_history(dt_contact_list *to, const dt_contact_list *from, int i)
{
    int a = from->count ? from->start[i] : 0, a_end = from->count ? from->start[i + 1] : 0;
    for (int k = to->start[i]; k < to->start[i + 1]; k++) {
        while (a < a_end && from->j[a] < to->j[k]) a++;
        if (a < a_end && from->j[a] == to->j[k] && from->touching[a])
            dt_contact_copy(to, k, from, a);
        else
            dt_contact_clear(to, k);
    }
}

/* Step 3 for one worker: copy its candidates into place, carry history. */
static void assemble(void *context, int worker, int workers)
{
    dt_world *world = context;
    dt_neighbour_work *work = world->neighbour_work;
    const worker_buffer *buf = &work->buffer[worker];
    int begin, end;
    dt_pool_range(world->particles.count, worker, workers, &begin, &end);
    if (begin == end) return;
    if (buf->pair_count)
        memcpy(world->pp.j + world->pp.start[begin], buf->pairs, sizeof(int32_t) * (size_t)buf->pair_count);
    if (buf->wall_count)
        memcpy(world->pw.j + world->pw.start[begin], buf->walls, sizeof(int32_t) * (size_t)buf->wall_count);
    for (int i = begin; i < end; i++) {
        for (int k = world->pp.start[i]; k < world->pp.start[i + 1]; k++) world->pp.i[k] = i;
        for (int k = world->pw.start[i]; k < world->pw.start[i + 1]; k++) world->pw.i[k] = i;
        carry_history(&world->pp, &world->pp_old, i);
        carry_history(&world->pw, &world->pw_old, i);
    }
}

static int ensure_work(dt_world *world)
{
    int n = world->particles.count;
    int workers = dt_pool_size(world->pool);
    dt_neighbour_work *work = world->neighbour_work;
    if (!work) {
        work = calloc(1, sizeof *work);
        if (!work) return -1;
        work->workers = workers;
        work->buffer = calloc((size_t)workers, sizeof *work->buffer);
        work->pair_count_of = malloc(sizeof(int32_t) * (size_t)(n + 1));
        work->wall_count_of = malloc(sizeof(int32_t) * (size_t)(n + 1));
        world->grid.cell_particle = malloc(sizeof(int32_t) * (size_t)(n + 1));
        world->grid.particle_cell = malloc(sizeof(int32_t) * (size_t)(n + 1));
        world->neighbour_work = work;
        if (!work->buffer || !work->pair_count_of || !work->wall_count_of ||
            !world->grid.cell_particle || !world->grid.particle_cell)
            return -1;
    }
    return 0;
}

/* The list that was current becomes the old one; the new one reuses the
** old one's storage. */
static void swap_lists(dt_contact_list *a, dt_contact_list *b)
{
    dt_contact_list t = *a;
    *a = *b;
    *b = t;
}

static int reserve_like(dt_world *world, dt_contact_list *list, int count, bool two_sided)
{
    if (count <= list->capacity) return 0;
    int capacity = count + count / 2 + 64;
    return dt_contact_list_reserve(list, capacity, world->has_rolling, world->has_eepa, two_sided);
}

int dt_neighbour_rebuild(dt_world *world, dt_error *err)
{
    static const char oom[] = "neighbour search: out of memory";
    if (ensure_work(world)) return dt_fail(err, DT_ERR_INTERNAL, "%s", oom);
    int n = world->particles.count;
    if (n == 0) return 0;
    if (bin_particles(world, err)) return -1;
    dt_pool_run(world->pool, collect_candidates, world);
    dt_neighbour_work *work = world->neighbour_work;
    for (int w = 0; w < work->workers; w++)
        if (work->buffer[w].oom) return dt_fail(err, DT_ERR_INTERNAL, "%s", oom);

    swap_lists(&world->pp, &world->pp_old);
    swap_lists(&world->pw, &world->pw_old);
    if (prefix_starts(&world->pp, work->pair_count_of, n) || prefix_starts(&world->pw, work->wall_count_of, n) ||
        reserve_like(world, &world->pp, world->pp.count, true) ||
        reserve_like(world, &world->pw, world->pw.count, false))
        return dt_fail(err, DT_ERR_INTERNAL, "%s", oom);
    dt_pool_run(world->pool, assemble, world);

    dt_particles *p = &world->particles;
    memcpy(p->ref_x, p->px, sizeof(double) * (size_t)n);
    memcpy(p->ref_y, p->py, sizeof(double) * (size_t)n);
    memcpy(p->ref_z, p->pz, sizeof(double) * (size_t)n);
    for (int w = 0; w < world->wall_count; w++)
        memcpy(world->walls[w].ref_point, world->walls[w].point, sizeof(double[3]));
    world->stats.neighbour_builds++;
    world->needs_rebuild = false;
    return 0;
}

void dt_neighbour_free(dt_world *world)
{
    dt_neighbour_work *work = world->neighbour_work;
    if (work) {
        for (int w = 0; w < work->workers; w++) {
            free(work->buffer[w].pairs);
            free(work->buffer[w].walls);
        }
        free(work->buffer);
        free(work->pair_count_of);
        free(work->wall_count_of);
        free(work);
    }
    free(world->grid.cell_start);
    free(world->grid.cell_cursor);
    free(world->grid.cell_particle);
    free(world->grid.particle_cell);
    world->neighbour_work = NULL;
}
