# The run loop, its outputs (CSV), probes sampled from a world, the draw-down
# KPIs, the progress line, the validity stops, resume.
demtrace_sources += files('run.c', 'resume.c', 'progress.c', 'csv_output.c', 'validity_run.c', 'probe_sampling.c', 'drawdown_kpis.c')
