demtrace_sources += files('probes.c')
