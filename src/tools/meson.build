demtrace_sources += files('run.c', 'progress.c', 'csv_output.c', 'drawdown_kpis.c', 'audit.c')
