demtrace_exe = executable('demtrace', files('main.c'),
  dependencies : demtrace_dep, install : true)
