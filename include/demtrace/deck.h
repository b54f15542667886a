/*
** demtrace deck: a scene as an input deck of a peer code, LIGGGHTS 3.8 or
** LAMMPS (pair_style granular), with a data file holding the scene's
** initial positions and velocities exactly, so that both codes start from
** identical initial conditions (docs/peers.md).
**
** A deck writes a dump ("out.dump": id type radius x y z vx vy vz fx fy fz
** omegax omegay omegaz) that `demtrace import` reads back. Scenes of at most
** 16 particles dump every output.kpi_every steps (the curves of scenes A, B
** and C); larger ones dump at the draw-down's settle step and its last step.
**
** What a peer cannot represent is refused with a message that says so: EEPA
** (no counterpart in either code), rigid walls, planes that are not
** axis-aligned, rectangles in LAMMPS, separate normal and tangential damping
** ratios, and in LAMMPS a damping the Tsuji model cannot reach or more than
** one material.
*/
#ifndef DEMTRACE_DECK_H
#define DEMTRACE_DECK_H

#include "demtrace/errors.h"
#include "demtrace/scene.h"

typedef enum dt_peer_code {
    DT_PEER_LIGGGHTS = 0,
    DT_PEER_LAMMPS = 1,
    DT_PEER_COUNT
} dt_peer_code;

/* "liggghts", "lammps"; name to enum (-1 when unknown). */
const char *dt_peer_name(dt_peer_code code);
int dt_peer_from_name(const char *name);

/* Write DIR/in.deck, DIR/data.txt (and for LIGGGHTS one DIR/WALL.stl per
** rectangle). DIR is created (its parent must exist) once the scene has
** passed every check, so a refused scene leaves no folder. The deck runs
** with the working directory DIR: `liggghts -in in.deck` or `lmp -in
** in.deck`. */
int dt_deck_write(const dt_scene *scene, dt_peer_code code, const char *dir, dt_error *err);

#endif
