# Studies made of many runs: the determinism audit (docs/determinism.md; its
# runs on MPI ranks, each under mpirun, in audit_mpi.c), the speed-accuracy
# trade-off (docs/tradeoff.md) and the calibration (docs/calibrate.md).
demtrace_sources += files('audit.c', 'audit_mpi.c', 'tradeoff.c', 'calibrate.c', 'calibration_study.c',
                          'response_surface.c')
