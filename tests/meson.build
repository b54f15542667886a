# Every test binary uses the harness and closes with "N passed, N failed";
# scripts/test.sh adds them up. Each folder below registers its own tests.
harness = static_library('harness', files('harness.c'))
harness_dep = declare_dependency(link_with : harness,
  include_directories : include_directories('.'))
test_env = ['DEMTRACE=' + demtrace_exe.full_path(),
            'DEMTRACE_SOURCE=' + meson.project_source_root(),
            'DEMTRACE_BUILD_ROOT=' + meson.project_build_root()]
# The layers of docs/architecture.md: each folder of src/ uses only those
# below it (includes and the library objects' symbols).
test('layers', find_program('/usr/bin/python3'),
     args : [files('../scripts/check_layers.py'), meson.project_build_root()],
     suite : 'unit', depends : libdemtrace, timeout : 120)  # nm over every object: 30 s is too tight on a loaded machine
subdir('unit')
subdir('cli')
subdir('fuzz')
