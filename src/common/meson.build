# What every layer uses: errors, growable bytes, the worker pool, atomic file writes.
demtrace_sources += files('errors.c', 'bytes.c', 'pool.c', 'out_file.c', 'version.c', 'portable_math.c')
