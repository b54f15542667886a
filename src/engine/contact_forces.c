/*
** The contacts of one force evaluation with their forces
** (include/demtrace/world.h, "the contacts of a force evaluation"), for
** the contact network of the VTK export.
**
** The force kernels (forces.c) keep no per-contact force for particle
** pairs: the lanes' results go straight into the particles' sums. So this
** pass evaluates the contacts once more, on its own, at the same point of
** the step and with the same code: the listed contacts that touch
** (dt_touches, dt_gather_wall), gathered into a batch's lanes
** (engine/contact_gather.h), the pair geometry and the world's law for its
** convention rules and models (engine/contact_batch.h) over them. Every input
** is the one the kernel reads, so every result is the kernel's bits, and
** the kernel's order of adding them reproduces each particle's total
** (tests/cli/test_vtk.py checks exactly that against the step's force
** array).
**
** The pass changes nothing: the law updates the history in the lanes, and
** EEPA's in a scratch copy, never in the contacts. It runs before the
** kernels in the step (step.c), on the history they are about to read.
*/
#include "engine/contact_batch.h"
#include "engine/contact_gather.h"
#include "engine/world_impl.h"
#include "integrators/integrator.h"

#include <stdlib.h>
#include <string.h>

void dt_contact_forces_free(dt_contact_forces *contacts)
{
    free(contacts->contact);
    memset(contacts, 0, sizeof *contacts);
}

/* Room for `more` contacts beyond count. */
static int reserve(dt_contact_forces *out, int more)
{
    if (out->count + more <= out->capacity) return 0;
    int capacity = out->capacity ? out->capacity : 256;
    while (capacity < out->count + more) capacity *= 2;
    dt_contact_force *bigger = realloc(out->contact, sizeof *bigger * (size_t)capacity);
    if (!bigger) return -1;
    out->contact = bigger;
    out->capacity = capacity;
    return 0;
}

/* A pass's batch and what maps its lanes back to the contacts. */
typedef struct pass {
    const dt_world *world;
    dt_batch_law law;
    bool fresh;                           /* evaluate with empty history */
    dt_contact_batch *batch;
    dt_contact_list scratch;              /* the law's list: only its eepa, by lane */
    dt_eepa_state eepa[DT_BATCH_LANES];
    int32_t contact[DT_BATCH_LANES];      /* each lane's contact in its list */
} pass;

/* Evaluate the batch of contacts of `list` (walls: wall contacts), append
** their results to `out`, and empty it. */
static int flush(pass *s, const dt_contact_list *list, bool walls, dt_contact_forces *out)
{
    dt_contact_batch *b = s->batch;
    if (b->count == 0) return 0;
    if (reserve(out, b->count)) return -1;
    for (int l = 0; l < b->count; l++) {
        int k = b->contact[l];
        s->contact[l] = k;
        b->contact[l] = l;  /* the law finds lane l's EEPA history in scratch.eepa[l] */
        if (s->scratch.eepa) {
            if (s->fresh) memset(&s->eepa[l], 0, sizeof s->eepa[l]);
            else s->eepa[l] = list->eepa[k];
        }
        if (s->fresh) {
            b->sx[l] = b->sy[l] = b->sz[l] = 0.0;
            b->rx[l] = b->ry[l] = b->rz[l] = 0.0;
        }
    }
    if (!walls) dt_batch_pair_geometry(b);
    s->law(s->world, &s->scratch, b);
    for (int l = 0; l < b->count; l++) {
        int k = s->contact[l];
        out->contact[out->count++] = (dt_contact_force){
            .i = list->i[k], .j = list->j[k], .wall = walls,
            .overlap = b->overlap[l],
            .normal = {b->nx[l], b->ny[l], b->nz[l]},
            .fn_elastic = b->fn_elastic[l], .fn_total = b->fn_total[l],
            .force = {b->fx[l], b->fy[l], b->fz[l]},
        };
    }
    b->count = 0;
    return 0;
}

/* Every listed contact that touches now: particle pairs in list order, then
** wall contacts in list order. */
static int collect(pass *s, dt_contact_forces *out)
{
    const dt_world *world = s->world;
    const dt_particles *p = &world->particles;
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    const bool rolling = world->has_rolling;
    dt_contact_batch *b = s->batch;
    for (int i = 0; i < p->count && pp->count; i++) {
        if (pp->start[i] == pp->start[i + 1]) continue;
        dt_row_particle a = dt_load_row_particle(world, i);
        for (int k = pp->start[i]; k < pp->start[i + 1]; k++) {
            if (!dt_touches(p->px, p->py, p->pz, p->radius, &a, pp->j[k])) continue;
            if (b->count == DT_BATCH_LANES && flush(s, pp, false, out)) return -1;
            dt_gather_pair(world, &a, k, rolling, b);
        }
    }
    if (flush(s, pp, false, out)) return -1;
    out->pair_count = out->count;
    for (int i = 0; i < p->count && pw->count; i++) {
        if (pw->start[i] == pw->start[i + 1]) continue;
        dt_row_particle a = dt_load_row_particle(world, i);
        for (int k = pw->start[i]; k < pw->start[i + 1]; k++) {
            if (b->count == DT_BATCH_LANES && flush(s, pw, true, out)) return -1;
            dt_gather_wall(world, &a, k, rolling, b);
        }
    }
    return flush(s, pw, true, out);
}

int dt_contact_forces_collect(const dt_world *world, bool fresh, dt_contact_forces *out, dt_error *err)
{
    out->count = out->pair_count = 0;
    pass *s = calloc(1, sizeof *s);
    size_t batch_size = (sizeof(dt_contact_batch) + 63) / 64 * 64;
    dt_contact_batch *batch = aligned_alloc(64, batch_size);
    int rc = -1;
    if (s && batch) {
        memset(batch, 0, batch_size);
        s->world = world;
        s->law = dt_batch_law_for(world);
        s->fresh = fresh;
        s->batch = batch;
        s->scratch.eepa = world->has_eepa ? s->eepa : NULL;
        rc = collect(s, out);
    }
    free(batch);
    free(s);
    if (rc) {
        out->count = out->pair_count = 0;
        return dt_fail(err, DT_ERR_INTERNAL, "out of memory for the contacts of the force evaluation");
    }
    return 0;
}

int dt_world_initial_contacts(const dt_world *world, dt_contact_forces *contacts, dt_error *err)
{
    contacts->count = contacts->pair_count = 0;
    if (world->step != 0)
        return dt_fail(err, DT_ERR_INPUT, "the contacts of the initial force evaluation: the world is at step "
                       "%llu; expected step 0", (unsigned long long)world->step);
    if (!world->integrator->forces_after_drift) return 0;
    return dt_contact_forces_collect(world, true, contacts, err);
}
