# Every test binary uses the harness and closes with "N passed, N failed";
# scripts/test.sh adds them up. Each folder below registers its own tests.
harness = static_library('harness', files('harness.c'))
harness_dep = declare_dependency(link_with : harness,
  include_directories : include_directories('.'))
test_env = ['DEMTRACE=' + demtrace_exe.full_path(),
            'DEMTRACE_SOURCE=' + meson.project_source_root(),
            'DEMTRACE_BUILD_ROOT=' + meson.project_build_root()]
# The layers of docs/architecture.md: each folder of src/ uses only those
# below it (includes and the library objects' symbols). Two nm runs per
# object: 9 s of CPU, but 27 s measured beside the suite's other tests on
# two shared cores, too near meson's default limit of 30 s.
test('layers', find_program('/usr/bin/python3'),
     args : [files('../scripts/check_layers.py'), meson.project_build_root()],
     suite : 'unit', depends : libdemtrace, timeout : 300)
subdir('unit')
subdir('cli')
subdir('fuzz')
