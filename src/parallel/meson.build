# MPI runs (src/parallel/parallel.h): the ranks' protocol, the domain
# decomposition with ghosts and migration, the state hash by blocks, the
# gather to rank 0; without MPI (meson option mpi) a stand-in that says so
# when mpirun starts it. The hash blocks' pieces need no MPI, and are
# built in every build for their unit test (tests/unit/test_hash_pieces.c).
demtrace_sources += files('hash_pieces.c')
if mpi_dep.found()
  demtrace_sources += files('session.c', 'domain.c', 'block_hash.c')
else
  demtrace_sources += files('serial.c')
endif
