# Re-execution and comparison: bisect (bits and tolerances), diff against a
# golden, perturbations (docs/bisect.md).
demtrace_sources += files('perturb.c', 'rerun.c', 'state_diff.c', 'bisect.c', 'bisect_tolerance.c',
  'bisect_report.c', 'golden_table.c', 'diff.c', 'diff_report.c')
