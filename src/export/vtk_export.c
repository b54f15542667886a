/*
** One state as XML VTK (include/demtrace/vtk.h): the spheres as an
** unstructured grid of vertices, the walls as polygons.
**
** ASCII with %.17g, like the CSV export, so a value read back from the file
** has the state's bits and the two exports can be compared exactly.
*/
#include "demtrace/vtk.h"

#include "common/out_file.h"
#include "state/state.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A Float64 array of `components` per tuple, component c of tuple k being
** columns[c][k]. */
static void doubles(FILE *f, const char *name, int count, int components, const double *const *columns)
{
    fprintf(f, "        <DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"%d\" format=\"ascii\">\n",
            name, components);
    for (int k = 0; k < count; k++) {
        fputs("         ", f);
        for (int c = 0; c < components; c++) fprintf(f, " %.17g", columns[c][k]);
        fputc('\n', f);
    }
    fputs("        </DataArray>\n", f);
}

/* An integer array: value(k) for k < count, 16 to a line. */
static void integers(FILE *f, const char *type, const char *name, int count, long long (*value)(int k, const void *ctx),
                     const void *ctx)
{
    fprintf(f, "        <DataArray type=\"%s\" Name=\"%s\" format=\"ascii\">\n", type, name);
    for (int k = 0; k < count; k++) fprintf(f, "%s%lld", k % 16 == 0 ? (k ? "\n          " : "          ") : " ",
                                            value(k, ctx));
    fputs(count ? "\n        </DataArray>\n" : "        </DataArray>\n", f);
}

static long long index_of(int k, const void *ctx) { (void)ctx; return k; }
static long long index_plus_one(int k, const void *ctx) { (void)ctx; return k + 1; }
static long long quad_end(int k, const void *ctx) { (void)ctx; return 4 * (long long)k + 4; }
static long long vertex_type(int k, const void *ctx) { (void)k; (void)ctx; return 1; /* VTK_VERTEX */ }
static long long int_at(int k, const void *ctx) { return ((const int *)ctx)[k]; }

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
                  "<VTKFile type=\"%s\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                  "  <%s>\n", type, type);
    time_fields(v->f, world);
    return 0;
}

int dt_vtk_write_particles(const dt_world *world, const char *vtu_path, dt_error *err)
{
    const dt_particles_view view = dt_world_particles(world), *p = &view;
    const int n = p->count;
    int *contacts = malloc(sizeof(int) * (size_t)(n ? n : 1));
    if (!contacts) return dt_fail(err, DT_ERR_INTERNAL, "%s: out of memory for %d particles", vtu_path, n);
    dt_world_contact_counts(world, contacts);
    dt_out_file v;
    if (begin_file(&v, vtu_path, "UnstructuredGrid", world, err)) {
        free(contacts);
        return -1;
    }
    FILE *f = v.f;
    fprintf(f, "    <Piece NumberOfPoints=\"%d\" NumberOfCells=\"%d\">\n"
               "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n", n, n);
    integers(f, "Int32", "id", n, index_of, NULL);
    doubles(f, "radius", n, 1, (const double *const[]){p->radius});
    doubles(f, "velocity", n, 3, (const double *const[]){p->vx, p->vy, p->vz});
    doubles(f, "angular_velocity", n, 3, (const double *const[]){p->wx, p->wy, p->wz});
    integers(f, "Int32", "contact_count", n, int_at, contacts);
    fputs("      </PointData>\n      <Points>\n", f);
    doubles(f, "position", n, 3, (const double *const[]){p->px, p->py, p->pz});
    fputs("      </Points>\n      <Cells>\n", f);
    integers(f, "Int64", "connectivity", n, index_of, NULL);
    integers(f, "Int64", "offsets", n, index_plus_one, NULL);
    integers(f, "UInt8", "types", n, vertex_type, NULL);
    fputs("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f);
    free(contacts);
    return dt_out_file_commit(&v, err);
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
    FILE *f = out.f;
    fprintf(f, "    <Piece NumberOfPoints=\"%d\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
               "NumberOfPolys=\"%d\">\n      <CellData>\n", 4 * m, m);
    integers(f, "Int32", "wall", m, index_of, NULL);
    integers(f, "Int32", "infinite_plane", m, int_at, infinite);
    doubles(f, "velocity", m, 3, (const double *const *)velocity);
    fputs("      </CellData>\n      <Points>\n", f);
    doubles(f, "position", 4 * m, 3, (const double *const *)corners);
    fputs("      </Points>\n      <Polys>\n", f);
    integers(f, "Int64", "connectivity", 4 * m, index_of, NULL);
    integers(f, "Int64", "offsets", m, quad_end, NULL);
    fputs("      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n", f);
    free(buffer);
    return dt_out_file_commit(&out, err);
}
