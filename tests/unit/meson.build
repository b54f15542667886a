fixtures = static_library('fixtures', files('fixtures.c'), dependencies : [demtrace_dep])
fixtures_dep = declare_dependency(link_with : fixtures, dependencies : [demtrace_dep, harness_dep])
foreach t : ['collision', 'pair_law', 'eepa', 'rolling', 'neighbour', 'determinism', 'stability',
           'contact_batch', 'contact_forces', 'pool', 'portable_math', 'response_surface']
  exe = executable('test_' + t, files('test_' + t + '.c'), dependencies : [fixtures_dep])
  test(t, exe, suite : 'unit', env : test_env, timeout : 300)
endforeach
# unit tests register here

# Scene loader: loading and messages, overrides and cases, generators and
# positions files.
foreach t : ['scene', 'scene_overrides', 'scene_generate']
  exe = executable('test_' + t, files('test_' + t + '.c'),
    dependencies : [demtrace_dep, harness_dep])
  test(t, exe, suite : 'unit', env : test_env,
    workdir : meson.current_source_dir())
endforeach
# trace: the state hash and its blocks' pieces (an MPI run's), the run loop's
# step needs, snapshots, the SQLite store, replay/resume, kill tests
foreach t : ['build_identity', 'state_hash', 'hash_pieces', 'step_needs', 'trace_snapshot', 'trace_store', 'trace_replay', 'trace_kill']
  exe = executable('test_' + t, files('test_' + t + '.c'), dependencies : [fixtures_dep])
  test(t, exe, suite : 'unit', env : test_env, timeout : 600)
endforeach
# measurements: sphere-box volume, voidage, kinetic energy, angle of repose
test_kpi = executable('test_kpi', files('test_kpi.c'), dependencies : [demtrace_dep, harness_dep])
test('kpi', test_kpi, suite : 'unit', env : test_env)
# bisect and diff: perturbed runs named to the step, particle and field
test_bisect = executable('test_bisect', files('test_bisect.c'), dependencies : [fixtures_dep])
test('bisect', test_bisect, suite : 'unit', env : test_env, timeout : 300)
