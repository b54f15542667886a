demtrace_sources += files()
