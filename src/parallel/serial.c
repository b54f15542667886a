/*
** A build without MPI (meson option mpi): no process is ever a rank. A
** process that mpirun started anyway is told so, rather than running the
** whole scene once per rank into the same trace.
*/
#include "parallel/parallel.h"

#include <stdlib.h>

bool dt_parallel_built(void) { return false; }
bool dt_parallel_active(void) { return false; }
int dt_parallel_rank(void) { return 0; }
int dt_parallel_size(void) { return 1; }

int dt_parallel_init(int *argc, char ***argv, dt_error *err)
{
    (void)argc;
    (void)argv;
    if (getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMIX_RANK") || getenv("PMI_RANK"))
        return dt_fail(err, DT_ERR_INPUT, "demtrace: started by mpirun, but this build has no MPI; "
                       "expected a build with it (meson setup -Dmpi=enabled, libopenmpi-dev installed)");
    return 0;
}

int dt_parallel_follow(void) { return 0; }
void dt_parallel_finish(void) {}

dt_parallel_run *dt_parallel_run_new(const dt_output *out, uint64_t stop_after_step, bool quiet)
{
    (void)out;
    (void)stop_after_step;
    (void)quiet;
    return NULL;
}

int dt_parallel_step(void *context, dt_world *world, unsigned needs, dt_error *err)
{
    (void)context;
    (void)needs;
    return dt_world_step(world, err);
}

void dt_parallel_run_end(dt_parallel_run *run) { (void)run; }
