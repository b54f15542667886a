demtrace_sources += files('material.c')
