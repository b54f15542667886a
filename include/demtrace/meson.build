# The public headers, installed as <demtrace.h> and <demtrace/*.h>; version.h
# is generated from the project's version.
version_parts = meson.project_version().split('.')
version_config = configuration_data()
version_config.set('MAJOR', version_parts[0])
version_config.set('MINOR', version_parts[1])
version_config.set('PATCH', version_parts[2])
version_config.set('VERSION', meson.project_version())
configure_file(input : 'version.h.in', output : 'version.h', configuration : version_config,
  install : true, install_dir : get_option('includedir') / 'demtrace')
install_headers(files('../demtrace.h'))
install_headers(files('audit.h', 'bisect.h', 'convert.h', 'deck.h', 'diff.h', 'dump.h', 'engine.h', 'errors.h',
                      'kpi.h', 'perturb.h', 'physics.h', 'positions.h', 'probes.h', 'run.h', 'scene.h', 'toolkit.h',
                      'trace.h', 'tradeoff.h', 'calibrate.h', 'vtk.h', 'world.h'), subdir : 'demtrace')
