# What every layer uses: errors, growable bytes, the worker pool, atomic file writes,
# the engine's own ln and pow, the choice of vector clone, another program run to its end, the clocks.
demtrace_sources += files('errors.c', 'bytes.c', 'pool.c', 'out_file.c', 'version.c', 'portable_math.c',
                          'vector_clones.c', 'child_process.c', 'clock.c')
