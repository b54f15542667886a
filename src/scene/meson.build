# Scenes: JSON loading with line:column errors, overrides, cases, generators,
# the draw-down geometry, position files (docs/scene-format.md).
demtrace_sources += files(
  'drawdown.c',
  'generate.c',
  'json_read.c',
  'overrides.c',
  'positions.c',
  'scene.c',
  'scene_json.c',
  'scene_materials.c',
  'scene_particles.c',
  'scene_settings.c',
  'scene_validity.c',
  'scene_walls.c',
  'text.c',
)
