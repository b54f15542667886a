demtrace_sources += files('canonical.c')
