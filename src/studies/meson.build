# Studies made of many runs: the determinism audit (docs/determinism.md) and
# the speed-accuracy trade-off (docs/tradeoff.md).
demtrace_sources += files('audit.c', 'tradeoff.c')
