/*
** MPI runs: one scene stepped by N ranks, each owning the particles of a
** slab of the bed along x, with the bits of the serial engine at every
** step (docs/scaling.md says how, and what it costs).
**
** What this folder owns: starting MPI when the process was launched by
** mpirun, the ranks' protocol (rank 0 runs the ordinary run loop and its
** outputs, the others follow its commands), the domain decomposition
** (domain.c: slab cuts from particle counts per column, migration, ghost
** layers and their contact history), the state hash computed where the
** state is (block_hash.c), and the gather of the whole state to rank 0
** after the steps whose outputs read it, where the trace, the KPIs and the
** snapshots read it as they read a serial world. Without MPI in the build (meson option
** `mpi`) serial.c stands in: dt_parallel_active() is false and nothing
** else is called.
**
** Why the bits are the serial engine's: each rank's world holds its owned
** particles and every particle within the halo of its slab, in global id
** order, so a pair sorted by local ids is sorted by global ids and each
** owned particle's force is the same sum in the same order (m g, partners
** by id, walls by index); a pair that straddles two ranks is evaluated on
** both from the same inputs by the same code, so both keep the same
** history. Ghosts are integrated too, but their positions and velocities
** are replaced from their owner before every force evaluation.
*/
#ifndef DT_PARALLEL_PARALLEL_H
#define DT_PARALLEL_PARALLEL_H

#include <stdbool.h>
#include <stdint.h>

#include "demtrace/errors.h"
#include "demtrace/run.h"
#include "demtrace/world.h"

/* Whether this build has MPI. */
bool dt_parallel_built(void);

/* When the process was started by mpirun (OMPI_COMM_WORLD_SIZE or
** PMIX_RANK in its environment) and MPI is built in: MPI_Init. Otherwise
** nothing. -1 with err when MPI cannot start, or when mpirun started a
** build without MPI. */
int dt_parallel_init(int *argc, char ***argv, dt_error *err);
bool dt_parallel_active(void);
int dt_parallel_rank(void);
int dt_parallel_size(void);

/* Ranks other than 0: serve rank 0's runs until it finishes. Returns the
** process's exit status. */
int dt_parallel_follow(void);

/* Rank 0 at exit: the followers stop, MPI finalises. Harmless when not
** active. */
void dt_parallel_finish(void);

/* Rank 0's side of one run: a stepper for dt_run_control.step. out: the
** run's outputs, for the events that record the ranks and the measured
** halo and migration volumes; stop_after_step as the run loop's. */
typedef struct dt_parallel_run dt_parallel_run;
dt_parallel_run *dt_parallel_run_new(const dt_output *out, uint64_t stop_after_step, bool quiet);
/* One step of `world` (the run loop's, on rank 0): the ranks step their
** parts, then bring into it what `needs` says the outputs read after the
** step (DT_STEP_NEEDS_*, demtrace/run.h): the whole state gathered, or
** only the state hash; its step, walls and statistics always. */
int dt_parallel_step(void *context, dt_world *world, unsigned needs, dt_error *err);
/* The run is over (completed, stopped or failed): the followers drop
** their parts. Frees the run. */
void dt_parallel_run_end(dt_parallel_run *run);

#endif
