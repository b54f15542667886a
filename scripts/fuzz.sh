#!/usr/bin/env bash
# Runs one libFuzzer harness of tests/fuzz for a set time (docs/fuzzing.md):
#
#   scripts/fuzz.sh NAME SECONDS      NAME: scene, positions, trace or study
#
# Builds the harnesses with clang, ASan and UBSan in $DT_FUZZ_BUILD_DIR
# (default build-fuzz), installing Debian's libFuzzer runtime when clang
# cannot link a fuzzer, then fuzzes from the committed seeds
# (tests/fuzz/corpus/NAME, never written) into a working corpus beside the
# build. A crash, leak or undefined behaviour is saved as
# $build/crashes-NAME/crash-* (or leak-*, timeout-*) and the script exits 1;
# fix the reader and add the file to tests/fuzz/corpus/NAME as a
# regression case.
set -euo pipefail
cd "$(dirname "$0")/.."
usage="usage: scripts/fuzz.sh NAME SECONDS (NAME: scene, positions, trace or study)"
[ $# -eq 2 ] || { echo "$usage" >&2; exit 2; }
name=$1 seconds=$2
case "$name" in scene|positions|trace|study) ;; *) echo "fuzz: unknown harness \"$name\"; $usage" >&2; exit 2;; esac
[[ "$seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: SECONDS: expected a whole number >= 1, got \"$seconds\"" >&2; exit 2; }
bash scripts/setup.sh

# libFuzzer ships in libclang-rt-14-dev on Debian 12; most clang installs have it.
probe=$(mktemp -d)
echo 'int LLVMFuzzerTestOneInput(const char *d, long n) { (void)d; (void)n; return 0; }' >"$probe/p.c"
if ! clang -fsanitize=fuzzer "$probe/p.c" -o "$probe/p" 2>/dev/null; then
    echo "fuzz: installing clang and libclang-rt-14-dev (libFuzzer)" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-14-dev >/dev/null
fi
rm -rf "$probe"

build=${DT_FUZZ_BUILD_DIR:-build-fuzz}
[ -d "$build" ] || CC=clang meson setup "$build" -Dfuzz=true -Dwerror=true -Db_sanitize=address,undefined \
    -Db_lundef=false -Dbuildtype=debugoptimized >/dev/null
ninja -C "$build" "tests/fuzz/fuzz_$name" >"$build/ninja-$name.log" || { cat "$build/ninja-$name.log"; exit 2; }

work="$build/corpus-$name" crashes="$build/crashes-$name"
mkdir -p "$work" "$crashes"
dict=()
[ -f "tests/fuzz/$name.dict" ] && dict=("-dict=tests/fuzz/$name.dict")
# -timeout: one input may take at most 60 s (a scene generating tens of
# thousands of particles takes seconds under ASan on a busy machine: slow,
# not wrong); -rss_limit_mb: 2 GB, half of a small machine.
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
nice "$build/tests/fuzz/fuzz_$name" -max_total_time="$seconds" -timeout=60 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$crashes/" "${dict[@]}" "$work" "tests/fuzz/corpus/$name" \
    2>"$build/fuzz-$name.log" || status=$?
grep -E '^(stat::|#[0-9]+ +DONE)' "$build/fuzz-$name.log" || true
if [ "${status:-0}" != 0 ]; then
    grep -E 'ERROR|SUMMARY|Test unit written' "$build/fuzz-$name.log" >&2 || true
    echo "fuzz: $name: found a failure (log $build/fuzz-$name.log, inputs in $crashes)" >&2
    exit 1
fi
echo "fuzz: $name: no failure in $seconds s (log $build/fuzz-$name.log)"
