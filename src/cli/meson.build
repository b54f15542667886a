# The demtrace command: one file per subcommand, argument parsing, summaries.
# `demtrace report` finds the figures package in the installed data folder,
# DATADIR/demtrace, by the path from the command's folder to it; an
# uninstalled build, in the source's scripts/ named by the file
# uninstalled-scripts-dir beside it, which is not installed (cmd_report.c).
foreach dir : [get_option('bindir'), get_option('datadir')]
  assert(not dir.startswith('/'), 'bindir and datadir must lie inside the prefix: report finds its scripts by ' +
         'the relative path between them')
endforeach
scripts_from_bindir = ''
foreach part : get_option('bindir').split('/')
  scripts_from_bindir += '../'
endforeach
scripts_from_bindir += demtrace_datadir
configure_file(output : 'uninstalled-scripts-dir',
  command : ['/bin/sh', '-c', 'echo "$1" > "$2"', 'sh', meson.project_source_root() / 'scripts', '@OUTPUT@'])
demtrace_exe = executable('demtrace',
  files('main.c', 'args.c', 'cmd_run.c', 'cmd_trace.c', 'cmd_kpi.c', 'summary.c', 'cmd_positions.c', 'cmd_audit.c',
    'cmd_bisect.c', 'cmd_diff.c', 'cmd_export.c', 'cmd_report.c',
    'cmd_convert.c', 'cmd_deck.c', 'cmd_import.c',
    'cmd_tradeoff.c', 'cmd_calibrate.c'),
  c_args : ['-DDT_SCRIPTS_FROM_BINDIR="' + scripts_from_bindir + '"'],
  dependencies : demtrace_dep, install : true)

# A man page per command and the bash completion, from the built command's
# --help texts; the pages' names from main.c's table (scripts/help_pages.py).
python3 = find_program('/usr/bin/python3')
help_pages = files('../../scripts/help_pages.py')
command_names = run_command(python3, help_pages, 'names', files('main.c'), check : true).stdout().split()
man_pages = ['demtrace.1']
foreach name : command_names
  man_pages += 'demtrace-' + name + '.1'
endforeach
custom_target('man-pages', output : man_pages,
  command : [python3, help_pages, 'man', demtrace_exe, '@OUTDIR@', command_names],
  install : true, install_dir : get_option('mandir') / 'man1', build_by_default : true)
# bash-completion looks in $XDG_DATA_DIRS/bash-completion/completions, which
# holds /usr/local/share and /usr/share
custom_target('bash-completion', output : 'demtrace.bash',
  command : [python3, help_pages, 'completion', demtrace_exe, '@OUTPUT@'],
  install : true, install_dir : get_option('datadir') / 'bash-completion' / 'completions',
  build_by_default : true)
