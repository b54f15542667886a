# The SQLite trace (docs/trace-schema.md): schema, writing, reading, canonical
# bytes and state hashes, snapshots, replay, verify, the build identity.
demtrace_sources += files('canonical.c', 'report.c', 'identity.c', 'lock.c', 'replay.c', 'snapshot.c',
  'store.c', 'trace_output.c', 'trace_read.c', 'verify.c')
