demtrace_exe = executable('demtrace',
  files('main.c', 'args.c', 'cmd_run.c', 'cmd_trace.c', 'cmd_kpi.c', 'summary.c', 'cmd_positions.c', 'cmd_audit.c',
    'cmd_bisect.c', 'cmd_diff.c'),
  dependencies : demtrace_dep, install : true)
