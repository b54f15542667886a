# Measurements over a state view (docs/measurements.md) and the probe names.
demtrace_sources += files('probe_catalogue.c',
  'sphere_box.c', 'measure_state.c', 'measure_mass.c', 'measure_bins.c',
  'measure_repose_image.c', 'measure_repose.c', 'measure_repose_render.c',
  'measure_drawdown.c')
