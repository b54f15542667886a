/*
** Perturbations (see include/demtrace/perturb.h): parse "STEP:PARTICLE:FIELD",
** flip one bit, wrap an output so a run does it, and read back the flips a
** trace recorded so that re-execution can repeat them.
**
** The wrapper holds the run loop's world as a non-const pointer given by
** the caller: outputs only see a const world, and this is the one output
** whose job is to change it.
*/
#include "demtrace/perturb.h"

#include "engine/world_impl.h"
#include "trace/trace_internal.h"

#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const field_names[DT_FIELD_COUNT] = {
    "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
};

const char *dt_particle_field_name(dt_particle_field field)
{
    return (unsigned)field < DT_FIELD_COUNT ? field_names[field] : "unknown";
}

int dt_particle_field_from_name(const char *name)
{
    for (int f = 0; f < DT_FIELD_COUNT; f++)
        if (strcmp(name, field_names[f]) == 0) return f;
    return -1;
}

int dt_perturbation_parse(const char *text, const char *what, dt_perturbation *out,
                          dt_error *err)
{
    char field[16];
    unsigned long long step;
    long particle;
    char *end;
    errno = 0;
    step = strtoull(text, &end, 10);
    bool ok = errno == 0 && end != text && *end == ':' && text[0] != '-';
    if (ok) {
        const char *p = end + 1;
        particle = strtol(p, &end, 10);
        ok = errno == 0 && end != p && *end == ':' && particle >= 0 && particle <= INT32_MAX;
    }
    if (ok) {
        size_t length = strlen(end + 1);
        ok = length > 0 && length < sizeof field;
        if (ok) memcpy(field, end + 1, length + 1);
    }
    int f = ok ? dt_particle_field_from_name(field) : -1;
    if (f < 0)
        return dt_fail(err, DT_ERR_INPUT, "%s: expected STEP:PARTICLE:FIELD with FIELD one of x, y, z, "
                       "vx, vy, vz, wx, wy, wz (e.g. 120:3:vx), got \"%s\"", what, text);
    out->step = step;
    out->particle = (int)particle;
    out->field = (dt_particle_field)f;
    return 0;
}

static double *field_array(dt_world *world, dt_particle_field field)
{
    dt_particles *p = &world->particles;
    double *arrays[DT_FIELD_COUNT] = {p->px, p->py, p->pz, p->vx, p->vy, p->vz, p->wx, p->wy, p->wz};
    return arrays[field];
}

int dt_perturbation_apply(dt_world *world, const dt_perturbation *p, char *message, size_t size,
                          dt_error *err)
{
    if (p->particle >= world->particles.count)
        return dt_fail(err, DT_ERR_INPUT, "--perturb: particle %d does not exist; the scene has %d "
                       "particles (0 to %d)", p->particle, world->particles.count,
                       world->particles.count - 1);
    if (world->step != p->step)
        return dt_fail(err, DT_ERR_INTERNAL, "--perturb: the world is at step %" PRIu64 ", not %" PRIu64,
                       world->step, p->step);
    double *value = &field_array(world, p->field)[p->particle];
    double before = *value;
    uint64_t bits;
    memcpy(&bits, value, sizeof bits);
    bits ^= 1u;
    memcpy(value, &bits, sizeof bits);
    if (message)
        snprintf(message, size, "%" PRIu64 ":%d:%s: flipped the last bit of particle %d's %s after "
                 "step %" PRIu64 ": %.17g -> %.17g", p->step, p->particle,
                 dt_particle_field_name(p->field), p->particle, dt_particle_field_name(p->field),
                 p->step, before, *value);
    return 0;
}

/* ---- the wrapper ----------------------------------------------------------- */

static int wrap_begin(void *self, const dt_run_identity *id, const dt_world *w, dt_error *err)
{
    dt_perturb_output *po = self;
    if (po->bad_spec) {
        if (err) *err = po->parse_error;
        return -1;
    }
    if (po->p.particle >= w->particles.count)
        return dt_fail(err, DT_ERR_INPUT, "%s: particle %d does not exist; the scene has %d "
                       "particles (0 to %d)", po->what, po->p.particle, w->particles.count,
                       w->particles.count - 1);
    return po->inner.begin ? po->inner.begin(po->inner.self, id, w, err) : 0;
}

static int wrap_step(void *self, const dt_world *w, dt_error *err)
{
    dt_perturb_output *po = self;
    if (w == po->world && w->step == po->p.step) {
        char message[512];
        if (dt_perturbation_apply(po->world, &po->p, message, sizeof message, err)) return -1;
        if (po->inner.event &&
            po->inner.event(po->inner.self, w, DT_PERTURBATION_EVENT, message, err))
            return -1;
    }
    return po->inner.step ? po->inner.step(po->inner.self, w, err) : 0;
}

static int wrap_kpi(void *self, const dt_world *w, const char *const *names, const double *values,
                    int count, dt_error *err)
{
    dt_perturb_output *po = self;
    return po->inner.kpi ? po->inner.kpi(po->inner.self, w, names, values, count, err) : 0;
}

static int wrap_final_kpi(void *self, const dt_world *w, const char *name, double value,
                          const char *details, dt_error *err)
{
    dt_perturb_output *po = self;
    return po->inner.final_kpi ? po->inner.final_kpi(po->inner.self, w, name, value, details, err) : 0;
}

static int wrap_event(void *self, const dt_world *w, const char *kind, const char *message,
                      dt_error *err)
{
    dt_perturb_output *po = self;
    return po->inner.event ? po->inner.event(po->inner.self, w, kind, message, err) : 0;
}

static int wrap_end(void *self, const dt_world *w, const char *status, dt_error *err)
{
    dt_perturb_output *po = self;
    return po->inner.end ? po->inner.end(po->inner.self, w, status, err) : 0;
}

void dt_perturb_wrap(dt_perturb_output *po, const char *what, const char *spec, dt_world *world,
                     dt_output *out)
{
    if (!spec) return;
    memset(po, 0, sizeof *po);
    po->inner = *out;
    po->world = world;
    po->what = what;
    po->bad_spec = dt_perturbation_parse(spec, what, &po->p, &po->parse_error) != 0;
    *out = (dt_output){.self = po, .begin = wrap_begin, .step = wrap_step, .kpi = wrap_kpi,
                       .final_kpi = wrap_final_kpi, .event = wrap_event, .end = wrap_end};
}

/* ---- reading them back ----------------------------------------------------- */

/* One perturbation event's row; context: how to name it in an error. */
static int decode_perturbation(sqlite3_stmt *st, void *item, void *context, dt_error *err)
{
    /* the message starts with the spec: "120:3:vx: flipped ..." */
    char spec[64];
    const char *message = dt_store_text(st, 1);
    const char *colon = strstr(message, ": ");
    size_t length = colon ? (size_t)(colon - message) : strlen(message);
    snprintf(spec, sizeof spec, "%.*s", (int)(length < sizeof spec ? length : sizeof spec - 1), message);
    return dt_perturbation_parse(spec, context, item, err) ? -1 : 0;
}

int dt_trace_read_perturbations(dt_trace *trace, int64_t run, dt_perturbation **out,
                                size_t *count, dt_error *err)
{
    dt_store *s = &trace->store;
    *out = NULL;
    *count = 0;
    sqlite3_stmt *st;
    if (dt_store_prepare(s, &st, "SELECT step, message FROM events WHERE run = ?1 AND kind = ?2"
                         " ORDER BY step, id", err))
        return -1;
    const char *doing = "reading the perturbation events";
    int row = dt_store_query(s, st, doing, err, "it", run, DT_PERTURBATION_EVENT);
    char what[1200];
    snprintf(what, sizeof what, "%s: run %lld: a perturbation event", s->path, (long long)run);
    void *list;
    if (dt_store_collect(s, st, row, doing, sizeof(dt_perturbation), decode_perturbation, what, NULL, &list,
                         count, err))
        return -1;
    *out = list;
    return 0;
}
