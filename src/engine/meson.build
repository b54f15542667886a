# The world and its step pipeline (step.c): walls, neighbour search, contact
# lists, the force kernels, validity checks, the read-only view.
demtrace_sources += files(
  'walls.c',
  'contact_list.c',
  'neighbour.c',
  'contact_batch.c',
  'forces.c',
  'contact_forces.c',
  'step.c',
  'validity.c',
  'world.c',
  'world_view.c',
)
