demtrace_sources += files('canonical.c', 'report.c', 'export.c', 'identity.c', 'lock.c', 'replay.c', 'snapshot.c',
  'store.c', 'trace_output.c', 'trace_read.c', 'verify.c')
