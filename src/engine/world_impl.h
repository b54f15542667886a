/*
** The world's layout, shared by the engine's stages and by the layers that
** must see contacts and history: the trace (which serialises and hashes
** it), re-execution and comparison (compare/), the run loop's probes and
** validity stops. Outputs, measurements and exports read the state through
** the public view instead (include/demtrace/world.h, "reading the state").
**
** The step pipeline is described once, where it runs: engine/step.c.
*/
#ifndef DT_ENGINE_WORLD_IMPL_H
#define DT_ENGINE_WORLD_IMPL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "demtrace/world.h"
#include "common/bytes.h"
#include "engine/contacts.h"
#include "state/state.h"
#include "models/convention_rules.h"
#include "models/pair_params.h"

struct dt_pool;
struct dt_integrator;

/* Counters written into the trace's statistics (sums over workers are
** integers, so their order does not matter). */
typedef struct dt_world_stats {
    uint64_t neighbour_builds;
    uint64_t normal_clamps;      /* total normal force clamped at 0 */
    uint64_t coulomb_slides;     /* contact evaluations on the Coulomb limit */
} dt_world_stats;

/* A state hash the world did not compute: the hash of a step whose state
** stayed on an MPI run's ranks, as they computed it (the trace's
** dt_state_hash, trace/canonical.h, which checks that the layouts agree). */
typedef struct dt_remote_hash {
    uint64_t step, state;
    uint64_t group[5];           /* the trace's hash groups, in its order */
} dt_remote_hash;

/* What one worker found in a phase; padded to its own cache line. */
typedef struct dt_worker_scratch {
    uint64_t slides, clamps;
    double max_displacement2;  /* since the last neighbour build, m^2 */
    int first_nonfinite;       /* lowest particle id with a non-finite state, or -1 */
    char pad[36];
} dt_worker_scratch;

/* One worker's canonical records of the live contacts it evaluated
** (engine/contact_record.h), in list order: particle pairs, wall contacts. */
typedef struct dt_contact_records {
    dt_bytes pairs, walls;   /* size: the bytes the last evaluation wrote */
    bool failed;             /* out of memory: the records are incomplete */
} dt_contact_records;

#define DT_NO_RECORDS UINT64_MAX

/* One worker's share of the deterministic force phases (forces.c): its
** rows, the rows whose outgoing pairs (j in a later worker's rows) it
** evaluates in phase A and its list of those that touch, in list order,
** with their results, its scratch, and what balances the shares. */
typedef struct dt_force_work {
    int first_row, end_row;    /* rows [first_row, end_row) */
    int outgoing_first, outgoing_end;  /* phase A's rows */
    int outgoing_split;        /* its phase A rows start this many rows below the last worker's (forces.c) */
    double share_end;          /* fraction of the listed pairs before end_row's target */
    double seconds;            /* wall time of its last owned-rows phase */
    double ideal_end;          /* scratch of the rebalancing */
    dt_bytes outgoing;         /* int32_t indices of the touching outgoing pairs it evaluated */
    int outgoing_count;
    dt_bytes outgoing_results; /* their results, by position in `outgoing` (forces.c) */
    dt_bytes live;             /* int32_t: a block's touching inner pairs (forces.c) */
    dt_bytes results;          /* their results, by position in `live` (forces.c) */
    bool failed;               /* out of memory */
    struct dt_contact_batch *batches;  /* [2]: particle pairs, wall contacts (forces.c) */
} dt_force_work;

/* Cells of side >= the largest diameter + skin, over the particles'
** bounding box at build time; particles in a cell are in id order. */
typedef struct dt_neighbour_grid {
    double origin[3];
    double cell_size;
    int dims[3];
    int cell_count, cell_capacity;
    int32_t *cell_start;     /* [cell_count + 1] */
    int32_t *cell_cursor;    /* [cell_count] scratch of the counting sort */
    int32_t *cell_particle;  /* particles sorted by cell (stable: by id) */
    int32_t *particle_cell;  /* [particle_count] */
} dt_neighbour_grid;

struct dt_world {
    /* The scene the world was built from, for the run loop and its outputs
    ** (dt_world_scene); the step reads only what the world copied of it:
    ** the convention's rules, the gravity schedule, the walls' motion. */
    const dt_scene *scene;
    dt_convention_rules rules;   /* the convention's row, with the scene's convention_rules */
    int gravity_count;
    dt_gravity_segment gravity_schedule[DT_MAX_GRAVITY_SEGMENTS];
    dt_run_options options;
    double dt;               /* s */
    uint64_t step;           /* steps taken; time = step * dt */
    const struct dt_integrator *integrator;

    dt_particles particles;
    int wall_count;
    dt_wall *walls;
    double gravity[3];       /* at the current force evaluation */

    int material_count;
    dt_pair_params *params;  /* [material_count^2], symmetric */
    bool has_rolling, has_eepa;

    dt_contact_list pp;      /* particle-particle */
    dt_contact_list pw;      /* particle-wall */
    dt_contact_list pp_old;  /* the previous lists during a rebuild */
    dt_contact_list pw_old;
    dt_neighbour_grid grid;
    struct dt_neighbour_work *neighbour_work; /* per-worker build buffers */
    double skin;             /* m */
    bool needs_rebuild;

    struct dt_pool *pool;
    dt_worker_scratch *worker;  /* [pool size] */
    dt_force_work *force_work;  /* [pool size] */

    /* The force kernels keep the live contacts' canonical records on the
    ** steps the trace will hash (dt_world_keep_contact_records), so that
    ** hashing the contacts reads compact buffers written while the data was
    ** in cache, instead of walking the lists again. */
    uint64_t record_stride;          /* steps that are multiples of it; 0: never */
    uint64_t recorded_step;          /* the step the records describe, or DT_NO_RECORDS */
    dt_contact_records *records;     /* [pool size] */
    dt_world_stats stats;

    /* A stage between the integrator's first stage and the force
    ** evaluation, installed by an MPI run (src/parallel/) to refresh the
    ** ghosts and move particles between ranks; NULL in a serial world.
    ** eval_step: the step whose time the forces are evaluated at. */
    int (*exchange)(void *context, dt_world *world, uint64_t eval_step, dt_error *err);
    void *exchange_context;
    /* [particle count]: the particles whose contacts as particle i count
    ** in the statistics; NULL: all. An MPI run's rank sets its owned
    ** particles, so that a contact that two ranks evaluate (across a slab
    ** boundary, or between two ghosts) counts once, on the owner of i. */
    const uint8_t *counted;

    /* An MPI run's rank 0 (src/parallel/session.c) gathers the ranks'
    ** particles and contacts into this world only after the steps whose
    ** outputs read them (the step needs of demtrace/run.h). After the
    ** others state_elsewhere is set: the step, time, walls, gravity and
    ** statistics are current, the particles and contacts those of an
    ** earlier step, and remote_hash is the state hash the ranks computed,
    ** when has_remote_hash and its step is the world's. Readers of the
    ** state refuse such a world (dt_world_require_state); a restore or a
    ** gather clears it. Always false in a serial run. */
    bool state_elsewhere;
    bool has_remote_hash;
    dt_remote_hash remote_hash;
};

/* 0 when the world holds its step's state; otherwise -1 with err
** (DT_ERR_INTERNAL) saying that `reader` read the state of a step whose
** needs the run loop did not declare. */
int dt_world_require_state(const dt_world *world, const char *reader, dt_error *err);

/* Stage entry points (each in its own file). */
/* The lists for the current positions (neighbour.c). -1 with err when out
** of memory (DT_ERR_INTERNAL) or when a position cannot be placed in the
** grid (DT_ERR_NUMERIC: not finite, or particles farther apart than a
** double holds). */
int dt_neighbour_rebuild(dt_world *world, dt_error *err);
void dt_neighbour_free(dt_world *world);
/* Every contact evaluated and every particle's total force and torque
** (forces.c). keep_records: also write the live contacts' canonical
** records. Returns 1 when complete records were written, 0 when none, -1
** when out of memory (the contacts are then part-updated: the run must
** stop, as it does on any step error). */
int dt_forces_evaluate(dt_world *world, bool keep_records);
/* Every contact that the next dt_forces_evaluate will find live, with the
** force it will give it, into *out, the world unchanged
** (contact_forces.c). fresh: as new contacts, with empty history (the
** evaluation at t = 0 of a world just built). -1 with err when out of
** memory. */
int dt_contact_forces_collect(const dt_world *world, bool fresh, dt_contact_forces *out, dt_error *err);
/* Forces restart at m g, torques at 0, for particles [begin, end). */
void dt_gravity_only_range(dt_world *world, int begin, int end);
void dt_walls_update(dt_world *world, double t);
/* Whether the lists must be rebuilt before the next evaluation: a particle
** or a wall moved far enough since the last build (step.c). */
bool dt_world_lists_outdated(const dt_world *world);
/* Gravity at time t (s) from the world's copy of the scene's schedule. */
void dt_gravity_at(const dt_world *world, double t, double g[3]);

#endif
