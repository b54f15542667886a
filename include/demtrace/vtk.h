/*
** States as XML VTK files, so that a run opens in ParaView (docs/figures.md,
** "VTK export"). XML VTK 1.0 written by hand (no VTK library), every array
** binary and zlib-compressed (compressor="vtkZLibDataCompressor").
**
**   particles  .vtu: one point (and one vertex cell) per sphere, in id order,
**              with point data id, radius, velocity, speed,
**              angular_velocity, force (the last force evaluation's total),
**              material (index into the scene's materials) and
**              contact_count (live contacts, particle and wall)
**   walls      .vtp: one polygon per wall: a rectangle's four corners; an
**              infinite plane as a square clipped to the state's extent
**   series     a folder of both per step plus particles.pvd and walls.pvd,
**              the two collections ParaView opens as time series
*/
#ifndef DEMTRACE_VTK_H
#define DEMTRACE_VTK_H

#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"

int dt_vtk_write_particles(const dt_world *world, const char *vtu_path, dt_error *err);
int dt_vtk_write_walls(const dt_world *world, const char *vtp_path, dt_error *err);

typedef struct dt_vtk_series_report {
    int steps;              /* states written */
    uint64_t first, last;   /* their first and last step */
    uint64_t every;         /* steps between them */
} dt_vtk_series_report;

/* Steps 0, every, 2 every, ... and the run's last step into folder `dir`
** (created when missing): particles_STEP.vtu, walls_STEP.vtp, particles.pvd,
** walls.pvd.
** every = 0: the run's snapshot interval. */
int dt_vtk_write_series(dt_trace *trace, int64_t run, uint64_t every, const char *dir,
                        dt_vtk_series_report *out, dt_error *err);

#endif
