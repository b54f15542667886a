# Fuzzing harnesses (docs/fuzzing.md). Every build runs each entry point over
# its committed corpus (suite unit, so the ASan+UBSan build does too); with
# -Dfuzz=true and clang, the libFuzzer binaries are built as well
# (scripts/fuzz.sh NAME SECONDS runs one).
fuzz_harnesses = ['scene', 'positions', 'trace', 'study']
foreach h : fuzz_harnesses
  exe = executable('fuzz_corpus_' + h, files('fuzz_' + h + '.c', 'corpus_driver.c'),
    dependencies : demtrace_dep)
  test('fuzz-corpus-' + h, exe, args : [meson.current_source_dir() / 'corpus' / h],
    suite : 'unit', env : test_env, timeout : 300)
endforeach
if get_option('fuzz')
  assert(cc.get_id() == 'clang', '-Dfuzz=true needs clang (CC=clang meson setup ...)')
  foreach h : fuzz_harnesses
    executable('fuzz_' + h, files('fuzz_' + h + '.c'), dependencies : demtrace_dep,
      c_args : '-fsanitize=fuzzer', link_args : '-fsanitize=fuzzer')
  endforeach
endif
