# The demtrace command: one file per subcommand, argument parsing, summaries.
demtrace_exe = executable('demtrace',
  files('main.c', 'args.c', 'cmd_run.c', 'cmd_trace.c', 'cmd_kpi.c', 'summary.c', 'cmd_positions.c', 'cmd_audit.c',
    'cmd_bisect.c', 'cmd_diff.c', 'cmd_export.c', 'cmd_report.c',
    'cmd_convert.c', 'cmd_deck.c', 'cmd_import.c',
    'cmd_tradeoff.c'),
  # demtrace report runs the figures package of this source tree (docs/figures.md)
  c_args : ['-DDT_SCRIPTS_DIR="' + meson.project_source_root() / 'scripts' + '"'],
  dependencies : demtrace_dep, install : true)
