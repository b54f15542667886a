# Command-line tests (Python, Debian's /usr/bin/python3, standard library only).
python = find_program('/usr/bin/python3')
foreach t : ['scenes', 'errors', 'drawdown', 'kpi', 'audit', 'golden', 'bisect', 'vtk', 'report', 'figures',
           'tradeoff', 'robustness', 'peer', 'verify', 'commandline',
           'cpu_dispatch', 'vectorised', 'python']
  test('cli-' + t, python, args : [files('test_' + t + '.py')], suite : 'cli', env : test_env,
       depends : demtrace_exe, timeout : 600)
endforeach
# meson install into a temporary --destdir, and the installed command used from there
test('cli-install', python, args : [files('test_install.py')], suite : 'cli',
     env : test_env + ['DEMTRACE_BUILD=' + meson.project_build_root()], depends : demtrace_exe, timeout : 600)
