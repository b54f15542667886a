demtrace_sources += files(
  'bytes.c',
  'errors.c',
  'pool.c',
  'particles.c',
  'walls.c',
  'contact_list.c',
  'neighbour.c',
  'contact_batch.c',
  'forces.c',
  'step.c',
  'validity.c',
  'world.c',
)
