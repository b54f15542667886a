fixtures = static_library('fixtures', files('fixtures.c'), dependencies : [demtrace_dep])
fixtures_dep = declare_dependency(link_with : fixtures, dependencies : [demtrace_dep, harness_dep])
foreach t : ['collision', 'eepa', 'rolling', 'neighbour', 'determinism']
  exe = executable('test_' + t, files('test_' + t + '.c'), dependencies : [fixtures_dep])
  test(t, exe, suite : 'unit', env : test_env, timeout : 300)
endforeach
# unit tests register here
