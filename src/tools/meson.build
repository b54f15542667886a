demtrace_sources += files('run.c', 'progress.c', 'csv_output.c', 'drawdown_kpis.c', 'audit.c')
# VTK export for ParaView (docs/figures.md)
demtrace_sources += files('vtk_export.c', 'vtk_series.c')
# bisect, diff, golden tolerances, perturbations (docs/bisect.md)
demtrace_sources += files('perturb.c', 'rerun.c', 'state_diff.c', 'bisect.c', 'tolerance.c',
  'bisect_report.c', 'golden.c', 'diff.c', 'diff_report.c')
# validity checks in the run loop (docs/robustness.md)
demtrace_sources += files('validity_run.c')
