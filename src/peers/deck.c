/*
** Deck export, the part both peers share (include/demtrace/deck.h): the
** checks, the atom types, the timeline of run chunks, the data file with
** the exact initial positions and velocities, and the box.
*/
#include "common/out_file.h"
#include "peers/deck_internal.h"
#include "scene/text.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const peer_names[DT_PEER_COUNT] = {"liggghts", "lammps"};

const char *dt_peer_name(dt_peer_code code)
{
    return peer_names[code];
}

int dt_peer_from_name(const char *name)
{
    for (int k = 0; k < DT_PEER_COUNT; k++)
        if (strcmp(name, peer_names[k]) == 0) return k;
    return -1;
}

const char *dt_deck_axis(const double normal[3], int *axis)
{
    static const char *const names[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; c++) {
        if (fabs(normal[c]) == 1.0 && normal[(c + 1) % 3] == 0.0 && normal[(c + 2) % 3] == 0.0) {
            *axis = c;
            return names[c];
        }
    }
    return NULL;
}

/* Motion segments become run chunks: a wall moves during the steps whose
** evaluation time is in (from, to] (engine/walls.c). */
static long long step_of(double t, double dt)
{
    return llround(t / dt);
}

void dt_deck_wall_velocity(const dt_deck *deck, const dt_wall_def *wall, long long first_step, double v[3])
{
    double dt = deck->scene->time_step;
    v[0] = v[1] = v[2] = 0.0;
    for (int s = 0; s < wall->motion_count; s++) {
        const dt_motion_segment *seg = &wall->motion[s];
        if (first_step >= step_of(seg->t_start, dt) && first_step < step_of(seg->t_end, dt))
            for (int c = 0; c < 3; c++) v[c] = seg->velocity[c];
    }
}

long long dt_deck_previous_first(const dt_deck *deck, int chunk)
{
    return chunk >= 2 ? deck->chunk_end[chunk - 2] : 0;
}

/* The first step whose evaluation time (double)step * dt reaches t, as the
** engine computes it (engine/step.c, engine/walls.c). */
static long long first_step_at(double t, double dt)
{
    long long k = (long long)ceil(t / dt);
    while (k > 0 && (double)(k - 1) * dt >= t) k--;
    while ((double)k * dt < t) k++;
    return k;
}

/* Gravity: a constant fix, or for a schedule equal-style variables of the
** step, so that the force evaluation of step k sees g(k dt) exactly as
** demtrace's does (a fix changed between runs would be off by half a kick). */
static void write_gravity(const dt_deck *d, FILE *f)
{
    const dt_scene *s = d->scene;
    if (s->gravity_count == 0) return;
    if (s->gravity_count == 1) {
        const double *g = s->gravity[0].g;
        double mag = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        if (mag > 0)
            fprintf(f, "fix gravity all gravity %.17g vector %.17g %.17g %.17g\n", mag, g[0] / mag, g[1] / mag,
                    g[2] / mag);
        return;
    }
    static const char *const axes[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; c++) {
        fprintf(f, "variable g%s equal \"0", axes[c]);
        for (int k = 0; k < s->gravity_count; k++) {
            long long from = first_step_at(s->gravity[k].t_start, s->time_step);
            fprintf(f, " + (%.17g) * (step >= %lld)", s->gravity[k].g[c], from);
            if (k + 1 < s->gravity_count)
                fprintf(f, " * (step < %lld)", first_step_at(s->gravity[k + 1].t_start, s->time_step));
        }
        fputs("\"\n", f);
    }
    fputs("variable gmag equal \"sqrt(v_gx^2 + v_gy^2 + v_gz^2)\"\n"
          "fix gravity all gravity v_gmag vector v_gx v_gy v_gz\n", f);
}

static int compare_steps(const void *a, const void *b)
{
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

static void build_timeline(dt_deck *d)
{
    const dt_scene *s = d->scene;
    long long marks[DT_DECK_MAX_CHUNKS];
    int n = 0;
    for (int w = 0; w < s->wall_count; w++)
        for (int m = 0; m < s->walls[w].motion_count && n + 2 < DT_DECK_MAX_CHUNKS - 1; m++) {
            marks[n++] = step_of(s->walls[w].motion[m].t_start, s->time_step);
            marks[n++] = step_of(s->walls[w].motion[m].t_end, s->time_step);
        }
    marks[n++] = d->total_steps;
    qsort(marks, (size_t)n, sizeof marks[0], compare_steps);
    d->chunk_count = 0;
    for (int k = 0; k < n; k++) {
        long long m = marks[k] < d->total_steps ? marks[k] : d->total_steps;
        long long previous = d->chunk_count ? d->chunk_end[d->chunk_count - 1] : 0;
        if (m > previous) d->chunk_end[d->chunk_count++] = m;
    }
}

static long long gcd(long long a, long long b)
{
    while (b) {
        long long t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* Shared refusals: what neither peer has. */
static int check_scene(const dt_scene *s, dt_error *err)
{
    for (int k = 0; k < s->interaction_count; k++) {
        const dt_interaction *in = &s->interactions[k];
        if (in->model == DT_MODEL_EEPA)
            return dt_fail(err, DT_ERR_INPUT, "%s: interactions[%d] is EEPA, which has no counterpart in "
                           "LIGGGHTS 3.8 or LAMMPS (Debian); expected hertz_mindlin", s->source_path, k);
        if (in->beta_normal != in->beta_tangential)
            return dt_fail(err, DT_ERR_INPUT, "%s: interactions[%d] has beta_normal %.17g and beta_tangential "
                           "%.17g; the peers take one damping ratio, expected them equal", s->source_path, k,
                           in->beta_normal, in->beta_tangential);
        if (in->beta_normal >= 1.0)
            return dt_fail(err, DT_ERR_INPUT, "%s: interactions[%d]: beta %.17g >= 1 has no restitution; "
                           "expected beta < 1", s->source_path, k, in->beta_normal);
    }
    for (int m = 0; m < s->material_count; m++) {
        const dt_material *mat = &s->materials[m];
        double e_of_g = 2.0 * mat->shear_modulus * (1.0 + mat->poisson);
        if (fabs(mat->youngs_modulus - e_of_g) > 1e-12 * e_of_g)
            return dt_fail(err, DT_ERR_INPUT, "%s: materials.%s: E = %.17g and G = %.17g disagree with nu; the "
                           "peers derive G = E / (2 (1 + nu)), expected one modulus", s->source_path, mat->name,
                           mat->youngs_modulus, mat->shear_modulus);
    }
    for (int w = 0; w < s->wall_count; w++) {
        const dt_wall_def *wall = &s->walls[w];
        int axis;
        if (wall->material >= 0 && s->materials[wall->material].rigid)
            return dt_fail(err, DT_ERR_INPUT, "%s: wall %s is rigid; the peers have no rigid walls, expected a "
                           "wall material with moduli", s->source_path, wall->name);
        if (wall->kind == DT_WALL_PLANE && !dt_deck_axis(wall->normal, &axis))
            return dt_fail(err, DT_ERR_INPUT, "%s: wall %s: normal (%g, %g, %g); the peers' plane walls are "
                           "axis-aligned, expected a normal along x, y or z", s->source_path, wall->name,
                           wall->normal[0], wall->normal[1], wall->normal[2]);
    }
    return 0;
}

static int assign_types(dt_deck *d, dt_error *err)
{
    const dt_scene *s = d->scene;
    if (s->material_count > 64) return dt_fail(err, DT_ERR_INPUT, "%s: more than 64 materials", s->source_path);
    bool used[64] = {false};
    int particle_material = -1;
    for (int p = 0; p < s->particle_count; p++) {
        used[s->particles[p].material] = true;
        if (particle_material >= 0 && particle_material != s->particles[p].material) particle_material = -2;
        if (particle_material == -1) particle_material = s->particles[p].material;
    }
    for (int w = 0; w < s->wall_count; w++) {
        if (s->walls[w].material >= 0) {
            used[s->walls[w].material] = true;
        } else if (particle_material < 0) {
            return dt_fail(err, DT_ERR_INPUT, "%s: wall %s has no material and the particles have several; the "
                           "peers give a wall one type, expected a wall material", s->source_path,
                           s->walls[w].name);
        }
    }
    for (int m = 0; m < s->material_count; m++) {
        d->type_of_material[m] = used[m] ? ++d->type_count : 0;
        if (used[m]) d->material_of_type[d->type_count] = m;
    }
    for (int k = 0; k < s->interaction_count; k++) {
        const dt_interaction *in = &s->interactions[k];
        int a = d->type_of_material[in->material_a], b = d->type_of_material[in->material_b];
        if (!a || !b) continue;
        d->pair[a][b] = d->pair[b][a] = in;
        d->rolling |= in->has_rolling;
        d->clamp |= in->clamp_normal_force;
    }
    return 0;
}

int dt_deck_wall_type(const dt_deck *d, const dt_wall_def *wall)
{
    int m = wall->material >= 0 ? wall->material : d->scene->particles[0].material;
    return d->type_of_material[m];
}

static void box_bounds(const dt_deck *d, double lo[3], double hi[3])
{
    const dt_scene *s = d->scene;
    double T = s->duration, r_max = 0.0, g_lo[3] = {0, 0, 0}, g_hi[3] = {0, 0, 0};
    for (int k = 0; k < s->gravity_count; k++)
        for (int c = 0; c < 3; c++) {
            if (s->gravity[k].g[c] < g_lo[c]) g_lo[c] = s->gravity[k].g[c];
            if (s->gravity[k].g[c] > g_hi[c]) g_hi[c] = s->gravity[k].g[c];
        }
    for (int c = 0; c < 3; c++) lo[c] = INFINITY, hi[c] = -INFINITY;
    for (int p = 0; p < s->particle_count; p++) {
        const dt_particle_def *q = &s->particles[p];
        if (q->radius > r_max) r_max = q->radius;
        for (int c = 0; c < 3; c++) {
            /* where free flight could take it: the box must hold every atom */
            double down = fmin(q->velocity[c], 0.0) * T + 0.5 * g_lo[c] * T * T;
            double up = fmax(q->velocity[c], 0.0) * T + 0.5 * g_hi[c] * T * T;
            lo[c] = fmin(lo[c], q->position[c] - q->radius + down);
            hi[c] = fmax(hi[c], q->position[c] + q->radius + up);
        }
    }
    /* a plane wall with every particle on its free side bounds the flight */
    for (int w = 0; w < s->wall_count; w++) {
        const dt_wall_def *wall = &s->walls[w];
        int c;
        if (wall->kind != DT_WALL_PLANE || !dt_deck_axis(wall->normal, &c)) continue;
        if (wall->normal[c] > 0) lo[c] = fmax(lo[c], wall->point[c] - 2.0 * r_max);
        else hi[c] = fmin(hi[c], wall->point[c] + 2.0 * r_max);
    }
    /* rectangles, with where their motion takes them */
    for (int w = 0; w < s->wall_count; w++) {
        const dt_wall_def *wall = &s->walls[w];
        if (wall->kind != DT_WALL_RECTANGLE) continue;
        double shift[3] = {0, 0, 0};
        for (int m = 0; m < wall->motion_count; m++)
            for (int c = 0; c < 3; c++)
                shift[c] += wall->motion[m].velocity[c] * (wall->motion[m].t_end - wall->motion[m].t_start);
        double v_axis[3] = {wall->normal[1] * wall->axis_u[2] - wall->normal[2] * wall->axis_u[1],
                            wall->normal[2] * wall->axis_u[0] - wall->normal[0] * wall->axis_u[2],
                            wall->normal[0] * wall->axis_u[1] - wall->normal[1] * wall->axis_u[0]};
        for (int c = 0; c < 3; c++) {
            double reach = fabs(wall->axis_u[c]) * wall->half_u + fabs(v_axis[c]) * wall->half_v;
            lo[c] = fmin(lo[c], wall->point[c] - reach + fmin(shift[c], 0.0));
            hi[c] = fmax(hi[c], wall->point[c] + reach + fmax(shift[c], 0.0));
        }
    }
    for (int c = 0; c < 3; c++) {
        lo[c] -= 2.0 * r_max + s->skin;
        hi[c] += 2.0 * r_max + s->skin;
    }
}

static int write_data(const dt_deck *d, dt_error *err)
{
    const dt_scene *s = d->scene;
    char path[1024];
    snprintf(path, sizeof path, "%s/data.txt", d->dir);
    dt_out_file out;
    if (dt_out_file_open(&out, path, "the deck's data", err)) return -1;
    FILE *f = out.f;
    double lo[3], hi[3];
    box_bounds(d, lo, hi);
    fprintf(f, "demtrace %s%s%s: initial positions and velocities (exact doubles)\n\n", s->name,
            s->case_name[0] ? ", case " : "", s->case_name);
    fprintf(f, "%d atoms\n%d atom types\n\n", s->particle_count, d->type_count);
    static const char *const axes[3] = {"x", "y", "z"};
    for (int c = 0; c < 3; c++) fprintf(f, "%.17g %.17g %slo %shi\n", lo[c], hi[c], axes[c], axes[c]);
    fputs("\nAtoms\n\n", f);
    for (int p = 0; p < s->particle_count; p++) {
        const dt_particle_def *q = &s->particles[p];
        fprintf(f, "%d %d %.17g %.17g %.17g %.17g %.17g\n", p + 1, d->type_of_material[q->material], 2.0 * q->radius,
                s->materials[q->material].density, q->position[0], q->position[1], q->position[2]);
    }
    fputs("\nVelocities\n\n", f);
    for (int p = 0; p < s->particle_count; p++) {
        const dt_particle_def *q = &s->particles[p];
        fprintf(f, "%d %.17g %.17g %.17g %.17g %.17g %.17g\n", p + 1, q->velocity[0], q->velocity[1],
                q->velocity[2], q->angular_velocity[0], q->angular_velocity[1], q->angular_velocity[2]);
    }
    return dt_out_file_commit(&out, err);
}

static void write_integration(const dt_deck *d, FILE *f)
{
    const dt_scene *s = d->scene;
    int fixed = 0;
    for (int p = 0; p < s->particle_count; p++) fixed += s->particles[p].fixed_rotation;
    if (fixed == 0) {
        fputs("fix integrate all nve/sphere\n", f);
        return;
    }
    /* rotation restricted: translation only, omega stays 0 */
    fputs("group norotate id", f);
    for (int p = 0; p < s->particle_count; p++)
        if (s->particles[p].fixed_rotation) fprintf(f, " %d", p + 1);
    fputs("\nfix integrate_fixed norotate nve\n", f);
    if (fixed < s->particle_count) {
        fputs("group rotate subtract all norotate\nfix integrate rotate nve/sphere\n", f);
    }
}

int dt_deck_write(const dt_scene *scene, dt_peer_code code, const char *dir, dt_error *err)
{
    const dt_deck_dialect *dialect = &dt_deck_dialects[code];
    dt_deck *d = calloc(1, sizeof *d);
    if (!d) return dt_fail(err, DT_ERR_INTERNAL, "out of memory");
    d->scene = scene;
    d->dir = dir;
    d->total_steps = llround(scene->duration / scene->time_step);
    long long settle = scene->drawdown.present ? llround(scene->drawdown.settle_time / scene->time_step)
                                               : d->total_steps;
    d->dump_every = scene->particle_count <= 16 ? scene->output.kpi_every : gcd(settle, d->total_steps);
    int rc = scene->particle_count == 0 ? dt_fail(err, DT_ERR_INPUT, "%s: no particles", scene->source_path) : 0;
    if (rc == 0) rc = check_scene(scene, err);
    if (rc == 0) rc = assign_types(d, err);
    if (rc == 0 && dialect->check) rc = dialect->check(d, err);
    /* only now, so that a refused scene leaves no folder behind */
    if (rc == 0) rc = dt_make_folder(dir, err);
    if (rc == 0) rc = write_data(d, err);
    build_timeline(d);
    char path[1024];
    snprintf(path, sizeof path, "%s/in.deck", dir);
    dt_out_file out = {.f = NULL};
    if (rc == 0) rc = dt_out_file_open(&out, path, "the deck", err);
    FILE *f = out.f;
    if (rc == 0) {
        fprintf(f, "# %s%s%s as a %s deck, written by `demtrace deck` (docs/peers.md).\n# Run: %s\n", scene->name,
                scene->case_name[0] ? ", case " : "", scene->case_name, dialect->name, dialect->program);
        dialect->header(d, f);
        fprintf(f, "read_data data.txt\nneighbor %.17g bin\nneigh_modify delay 0\ntimestep %.17g\n\n", scene->skin,
                scene->time_step);
        rc = dialect->interactions(d, f, err);
        if (rc == 0) rc = dialect->walls(d, f, err);
    }
    if (rc == 0) {
        write_integration(d, f);
        write_gravity(d, f);
        fprintf(f, "\ndump out all custom %lld out.dump id type radius x y z vx vy vz fx fy fz omegax omegay "
                "omegaz\n", d->dump_every);
        /* every value as an exact double: the dump is compared to 1e-12 */
        fprintf(f, "dump_modify out sort id %s \"%%d %%d", dialect->dump_format);
        for (int k = 0; k < 13; k++) fputs(" %.17g", f);
        fputs("\"\n", f);
        fprintf(f, "thermo %lld\n", d->total_steps / 10 > 0 ? d->total_steps / 10 : 1);
        long long first = 0;
        for (int k = 0; k < d->chunk_count; k++) {
            fprintf(f, "\n# steps %lld to %lld (t = %.9g s to %.9g s)\n", first + 1, d->chunk_end[k],
                    (double)first * scene->time_step, (double)d->chunk_end[k] * scene->time_step);
            if (dialect->chunk) dialect->chunk(d, f, k, first);
            fprintf(f, "run %lld\n", d->chunk_end[k] - first);
            first = d->chunk_end[k];
        }
    }
    if (rc == 0) rc = dt_out_file_commit(&out, err);
    dt_out_file_abandon(&out);
    free(d);
    return rc;
}
