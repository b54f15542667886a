# The time integrators: stages over the particles alone (integrator.h).
demtrace_sources += files('integrator.c', 'explicit_euler.c', 'symplectic_euler.c', 'velocity_verlet.c')
