# The Python package demtrace (python/README.md), into the site folder of
# Debian's /usr/bin/python3 under the prefix; its test is tests/cli/test_python.py.
python_installation = import('python').find_installation('/usr/bin/python3')
python_installation.install_sources(files('demtrace/__init__.py', 'demtrace/command.py', 'demtrace/snapshot.py',
                                          'demtrace/trace.py'), subdir : 'demtrace', pure : true)
