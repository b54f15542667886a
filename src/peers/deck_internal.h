/*
** Internals of the deck writer (include/demtrace/deck.h): what the two
** peers share (types, timeline, data file) is in deck.c; what differs is a
** dialect, one table entry per code in deck_codes.c.
*/
#ifndef DT_PEERS_DECK_INTERNAL_H
#define DT_PEERS_DECK_INTERNAL_H

#include <stdio.h>

#include "demtrace/deck.h"

#define DT_DECK_MAX_CHUNKS (2 + DT_MAX_GRAVITY_SEGMENTS + 16 * DT_MAX_MOTION_SEGMENTS)

/* The scene as the deck writer sees it: atom types are the materials that
** particles or walls use, numbered from 1 in the scene's order. */
typedef struct dt_deck {
    const dt_scene *scene;
    const char *dir;
    int type_of_material[64];    /* 0: unused */
    int type_count;
    int material_of_type[65];
    const dt_interaction *pair[65][65];  /* by types; NULL: the pair never touches */
    bool rolling;                /* any interaction has rolling resistance */
    bool clamp;                  /* any interaction clamps the total normal force */
    long long total_steps;
    long long dump_every;
    int chunk_count;
    long long chunk_end[DT_DECK_MAX_CHUNKS];  /* step at which each run chunk ends */
} dt_deck;

typedef struct dt_deck_dialect {
    const char *name;            /* "liggghts" */
    const char *program;         /* how to run it: "liggghts -in in.deck" */
    /* Refuse what the code cannot represent beyond the shared checks (NULL:
    ** nothing more). */
    int (*check)(const dt_deck *deck, dt_error *err);
    void (*header)(const dt_deck *deck, FILE *f);
    /* dump_modify's keyword for a whole-line format: "format" (LIGGGHTS 3.8,
    ** the LAMMPS of 2012) or "format line" (LAMMPS since 2016). */
    const char *dump_format;
    int (*interactions)(const dt_deck *deck, FILE *f, dt_error *err);
    int (*walls)(const dt_deck *deck, FILE *f, dt_error *err);
    /* Before the run chunk that starts at `first_step`: the wall motions
    ** that hold in it (NULL: the code has no moving walls). */
    void (*chunk)(const dt_deck *deck, FILE *f, int chunk, long long first_step);
} dt_deck_dialect;

extern const dt_deck_dialect dt_deck_dialects[DT_PEER_COUNT];

/* Velocity of the wall during the chunk that starts at `first_step`. */
void dt_deck_wall_velocity(const dt_deck *deck, const dt_wall_def *wall, long long first_step, double v[3]);
/* The atom type of a wall: its material's, or the particles' when it has none. */
int dt_deck_wall_type(const dt_deck *deck, const dt_wall_def *wall);
/* The first step of the chunk before `chunk` (0 for the first). */
long long dt_deck_previous_first(const dt_deck *deck, int chunk);

/* "x", "y" or "z" for an axis-aligned unit normal, else NULL. */
const char *dt_deck_axis(const double normal[3], int *axis);

#endif
