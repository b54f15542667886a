# Every test binary uses the harness and closes with "N passed, N failed";
# scripts/test.sh adds them up. Each folder below registers its own tests.
harness = static_library('harness', files('harness.c'))
harness_dep = declare_dependency(link_with : harness,
  include_directories : include_directories('.'))
test_env = ['DEMTRACE=' + demtrace_exe.full_path(),
            'DEMTRACE_SOURCE=' + meson.project_source_root()]
subdir('unit')
subdir('cli')
subdir('fuzz')
