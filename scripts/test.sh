#!/usr/bin/env bash
# The whole test suite: builds demtrace with -Werror, runs every test with
# meson, then the unit tests and the command line's error tests again under
# ASan+UBSan (float-cast-overflow included), and prints one closing line
# "N passed, N failed" adding up all test binaries.
set -uo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --all || exit 1  # the optional tools too: here their tests must run

build=${DT_BUILD_DIR:-build-test}
asan=${DT_ASAN_BUILD_DIR:-build-asan}
fail_setup() { echo "test: $1"; echo "0 passed, 1 failed"; exit 1; }

[ -d "$build" ] || meson setup "$build" -Dwerror=true >/dev/null || fail_setup "meson setup failed"
ninja -C "$build" >/dev/null || { ninja -C "$build"; fail_setup "build failed"; }
# setup.sh installed every tool the tests use: a test that finds one missing
# fails here instead of skipping (tests/cli/clitest.py). Among them the
# other builds of this tree, which their tests make under $build/portable
# (clang, -O0, aarch64 under qemu, FMA: tests/cli/test_portable.py), and
# every vector clone forced (tests/cli/test_vector_clones.py)
DT_REQUIRE_TOOLS=1 meson test -C "$build" --num-processes 2 --print-errorlogs >"$build/test-summary.txt" 2>&1
tail -n 12 "$build/test-summary.txt"

if [ "${DT_SKIP_ASAN:-0}" != 1 ]; then
    # float-cast-overflow is not part of "undefined" in GCC: a double too
    # large for the int it is converted to (a cell index) must fail here.
    # A folder set up before the option existed is reconfigured.
    asan_options=(-Dwerror=true -Db_sanitize=address,undefined -Dc_args=-fsanitize=float-cast-overflow
                  -Db_lundef=false -Dbuildtype=debugoptimized)
    if [ -d "$asan" ]; then
        meson configure "$asan" "${asan_options[@]}" >/dev/null || fail_setup "asan configure failed"
    else
        meson setup "$asan" "${asan_options[@]}" >/dev/null || fail_setup "asan setup failed"
    fi
    ninja -C "$asan" >/dev/null || { ninja -C "$asan"; fail_setup "asan build failed"; }
    export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
    meson test -C "$asan" --suite unit --num-processes 2 --print-errorlogs \
        >"$asan/test-summary.txt" 2>&1
    tail -n 12 "$asan/test-summary.txt"
    # the command line under the sanitizers too: the tests of bad input and
    # of the validity stops walk the error paths, where a leak or an
    # overflow would hide (the heavier CLI tests stay in the plain build)
    meson test -C "$asan" --no-rebuild --logbase cli-testlog --num-processes 2 --print-errorlogs \
        cli-errors cli-robustness >"$asan/cli-test-summary.txt" 2>&1
    tail -n 8 "$asan/cli-test-summary.txt"
    logs=("$build/meson-logs/testlog.json" "$asan/meson-logs/testlog.json" "$asan/meson-logs/cli-testlog.json")
else
    logs=("$build/meson-logs/testlog.json")
fi
/usr/bin/python3 scripts/count_tests.py "${logs[@]}"
