demtrace_sources += files('errors.c')
