/*
** States as XML VTK files, so that a run opens in ParaView (docs/figures.md,
** "VTK export"). XML VTK 1.0 written by hand (no VTK library), every array
** binary and zlib-compressed (compressor="vtkZLibDataCompressor").
**
**   particles  .vtu: one point (and one vertex cell) per sphere, in id order,
**              with point data id, radius, mass, velocity, speed,
**              angular_velocity, force (the last force evaluation's total),
**              material (index into the scene's materials) and
**              contact_count (live contacts, particle and wall)
**   walls      .vtp: one polygon per wall: a rectangle's four corners; an
**              infinite plane as a square clipped to the state's extent
**   contacts   .vtp: the contact network of the force evaluation that made
**              the state: one line per live contact (a pair between the
**              two centres, a wall contact from the centre to its contact
**              point), with cell data particle, partner, wall,
**              normal_force, elastic_normal_force, tangential_force,
**              force, normal and overlap
**   series     a folder of them per step plus particles.pvd, walls.pvd and
**              contacts.pvd, the collections ParaView opens as time series
*/
#ifndef DEMTRACE_VTK_H
#define DEMTRACE_VTK_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/trace.h"
#include "demtrace/world.h"

int dt_vtk_write_particles(const dt_world *world, const char *vtu_path, dt_error *err);
int dt_vtk_write_walls(const dt_world *world, const char *vtp_path, dt_error *err);

/* The contact network of `contacts`, the force evaluation that made the
** world's state (dt_trace_world_with_contacts), as poly data: the points
** are every particle's centre, in id order, then each wall contact's
** contact point; the lines join a pair's two centres, or a centre and its
** wall contact's point, in the order of `contacts`. */
int dt_vtk_write_contacts(const dt_world *world, const dt_contact_forces *contacts, const char *vtp_path,
                          dt_error *err);

typedef struct dt_vtk_series_options {
    uint64_t every;         /* steps between states; 0: the run's snapshot interval */
    bool no_contacts;       /* leave the contact network out: no state then needs
                            ** the step before it (a snapshot step is restored) */
} dt_vtk_series_options;

typedef struct dt_vtk_series_report {
    int steps;              /* states written */
    uint64_t first, last;   /* their first and last step */
    uint64_t every;         /* steps between them */
    uint64_t contacts;      /* contacts written, over every state */
} dt_vtk_series_report;

/* Steps 0, every, 2 every, ... and the run's last step into folder `dir`
** (created when missing): particles_STEP.vtu, walls_STEP.vtp,
** contacts_STEP.vtp, particles.pvd, walls.pvd, contacts.pvd. */
int dt_vtk_write_series(dt_trace *trace, int64_t run, const dt_vtk_series_options *options, const char *dir,
                        dt_vtk_series_report *out, dt_error *err);

#endif
