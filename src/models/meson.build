demtrace_sources += files('material.c', 'conventions.c')
