# The contact models are headers (the force kernels inline them); the
# material formulas are the one source file.
demtrace_sources += files('material.c')
