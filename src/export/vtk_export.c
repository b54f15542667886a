/*
** One state as XML VTK (include/demtrace/vtk.h): the spheres as an
** unstructured grid of vertices, the walls as polygons, the contact
** network as lines.
**
** Every array is binary, zlib-compressed (export/vtk_binary.h): the exact
** doubles of the state, as the CSV export's %.17g gives them, in about a
** quarter of the ASCII file's bytes (docs/figures.md). The time fields stay
** ASCII: two numbers a person may want to read in the file.
*/
#include "demtrace/vtk.h"

#include "common/out_file.h"
#include "export/vtk_binary.h"
#include "state/state.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A Float64 array of `components` per tuple, component c of tuple k being
** columns[c][k]. */
static int doubles(dt_out_file *v, const char *name, int count, int components, const double *const *columns,
                   dt_error *err)
{
    size_t values = (size_t)count * (size_t)components;
    double *tuples = malloc(sizeof(double) * (values ? values : 1));
    if (!tuples) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for the VTK array %s", v->path, name);
    for (int k = 0; k < count; k++)
        for (int c = 0; c < components; c++) tuples[(size_t)k * (size_t)components + (size_t)c] = columns[c][k];
    int rc = dt_vtk_binary_array(v->f, v->path, "Float64", name, components, tuples, sizeof(double) * values, err);
    free(tuples);
    return rc;
}

/* An integer array of VTK type `type` ("UInt8", "Int32", "Int64"): value(k)
** for k < count. */
static int integers(dt_out_file *v, const char *type, const char *name, int count,
                    long long (*value)(int k, const void *ctx), const void *ctx, dt_error *err)
{
    size_t width = strcmp(type, "UInt8") == 0 ? 1 : strcmp(type, "Int32") == 0 ? 4 : 8;
    unsigned char *bytes = malloc(width * (count > 0 ? (size_t)count : 1));
    if (!bytes) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for the VTK array %s", v->path, name);
    for (int k = 0; k < count; k++) {
        long long x = value(k, ctx);
        uint8_t u8 = (uint8_t)x;
        int32_t i32 = (int32_t)x;
        int64_t i64 = x;
        memcpy(bytes + width * (size_t)k, width == 1 ? (void *)&u8 : width == 4 ? (void *)&i32 : (void *)&i64, width);
    }
    int rc = dt_vtk_binary_array(v->f, v->path, type, name, 1, bytes, width * (size_t)count, err);
    free(bytes);
    return rc;
}

static long long index_of(int k, const void *ctx) { (void)ctx; return k; }
static long long index_plus_one(int k, const void *ctx) { (void)ctx; return k + 1; }
static long long quad_end(int k, const void *ctx) { (void)ctx; return 4 * (long long)k + 4; }
static long long vertex_type(int k, const void *ctx) { (void)k; (void)ctx; return 1; /* VTK_VERTEX */ }
static long long int_at(int k, const void *ctx) { return ((const int *)ctx)[k]; }
static long long int32_at(int k, const void *ctx) { return ((const int32_t *)ctx)[k]; }

static void time_fields(FILE *f, const dt_world *world)
{
    /* TimeValue is the name ParaView reads a file's time from */
    fprintf(f, "    <FieldData>\n"
               "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">"
               "%.17g</DataArray>\n"
               "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">"
               "%llu</DataArray>\n"
               "    </FieldData>\n", dt_world_time(world), (unsigned long long)dt_world_step_index(world));
}

/* Creates `path` and writes the VTK file's opening up to its <Piece>: the
** dataset element of `type` ("UnstructuredGrid", "PolyData") and the state's
** time. */
static int begin_file(dt_out_file *v, const char *path, const char *type, const dt_world *world, dt_error *err)
{
    if (dt_out_file_open(v, path, "the VTK file", err)) return -1;
    fprintf(v->f, "<?xml version=\"1.0\"?>\n"
                  "<VTKFile type=\"%s\" " DT_VTK_FILE_ATTRIBUTES ">\n"
                  "  <%s>\n", type, type);
    time_fields(v->f, world);
    return 0;
}

/* Commits the file when every array was written (rc 0), else removes it. */
static int end_file(dt_out_file *v, int rc, dt_error *err)
{
    if (rc == 0) return dt_out_file_commit(v, err);
    dt_out_file_abandon(v);
    return -1;
}

static int particle_arrays(dt_out_file *v, const dt_particles_view *p, const int *contacts, const double *speed,
                           dt_error *err)
{
    const int n = p->count;
    FILE *f = v->f;
    fprintf(f, "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n"
               "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n", n, n);
    int rc = integers(v, "Int32", "id", n, index_of, NULL, err);
    if (rc == 0) rc = doubles(v, "radius", n, 1, (const double *const[]){p->radius}, err);
    if (rc == 0) rc = doubles(v, "mass", n, 1, (const double *const[]){p->mass}, err);
    if (rc == 0) rc = doubles(v, "velocity", n, 3, (const double *const[]){p->vx, p->vy, p->vz}, err);
    if (rc == 0) rc = doubles(v, "speed", n, 1, (const double *const[]){speed}, err);
    if (rc == 0) rc = doubles(v, "angular_velocity", n, 3, (const double *const[]){p->wx, p->wy, p->wz}, err);
    if (rc == 0) rc = doubles(v, "force", n, 3, (const double *const[]){p->fx, p->fy, p->fz}, err);
    if (rc == 0) rc = integers(v, "Int32", "material", n, int32_at, p->material, err);
    if (rc == 0) rc = integers(v, "Int32", "contact_count", n, int_at, contacts, err);
    if (rc) return rc;
    fputs("      </PointData>\n      <Points>\n", f);
    rc = doubles(v, "position", n, 3, (const double *const[]){p->px, p->py, p->pz}, err);
    if (rc) return rc;
    fputs("      </Points>\n      <Cells>\n", f);
    rc = integers(v, "Int64", "connectivity", n, index_of, NULL, err);
    if (rc == 0) rc = integers(v, "Int64", "offsets", n, index_plus_one, NULL, err);
    if (rc == 0) rc = integers(v, "UInt8", "types", n, vertex_type, NULL, err);
    if (rc == 0) fputs("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f);
    return rc;
}

int dt_vtk_write_particles(const dt_world *world, const char *vtu_path, dt_error *err)
{
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    const int n = p->count;
    /* contact counts, then the speeds */
    void *buffer = malloc((sizeof(int) + sizeof(double)) * (size_t)(n ? n : 1));
    if (!buffer) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for %d particles", vtu_path, n);
    double *speed = buffer;
    int *contacts = (int *)(speed + (n ? n : 1));
    dt_world_contact_counts(world, contacts);
    for (int k = 0; k < n; k++) speed[k] = sqrt(p->vx[k] * p->vx[k] + p->vy[k] * p->vy[k] + p->vz[k] * p->vz[k]);
    dt_out_file v;
    int rc = begin_file(&v, vtu_path, "UnstructuredGrid", world, err);
    if (rc == 0) rc = end_file(&v, particle_arrays(&v, p, contacts, speed, err), err);
    free(buffer);
    return rc;
}

/* ---- walls ---------------------------------------------------------------- */

/* The box the state occupies: spheres with their radii and rectangles' centres
** with their extents; a state with neither is the unit cube at the origin. */
static void state_extent(const dt_world *world, double lo[3], double hi[3])
{
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    const double *pos[3] = {p->px, p->py, p->pz};
    bool any = false;
    for (int c = 0; c < 3; c++) lo[c] = INFINITY, hi[c] = -INFINITY;
    for (int k = 0; k < p->count; k++, any = true)
        for (int c = 0; c < 3; c++) {
            lo[c] = fmin(lo[c], pos[c][k] - p->radius[k]);
            hi[c] = fmax(hi[c], pos[c][k] + p->radius[k]);
        }
    for (int w = 0; w < dt_world_wall_count(world); w++) {
        const dt_wall_view view_w = dt_world_wall(world, w), *wall = &view_w;
        if (wall->kind != DT_WALL_RECTANGLE) continue;
        any = true;
        for (int c = 0; c < 3; c++) {
            double reach = fabs(wall->axis_u[c]) * wall->half_u + fabs(wall->axis_v[c]) * wall->half_v;
            lo[c] = fmin(lo[c], wall->point[c] - reach);
            hi[c] = fmax(hi[c], wall->point[c] + reach);
        }
    }
    if (!any)
        for (int c = 0; c < 3; c++) lo[c] = -0.5, hi[c] = 0.5;
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* A wall's polygon at the world's time: centre, two unit axes in its plane and
** the half extents along them. A plane becomes the square centred on the
** extent's centre projected onto it, with half side the extent's half
** diagonal: every point of the extent that lies on the plane is within that
** distance of the projected centre, so the square covers the plane's whole
** section through the extent (a box's side wall overhangs its face a little). */
static void wall_polygon(const dt_world *world, int w, const dt_wall_view *wall, double centre[3],
                         double velocity[3], double u[3], double v[3], double *half_u, double *half_v)
{
    dt_wall_kinematics(&dt_world_scene(world)->walls[w], dt_world_time(world), centre, velocity);
    if (wall->kind == DT_WALL_RECTANGLE) {
        memcpy(u, wall->axis_u, sizeof(double) * 3);
        memcpy(v, wall->axis_v, sizeof(double) * 3);
        *half_u = wall->half_u, *half_v = wall->half_v;
        return;
    }
    double lo[3], hi[3], mid[3], diagonal2 = 0;
    state_extent(world, lo, hi);
    for (int c = 0; c < 3; c++) mid[c] = 0.5 * (lo[c] + hi[c]), diagonal2 += (hi[c] - lo[c]) * (hi[c] - lo[c]);
    const double *n = wall->normal;
    double along = 0;
    for (int c = 0; c < 3; c++) along += (mid[c] - centre[c]) * n[c];
    for (int c = 0; c < 3; c++) centre[c] = mid[c] - along * n[c];
    /* u: the coordinate axis least aligned with n, made perpendicular */
    int least = 0;
    for (int c = 1; c < 3; c++)
        if (fabs(n[c]) < fabs(n[least])) least = c;
    double e[3] = {0, 0, 0};
    e[least] = 1;
    cross(n, e, u);
    double norm = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int c = 0; c < 3; c++) u[c] /= norm;
    cross(n, u, v);
    *half_u = *half_v = 0.5 * sqrt(diagonal2);
}

int dt_vtk_write_walls(const dt_world *world, const char *vtp_path, dt_error *err)
{
    const int m = dt_world_wall_count(world);
    const size_t size = (size_t)(m ? m : 1);
    /* corners: 3 coordinates x 4 m points; velocity: 3 x m; then m flags */
    double *buffer = malloc(sizeof(double) * 15 * size + sizeof(int) * size);
    if (!buffer) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for %d walls", vtp_path, m);
    double *corners[3] = {buffer, buffer + 4 * size, buffer + 8 * size};
    double *velocity[3] = {buffer + 12 * size, buffer + 13 * size, buffer + 14 * size};
    int *infinite = (int *)(buffer + 15 * size);
    for (int w = 0; w < m; w++) {
        const dt_wall_view view = dt_world_wall(world, w), *wall = &view;
        double centre[3], vel[3], u[3], v[3], hu, hv;
        wall_polygon(world, w, wall, centre, vel, u, v, &hu, &hv);
        /* counter-clockwise seen from the normal's side */
        const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; k++)
            for (int c = 0; c < 3; c++) corners[c][4 * w + k] = centre[c] + su[k] * hu * u[c] + sv[k] * hv * v[c];
        for (int c = 0; c < 3; c++) velocity[c][w] = vel[c];
        infinite[w] = wall->kind == DT_WALL_PLANE;
    }
    dt_out_file out;
    if (begin_file(&out, vtp_path, "PolyData", world, err)) {
        free(buffer);
        return -1;
    }
    fprintf(out.f, "    <Piece NumberOfPoints=\"%d\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                   "NumberOfPolys=\"%d\">\n      <CellData>\n", 4 * m, m);
    int rc = integers(&out, "Int32", "wall", m, index_of, NULL, err);
    if (rc == 0) rc = integers(&out, "Int32", "infinite_plane", m, int_at, infinite, err);
    if (rc == 0) rc = doubles(&out, "velocity", m, 3, (const double *const *)velocity, err);
    if (rc == 0) {
        fputs("      </CellData>\n      <Points>\n", out.f);
        rc = doubles(&out, "position", 4 * m, 3, (const double *const *)corners, err);
    }
    if (rc == 0) {
        fputs("      </Points>\n      <Polys>\n", out.f);
        rc = integers(&out, "Int64", "connectivity", 4 * m, index_of, NULL, err);
    }
    if (rc == 0) rc = integers(&out, "Int64", "offsets", m, quad_end, NULL, err);
    if (rc == 0) fputs("      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n", out.f);
    free(buffer);
    return end_file(&out, rc, err);
}

/* ---- the contact network -------------------------------------------------- */

/* The line cells' point indices: a pair (i, j) joins the centres i and j; a
** wall contact joins centre i to its contact point, the points after the n
** centres in wall-contact order. */
typedef struct line_ends {
    const dt_contact_forces *contacts;
    int particles;
} line_ends;

static long long line_end(int k, const void *ctx)
{
    const line_ends *ends = ctx;
    int c = k / 2;
    const dt_contact_force *f = &ends->contacts->contact[c];
    if (k % 2 == 0) return f->i;
    return f->wall ? ends->particles + (c - ends->contacts->pair_count) : f->j;
}

static long long line_offset(int k, const void *ctx) { (void)ctx; return 2 * (long long)k + 2; }
static long long contact_particle(int k, const void *ctx) { return ((const dt_contact_forces *)ctx)->contact[k].i; }
static long long contact_partner(int k, const void *ctx)
{
    const dt_contact_force *f = &((const dt_contact_forces *)ctx)->contact[k];
    return f->wall ? -1 : f->j;
}
static long long contact_wall(int k, const void *ctx)
{
    const dt_contact_force *f = &((const dt_contact_forces *)ctx)->contact[k];
    return f->wall ? f->j : -1;
}

int dt_vtk_write_contacts(const dt_world *world, const dt_contact_forces *contacts, const char *vtp_path,
                          dt_error *err)
{
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    const int n = p->count, m = contacts->count, walls = m - contacts->pair_count;
    const size_t points = (size_t)(n + walls), cells = (size_t)(m ? m : 1);
    /* the points (3 columns), then per contact: force (3), normal (3),
    ** normal force, elastic normal force, tangential force, overlap */
    double *buffer = malloc(sizeof(double) * (3 * (points ? points : 1) + 10 * cells));
    if (!buffer) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for %d contacts", vtp_path, m);
    double *xyz[3] = {buffer, buffer + points, buffer + 2 * points};
    double *column = buffer + 3 * points;
    double *force[3] = {column, column + cells, column + 2 * cells};
    double *normal[3] = {column + 3 * cells, column + 4 * cells, column + 5 * cells};
    double *fn = column + 6 * cells, *fn_elastic = column + 7 * cells, *ft = column + 8 * cells;
    double *overlap = column + 9 * cells;
    const double *centre[3] = {p->px, p->py, p->pz};
    for (int c = 0; c < 3; c++) memcpy(xyz[c], centre[c], sizeof(double) * (size_t)n);
    for (int k = 0; k < m; k++) {
        const dt_contact_force *f = &contacts->contact[k];
        double t2 = 0.0;
        for (int c = 0; c < 3; c++) {
            force[c][k] = f->force[c];
            normal[c][k] = f->normal[c];
            /* the tangential part: the force less its normal part -fn n */
            double t = f->force[c] + f->fn_total * f->normal[c];
            t2 += t * t;
        }
        fn[k] = f->fn_total, fn_elastic[k] = f->fn_elastic, ft[k] = sqrt(t2), overlap[k] = f->overlap;
        if (f->wall) {
            /* the contact point: the wall's nearest point, radius - overlap along the normal */
            double reach = p->radius[f->i] - f->overlap;
            for (int c = 0; c < 3; c++)
                xyz[c][n + k - contacts->pair_count] = centre[c][f->i] + reach * f->normal[c];
        }
    }
    dt_out_file out;
    if (begin_file(&out, vtp_path, "PolyData", world, err)) {
        free(buffer);
        return -1;
    }
    const line_ends ends = {contacts, n};
    fprintf(out.f, "    <Piece NumberOfPoints=\"%zu\" NumberOfVerts=\"0\" NumberOfLines=\"%d\" NumberOfStrips=\"0\" "
                   "NumberOfPolys=\"0\">\n      <CellData Scalars=\"normal_force\" Vectors=\"force\">\n", points, m);
    int rc = integers(&out, "Int32", "particle", m, contact_particle, contacts, err);
    if (rc == 0) rc = integers(&out, "Int32", "partner", m, contact_partner, contacts, err);
    if (rc == 0) rc = integers(&out, "Int32", "wall", m, contact_wall, contacts, err);
    if (rc == 0) rc = doubles(&out, "normal_force", m, 1, (const double *const[]){fn}, err);
    if (rc == 0) rc = doubles(&out, "elastic_normal_force", m, 1, (const double *const[]){fn_elastic}, err);
    if (rc == 0) rc = doubles(&out, "tangential_force", m, 1, (const double *const[]){ft}, err);
    if (rc == 0) rc = doubles(&out, "force", m, 3, (const double *const *)force, err);
    if (rc == 0) rc = doubles(&out, "normal", m, 3, (const double *const *)normal, err);
    if (rc == 0) rc = doubles(&out, "overlap", m, 1, (const double *const[]){overlap}, err);
    if (rc == 0) {
        fputs("      </CellData>\n      <Points>\n", out.f);
        rc = doubles(&out, "position", (int)points, 3, (const double *const *)xyz, err);
    }
    if (rc == 0) {
        fputs("      </Points>\n      <Lines>\n", out.f);
        rc = integers(&out, "Int64", "connectivity", 2 * m, line_end, &ends, err);
    }
    if (rc == 0) rc = integers(&out, "Int64", "offsets", m, line_offset, NULL, err);
    if (rc == 0) fputs("      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n", out.f);
    free(buffer);
    return end_file(&out, rc, err);
}
