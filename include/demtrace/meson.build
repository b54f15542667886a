# The public headers; version.h is generated from the project's version.
version_parts = meson.project_version().split('.')
version_config = configuration_data()
version_config.set('MAJOR', version_parts[0])
version_config.set('MINOR', version_parts[1])
version_config.set('PATCH', version_parts[2])
version_config.set('VERSION', meson.project_version())
configure_file(input : 'version.h.in', output : 'version.h', configuration : version_config)
