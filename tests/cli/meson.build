# Command-line tests (Python, Debian's /usr/bin/python3, standard library only).
python = find_program('/usr/bin/python3')
foreach t : ['scenes', 'errors', 'drawdown', 'kpi', 'audit', 'golden', 'bisect', 'vtk', 'report', 'figures',
           'tradeoff', 'robustness', 'peer', 'verify', 'commandline',
           'cpu_dispatch', 'vectorised']
  test('cli-' + t, python, args : [files('test_' + t + '.py')], suite : 'cli', env : test_env,
       depends : demtrace_exe, timeout : 600)
endforeach
