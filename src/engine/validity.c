/*
** Validity checks (see validity.h; policy and thresholds: docs/robustness.md).
**
** Each check is a pair of functions in one table: `measure` finds the
** largest ratio of the step and `describe` writes the message, only for a
** ratio above a level. The particles are read once for all checks
** (particle_pass).
**
** The energy check's reasoning: between the window's reference step r and
** now, the kinetic energy (translation + rotation) can grow only by
**   - what the contacts of step r give back: bounded by
**     STORED_FACTOR x sum |F_elastic| delta (Hertz stores 0.4 F delta, a linear
**     spring 0.5 F delta; the factor leaves room for tangential and rolling
**     springs and for adhesion's pull),
**   - the work of gravity, g . (sum m x(now) - sum m x(before)) between
**     checks (exact while g is constant),
**   - the work of moving walls, their power sum F . v_wall over their
**     contacts at the check times the time since the last check.
** Damping only takes energy away. What exceeds that was made by the
** integrator: a time step too large for the contacts.
*/
#include "engine/validity.h"

#include <math.h>
#include <stdio.h>

#define STORED_FACTOR 1.5

typedef struct measured {
    double value;
    int particle, other, wall;
} measured;

/* What the checks read from the particles, in one pass in id order: ties
** go to the lowest id. */
typedef struct particle_pass {
    double kinetic;      /* J, translation and rotation */
    double moment[3];    /* sum m x, kg m */
    double max_speed2;   /* m^2/s^2 */
    int fastest;
    double max_outside2; /* squared distance outside the box, m^2 */
    int farthest;
} particle_pass;

typedef struct check_ops {
    void (*measure)(dt_validity *v, const dt_world *world, const particle_pass *pass, measured *m);
    void (*describe)(const dt_validity *v, const dt_world *world, const measured *m,
                     char *out, int size);
} check_ops;

static double outside(double x, double lo, double hi)
{
    return x < lo ? lo - x : (x > hi ? x - hi : 0.0);
}

/* Four partial sums, each over the particles k with k mod 4 = lane, added
** in lane order at the end: the same bits for any thread count (the pass
** is serial), and four independent add chains instead of one, which is
** what the loop's time is made of under -fno-associative-math. */
enum { LANES = 4 };

static double lane_sum(const double lane[LANES])
{
    return ((lane[0] + lane[1]) + lane[2]) + lane[3];
}

/* Particle k into lane l of the sums and into the running maxima. */
typedef struct pass_state {
    double e[LANES], mx[LANES], my[LANES], mz[LANES];
    double best_s2, best_o2;
    int fastest, farthest;
} pass_state;

static inline __attribute__((always_inline)) void pass_particle(const dt_validity *v,
                                                                const dt_particles *p, int k,
                                                                int l, pass_state *s)
{
    double m = p->mass[k], r = p->radius[k];
    double s2 = p->vx[k] * p->vx[k] + p->vy[k] * p->vy[k] + p->vz[k] * p->vz[k];
    double w2 = p->wx[k] * p->wx[k] + p->wy[k] * p->wy[k] + p->wz[k] * p->wz[k];
    /* a solid sphere's I = 0.4 m r^2 (world.c); 0 when rotation is fixed */
    double inertia = p->inv_inertia[k] > 0.0 ? 0.4 * m * r * r : 0.0;
    s->e[l] += 0.5 * (m * s2 + inertia * w2);
    s->mx[l] += m * p->px[k];
    s->my[l] += m * p->py[k];
    s->mz[l] += m * p->pz[k];
    if (s2 > s->best_s2) {
        s->best_s2 = s2;
        s->fastest = k;
    }
    double dx = outside(p->px[k], v->box_lo[0], v->box_hi[0]);
    double dy = outside(p->py[k], v->box_lo[1], v->box_hi[1]);
    double dz = outside(p->pz[k], v->box_lo[2], v->box_hi[2]);
    double o2 = dx * dx + dy * dy + dz * dz;
    if (o2 > s->best_o2) {
        s->best_o2 = o2;
        s->farthest = k;
    }
}

static void particle_pass_run(const dt_validity *v, const dt_particles *p, particle_pass *out)
{
    pass_state s = {.fastest = -1, .farthest = -1};
    int k = 0;
    for (; k + LANES <= p->count; k += LANES)
        for (int l = 0; l < LANES; l++) pass_particle(v, p, k + l, l, &s);
    for (int l = 0; k < p->count; k++, l++) pass_particle(v, p, k, l, &s);
    *out = (particle_pass){lane_sum(s.e), {lane_sum(s.mx), lane_sum(s.my), lane_sum(s.mz)},
                           s.best_s2, s.fastest, s.best_o2, s.farthest};
}

static double stored_bound(const dt_contact_list *list)
{
    double e = 0.0;
    for (int k = 0; k < list->count; k++)
        if (list->touching[k]) e += fabs(list->fn_elastic[k]) * list->overlap[k];
    return STORED_FACTOR * e;
}

/* Power of the moving walls on the particles, W. */
static double wall_power(const dt_world *world)
{
    bool moving = false;
    for (int w = 0; w < world->wall_count; w++) {
        const double *u = world->walls[w].velocity;
        if (u[0] != 0.0 || u[1] != 0.0 || u[2] != 0.0) moving = true;
    }
    if (!moving) return 0.0;
    const dt_contact_list *pw = &world->pw;
    double power = 0.0;
    for (int k = 0; k < pw->count; k++) {
        if (!pw->touching[k]) continue;
        const double *f = &pw->force[3 * k], *u = world->walls[pw->j[k]].velocity;
        power += f[0] * u[0] + f[1] * u[1] + f[2] * u[2];
    }
    return power;
}

static void energy_reference(dt_validity *v, const dt_world *world, const particle_pass *pass)
{
    for (int c = 0; c < 3; c++) v->moment[c] = pass->moment[c];
    v->checked_step = world->step;
    v->window = (dt_energy_window){
        .ref_step = world->step,
        .ref_kinetic = pass->kinetic,
        .ref_stored = stored_bound(&world->pp) + stored_bound(&world->pw),
    };
}

static void measure_energy(dt_validity *v, const dt_world *world, const particle_pass *pass,
                           measured *m)
{
    const double *moment = pass->moment;
    double kinetic = pass->kinetic;
    const double *g = world->gravity;
    dt_energy_window *w = &v->window;
    w->work += g[0] * (moment[0] - v->moment[0]) + g[1] * (moment[1] - v->moment[1]) +
               g[2] * (moment[2] - v->moment[2]) +
               (double)(world->step - v->checked_step) * world->dt * wall_power(world);
    v->checked_step = world->step;
    for (int c = 0; c < 3; c++) v->moment[c] = moment[c];
    double available = w->ref_kinetic + w->ref_stored + w->work;
    double scale = w->ref_kinetic + w->ref_stored + fabs(w->work);
    double excess = kinetic - available;
    *m = (measured){.value = 0.0, .particle = -1, .other = -1, .wall = -1};
    if (excess > 0.0) m->value = scale > 0.0 ? excess / scale : INFINITY;
    v->kinetic = kinetic;
    v->measured = *w;
    if (world->step - w->ref_step >= (uint64_t)v->def.energy_window) energy_reference(v, world, pass);
}

static void describe_energy(const dt_validity *v, const dt_world *world, const measured *m,
                            char *out, int size)
{
    (void)m;
    const dt_energy_window *w = &v->measured;
    snprintf(out, (size_t)size,
             "kinetic energy %.6g J, more than the %.6g J available since step %llu "
             "(%.6g J kinetic + at most %.6g J from the contacts + %.6g J of gravity and wall work); "
             "the time step %.3g s may be too large for these contacts",
             v->kinetic, w->ref_kinetic + w->ref_stored + w->work, (unsigned long long)w->ref_step,
             w->ref_kinetic, w->ref_stored, w->work, world->dt);
}

/* The contact into m when it is deeper than m's relative to its smaller
** radius r: overlap > best r, a multiplication; the division only for a
** new best. */
static void deepest(measured *m, double overlap, double r, int particle, int other, int wall)
{
    if (overlap > m->value * r) *m = (measured){overlap / r, particle, other, wall};
}

static double smaller_radius(const dt_particles *p, int i, int j)
{
    return p->radius[i] < p->radius[j] ? p->radius[i] : p->radius[j];
}

/* The deepest contact relative to its smaller radius, from the slots the
** force kernel wrote; list order breaks ties. */
static void measure_overlap(dt_validity *v, const dt_world *world, const particle_pass *pass,
                            measured *m)
{
    (void)v;
    (void)pass;
    const dt_particles *p = &world->particles;
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    *m = (measured){.value = 0.0, .particle = -1, .other = -1, .wall = -1};
    for (int k = 0; k < pp->count; k++)
        if (pp->touching[k])
            deepest(m, pp->overlap[k], smaller_radius(p, pp->i[k], pp->j[k]), pp->i[k], pp->j[k], -1);
    for (int k = 0; k < pw->count; k++)
        if (pw->touching[k]) deepest(m, pw->overlap[k], p->radius[pw->i[k]], pw->i[k], -1, pw->j[k]);
}

/* The same from the positions alone (the overlaps the force kernel computes:
** forces.c), over the listed pairs: in the initial state the kernel has
** not run yet for an integrator that evaluates before it moves. */
static void measure_initial_overlap(const dt_world *world, measured *m)
{
    const dt_particles *p = &world->particles;
    const dt_contact_list *pp = &world->pp, *pw = &world->pw;
    *m = (measured){.value = 0.0, .particle = -1, .other = -1, .wall = -1};
    for (int k = 0; k < pp->count; k++) {
        int i = pp->i[k], j = pp->j[k];
        double dx = p->px[j] - p->px[i], dy = p->py[j] - p->py[i], dz = p->pz[j] - p->pz[i];
        double overlap = p->radius[i] + p->radius[j] - sqrt(dx * dx + dy * dy + dz * dz);
        deepest(m, overlap, smaller_radius(p, i, j), i, j, -1);
    }
    for (int k = 0; k < pw->count; k++) {
        int i = pw->i[k];
        double x[3] = {p->px[i], p->py[i], p->pz[i]}, nearest[3];
        deepest(m, p->radius[i] - dt_wall_nearest_point(&world->walls[pw->j[k]], x, nearest), p->radius[i], i,
                -1, pw->j[k]);
    }
}

static void describe_overlap(const dt_validity *v, const dt_world *world, const measured *m,
                             char *out, int size)
{
    (void)v;
    const dt_particles *p = &world->particles;
    double r = p->radius[m->particle];
    if (m->other >= 0 && p->radius[m->other] < r) r = p->radius[m->other];
    char partner[96];
    if (m->other >= 0) snprintf(partner, sizeof partner, "particles %d and %d", m->particle, m->other);
    else snprintf(partner, sizeof partner, "particle %d and wall %d (%s)", m->particle, m->wall,
                  world->walls[m->wall].def.name);
    snprintf(out, (size_t)size, "%s overlap by %.6g m, %.4g of the smaller radius %.6g m",
             partner, m->value * r, m->value, r);
}

/* The fastest particle: |v| dt is about the next step's displacement. */
static void measure_motion(dt_validity *v, const dt_world *world, const particle_pass *pass,
                           measured *m)
{
    (void)v;
    *m = (measured){sqrt(pass->max_speed2) * world->dt / world->skin, pass->fastest, -1, -1};
}

static void describe_motion(const dt_validity *v, const dt_world *world, const measured *m,
                            char *out, int size)
{
    (void)v;
    snprintf(out, (size_t)size,
             "particle %d moves %.6g m per step (speed %.6g m/s x time step %.3g s), %.4g of the "
             "neighbour skin %.6g m: contacts can be missed (tunnelling)",
             m->particle, m->value * world->skin, m->value * world->skin / world->dt, world->dt,
             m->value, world->skin);
}

static void measure_domain(dt_validity *v, const dt_world *world, const particle_pass *pass,
                           measured *m)
{
    (void)world;
    *m = (measured){sqrt(pass->max_outside2) / v->margin, pass->farthest, -1, -1};
}

static void describe_domain(const dt_validity *v, const dt_world *world, const measured *m,
                            char *out, int size)
{
    const dt_particles *p = &world->particles;
    int k = m->particle;
    snprintf(out, (size_t)size,
             "particle %d at (%.6g, %.6g, %.6g) m is %.6g m outside the scene's box "
             "[%.6g, %.6g] x [%.6g, %.6g] x [%.6g, %.6g] m, %.4g of the margin %.6g m",
             k, p->px[k], p->py[k], p->pz[k], m->value * v->margin, v->box_lo[0], v->box_hi[0],
             v->box_lo[1], v->box_hi[1], v->box_lo[2], v->box_hi[2], m->value, v->margin);
}

static const check_ops checks[DT_CHECK_COUNT] = {
    [DT_CHECK_ENERGY] = {measure_energy, describe_energy},
    [DT_CHECK_OVERLAP] = {measure_overlap, describe_overlap},
    [DT_CHECK_MOTION] = {measure_motion, describe_motion},
    [DT_CHECK_DOMAIN] = {measure_domain, describe_domain},
};

static void grow_box(dt_validity *v, const double x[3], double r)
{
    for (int c = 0; c < 3; c++) {
        if (x[c] - r < v->box_lo[c]) v->box_lo[c] = x[c] - r;
        if (x[c] + r > v->box_hi[c]) v->box_hi[c] = x[c] + r;
    }
}

/* A rectangle's corners wherever its motion takes it: it moves in straight
** segments, so the segments' ends bound its path. */
static void grow_box_rectangle(dt_validity *v, const dt_wall_def *def, double duration)
{
    const double *n = def->normal, *u = def->axis_u;
    double w[3] = {n[1] * u[2] - n[2] * u[1], n[2] * u[0] - n[0] * u[2], n[0] * u[1] - n[1] * u[0]};
    for (int s = -1; s < def->motion_count; s++) {
        double t = s < 0 ? 0.0 : def->motion[s].t_end;
        if (t > duration) t = duration;
        double centre[3], velocity[3];
        dt_wall_kinematics(def, t, centre, velocity);
        for (int corner = 0; corner < 4; corner++) {
            double a = corner & 1 ? def->half_u : -def->half_u;
            double b = corner & 2 ? def->half_v : -def->half_v;
            double x[3];
            for (int c = 0; c < 3; c++) x[c] = centre[c] + a * u[c] + b * w[c];
            grow_box(v, x, 0.0);
        }
    }
}

/* The box: the scene's particles at t = 0 (with their radii) and its
** rectangles (planes are unbounded). The margin: the box's largest side plus
** the ballistic reach v_max T + g_max T^2 / 2 over the scene's duration T. */
static void scene_box(dt_validity *v, const dt_scene *scene)
{
    for (int c = 0; c < 3; c++) {
        v->box_lo[c] = INFINITY;
        v->box_hi[c] = -INFINITY;
    }
    double v_max = 0.0, g_max = 0.0;
    for (int k = 0; k < scene->particle_count; k++) {
        const dt_particle_def *d = &scene->particles[k];
        grow_box(v, d->position, d->radius);
        double s = sqrt(d->velocity[0] * d->velocity[0] + d->velocity[1] * d->velocity[1] +
                        d->velocity[2] * d->velocity[2]);
        if (s > v_max) v_max = s;
    }
    for (int w = 0; w < scene->wall_count; w++)
        if (scene->walls[w].kind == DT_WALL_RECTANGLE) grow_box_rectangle(v, &scene->walls[w], scene->duration);
    for (int s = 0; s < scene->gravity_count; s++) {
        const double *g = scene->gravity[s].g;
        double a = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (a > g_max) g_max = a;
    }
    double side = 0.0;
    for (int c = 0; c < 3; c++)
        if (v->box_hi[c] - v->box_lo[c] > side) side = v->box_hi[c] - v->box_lo[c];
    double t = scene->duration;
    v->margin = side + v_max * t + 0.5 * g_max * t * t;
}

void dt_validity_init(dt_validity *v, const dt_world *world, uint64_t last_step)
{
    *v = (dt_validity){.def = world->scene->validity, .last_step = last_step};
    if (v->def.every < 1) v->def.every = 1;
    if (v->def.energy_window < 1) v->def.energy_window = 1;
    scene_box(v, world->scene);
    particle_pass pass;
    particle_pass_run(v, &world->particles, &pass);
    energy_reference(v, world, &pass);
}

bool dt_validity_due(const dt_validity *v, uint64_t step)
{
    return step % (uint64_t)v->def.every == 0 || step == v->last_step;
}

static bool check_on(const dt_validity *v, int k)
{
    return v->def.limits[k].warn > 0.0 || v->def.limits[k].stop > 0.0;
}

/* Check k's measurement m against its levels: 1 with the finding in f when
** it is a stop or a warning not given before, else 0. */
static int judge(dt_validity *v, const dt_world *world, int k, const measured *m, dt_validity_finding *f)
{
    const dt_check_limits *limits = &v->def.limits[k];
    bool stop = limits->stop > 0.0 && m->value > limits->stop;
    bool warn = !stop && limits->warn > 0.0 && m->value > limits->warn && !v->warned[k];
    if (!stop && !warn) return 0;
    if (warn) v->warned[k] = true;
    *f = (dt_validity_finding){.check = (dt_check_kind)k, .stop = stop, .value = m->value,
                               .limit = stop ? limits->stop : limits->warn,
                               .particle = m->particle, .other = m->other, .wall = m->wall};
    char what[560];
    checks[k].describe(v, world, m, what, sizeof what);
    snprintf(f->message, sizeof f->message, "step %llu (t = %.9g s): %s (%s above %g)",
             (unsigned long long)world->step, dt_world_time(world), what, stop ? "stop" : "warn", f->limit);
    return 1;
}

int dt_validity_check(dt_validity *v, const dt_world *world, dt_validity_finding found[DT_CHECK_COUNT])
{
    int count = 0;
    if (!dt_validity_due(v, world->step)) return 0;
    bool any = false;
    for (int k = 0; k < DT_CHECK_COUNT; k++) any |= check_on(v, k);
    if (!any) return 0;
    particle_pass pass;
    particle_pass_run(v, &world->particles, &pass);
    for (int k = 0; k < DT_CHECK_COUNT; k++) {
        if (!check_on(v, k)) continue;
        measured m;
        checks[k].measure(v, world, &pass, &m);
        count += judge(v, world, k, &m, &found[count]);
    }
    return count;
}

int dt_validity_check_start(dt_validity *v, const dt_world *world, dt_validity_finding found[DT_CHECK_COUNT])
{
    if (!check_on(v, DT_CHECK_OVERLAP)) return 0;
    measured m;
    measure_initial_overlap(world, &m);
    return judge(v, world, DT_CHECK_OVERLAP, &m, &found[0]);
}

void dt_validity_event_kind(const dt_validity_finding *f, char *out, int size)
{
    snprintf(out, (size_t)size, "%s%s", dt_check_name(f->check), f->stop ? "" : "_warning");
}
