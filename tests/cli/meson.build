# Command-line tests (Python, Debian's /usr/bin/python3, standard library only).
python = find_program('/usr/bin/python3')
foreach t : ['scenes', 'errors', 'drawdown', 'kpi', 'audit', 'golden', 'bisect', 'vtk', 'report', 'figures',
           'tradeoff', 'robustness', 'peer', 'verify', 'commandline', 'calibrate', 'bulk_page',
           'cpu_dispatch', 'vectorised', 'python', 'vector_clones', 'mpi']
  test('cli-' + t, python, args : [files('test_' + t + '.py')], suite : 'cli', env : test_env,
       depends : demtrace_exe, timeout : 600)
endforeach
# meson install into a temporary --destdir, and the installed command used from there
test('cli-install', python, args : [files('test_install.py')], suite : 'cli',
     env : test_env + ['DEMTRACE_BUILD=' + meson.project_build_root()], depends : demtrace_exe, timeout : 600)

# Other builds of this tree, each set up and built by its test under
# BUILD/portable/NAME, held to the goldens' bits (tests/cli/test_portable.py).
portable = {'clang' : 'test_clang_build_gives_the_goldens_bits',
            'debug' : 'test_debug_build_gives_the_goldens_bits',
            'aarch64' : 'test_aarch64_build_under_qemu_gives_the_goldens_bits',
            'fma' : 'test_fma_build_is_judged_by_tolerances'}
foreach name, function : portable
  test('cli-portable-' + name, python, args : [files('test_portable.py'), function], suite : 'cli',
       env : test_env, depends : demtrace_exe, timeout : 900)
endforeach
