# Studies made of many runs: the determinism audit (docs/determinism.md), the
# speed-accuracy trade-off (docs/tradeoff.md) and the calibration
# (docs/calibrate.md).
demtrace_sources += files('audit.c', 'tradeoff.c', 'calibrate.c', 'calibration_study.c', 'response_surface.c')
