# The integrated state: particles and walls as arrays.
demtrace_sources += files('particles.c')
