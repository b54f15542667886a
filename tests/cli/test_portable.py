"""The goldens' bits from other builds of this tree (docs/determinism.md,
"What the bits hold across"). Each test sets up and builds its own
demtrace (only the binary) under BUILD/portable/NAME, then holds it to the
golden traces:

- clang 14 with -march=native (another compiler, AVX-512 code from
  clang's vectoriser, a value-neutral flag): tests/cli/test_golden.py in
  full, every golden re-run and judged by bits;
- gcc at -O0 (build type debug): the goldens A-C re-run and judged by
  bits, the draw-down's first 200 steps re-run from the scene (generation
  included) and a stretch after each of its snapshots replayed;
- aarch64 (Debian's cross gcc and arm64 libraries, run under qemu-user):
  the same as -O0 but the draw-down's first 3000 steps from the scene (the
  whole of it would take minutes under qemu);
- gcc with -ffp-contract=fast -mfma (other floating-point flags, the build
  golden/README.md's tolerances come from): diff must say "BUILDS DIFFER
  in floating-point flags" and judge by tolerances, which the re-runs of
  A and B meet.

A missing tool (clang, the cross compiler, qemu, the arm64 libraries)
skips its test with what is missing; under DT_REQUIRE_TOOLS=1
(scripts/test.sh, which has scripts/setup.sh install them) it fails."""
import os
import shlex
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import DEMTRACE, SOURCE, first_differing_recorded_step, main, report, rows, skip  # noqa: E402

BUILD_ROOT = os.path.abspath(os.environ.get("DEMTRACE_BUILD_ROOT")
                             or os.path.dirname(os.path.dirname(os.path.dirname(DEMTRACE))))
GOLDEN = os.path.join(SOURCE, "golden")
SMALL_GOLDENS = ["A-normal-collision-eepa-F0-1250-e0.1", "A-normal-collision-hertz-e0.1",
                 "B-shear-collision-mu0.3-e1", "C-rolling-slope-mu_r0.1"]
DRAWDOWN = os.path.join(GOLDEN, "D-drawdown-reduced.db")
CROSS_FILE = os.path.join(SOURCE, "scripts", "cross", "aarch64-linux-gnu.ini")
ARM64_PC = "/usr/lib/aarch64-linux-gnu/pkgconfig"


def need(*tools):
    for tool in tools:
        if not (shutil.which(tool) if "/" not in tool else os.path.exists(tool)):
            skip(f"{tool} is not installed (scripts/setup.sh installs it)")


def build(name, *options, env=None):
    """BUILD/portable/NAME's demtrace, set up with `options` the first time
    and brought up to date every time."""
    folder = os.path.join(BUILD_ROOT, "portable", name)
    environment = dict(os.environ, **(env or {}))
    if not os.path.exists(os.path.join(folder, "build.ninja")):
        shutil.rmtree(folder, ignore_errors=True)
        setup = subprocess.run(["meson", "setup", folder, SOURCE, *options], capture_output=True, text=True,
                               env=environment)
        assert setup.returncode == 0, f"meson setup {name} failed:\n{setup.stdout[-3000:]}{setup.stderr[-2000:]}"
    made = subprocess.run(["ninja", "-C", folder, "src/cli/demtrace"], capture_output=True, text=True,
                          env=environment)
    assert made.returncode == 0, f"ninja {name} failed:\n{made.stdout[-4000:]}{made.stderr[-2000:]}"
    return os.path.join(folder, "src", "cli", "demtrace")


def wrapped(binary, tmp, emulator):
    """A script that runs `binary` under qemu-user, for the tests that run
    DEMTRACE as a program."""
    path = os.path.join(tmp, "demtrace")
    with open(path, "w") as f:
        f.write(f"#!/bin/sh\nexec {shlex.quote(emulator)} {shlex.quote(binary)} \"$@\"\n")
    os.chmod(path, 0o755)
    return path


def demtrace(binary, *args, env=None, check=True):
    proc = subprocess.run([binary, *args], capture_output=True, text=True, timeout=900, cwd=SOURCE,
                          env=dict(os.environ, **(env or {})))
    if check:
        assert proc.returncode == 0, f"{binary} {' '.join(args)} exited {proc.returncode}: {proc.stderr.strip()}"
    return proc


def golden_tests(binary, expect, names=None):
    """tests/cli/test_golden.py against `binary` (all its tests, or the
    goldens `names`), with the judgement it must get."""
    selected = ["test_golden_" + n.replace("-", "_").replace(".", "_") for n in names] if names else []
    proc = subprocess.run([sys.executable, os.path.join(os.path.dirname(__file__), "test_golden.py"), *selected],
                          capture_output=True, text=True, timeout=1800,
                          env=dict(os.environ, DEMTRACE=binary, DEMTRACE_SOURCE=SOURCE, DT_GOLDEN_EXPECT=expect))
    lines = proc.stdout.strip().splitlines()
    assert proc.returncode == 0 and lines, f"test_golden.py against {binary}:\n{proc.stdout[-6000:]}{proc.stderr[-2000:]}"
    for line in lines:
        if line.startswith("  ") and ("golden" in line or "BUILDS" in line or "bit-identical" in line):
            report("golden: " + line.strip())
    report(f"test_golden.py: {lines[-1]}")
    return proc.stdout


def drawdown_prefix(binary, tmp, steps=200):
    """The draw-down re-run from its scene for `steps` steps, generation
    included: every recorded hash must be the golden's."""
    words = shlex.split(rows(DRAWDOWN, "SELECT command_line FROM runs")[0][0])[1:]
    trace = os.path.join(tmp, "prefix.db")
    words[words.index("--trace") + 1] = trace
    dt = rows(DRAWDOWN, "SELECT time_step FROM runs")[0][0]
    demtrace(binary, *words, "--set", f"duration={steps * dt!r}")
    common = rows(trace, "SELECT count(*) FROM steps")[0][0]
    assert common == steps // 10 + 1, common
    differs = first_differing_recorded_step(trace, DRAWDOWN)
    assert differs is None, f"the draw-down's re-run differs from the golden at step {differs}"
    report(f"draw-down re-run from the scene: the golden's {common} hashes of steps 0-{steps}")


def drawdown_stretches(binary, steps):
    """A replay of `steps` steps after each of the draw-down's snapshots but
    the last, against its recorded hashes."""
    snapshots = [s for (s,) in rows(DRAWDOWN, "SELECT step FROM snapshots ORDER BY step")][:-1]
    for start in snapshots:
        out = demtrace(binary, "replay", DRAWDOWN, "--from", str(start), "--to", str(start + steps)).stdout
        assert f"hashes verified, steps {start} to {start + steps}" in out, out
    report(f"draw-down replayed for {steps} steps after each of the snapshots at {snapshots}: every hash the golden's")


def version(binary):
    return demtrace(binary, "--version").stdout


def test_clang_build_gives_the_goldens_bits(tmp):
    clang = shutil.which("clang-14") or shutil.which("clang")
    if not clang:
        skip("clang is not installed (scripts/setup.sh installs clang-14)")
    binary = build("clang", "-Dc_args=-march=native", env={"CC": clang})
    text = version(binary)
    assert "build: clang " in text and "-march=native" in text, text
    assert "vector clone: sse2 (the only clone of this build)" in text, text
    report(text.splitlines()[1])
    # its one clone: another is refused, naming the variable
    proc = demtrace(binary, "--version", env={"DEMTRACE_VECTOR_ISA": "avx2"}, check=False)
    assert proc.returncode == 2 and proc.stderr.strip() == (
        "demtrace: DEMTRACE_VECTOR_ISA=avx2: this build has only the sse2 clone (the clones are built by gcc for "
        "x86-64)"), proc.stderr
    golden_tests(binary, "bits")


def test_debug_build_gives_the_goldens_bits(tmp):
    binary = build("debug", "-Dbuildtype=debug")
    text = version(binary)
    assert ", debug, flags" in text, text
    report(text.splitlines()[1])
    golden_tests(binary, "bits", SMALL_GOLDENS)
    drawdown_prefix(binary, tmp)
    drawdown_stretches(binary, 1000)


def test_aarch64_build_under_qemu_gives_the_goldens_bits(tmp):
    need("aarch64-linux-gnu-gcc", "qemu-aarch64", "/lib/ld-linux-aarch64.so.1")
    for lib in ("sqlite3", "libxxhash", "libzstd", "jansson", "zlib"):
        need(os.path.join(ARM64_PC, lib + ".pc"))
    binary = wrapped(build("aarch64", "--cross-file", CROSS_FILE), tmp, shutil.which("qemu-aarch64"))
    text = version(binary)
    assert " for aarch64, " in text and "vector clone: generic (the only clone of this build)" in text, text
    report(text.splitlines()[1])
    golden_tests(binary, "bits", SMALL_GOLDENS)
    # the "first few thousand steps" (16 ms a step under qemu)
    drawdown_prefix(binary, tmp, steps=3000)
    drawdown_stretches(binary, 150)


def test_fma_build_is_judged_by_tolerances(tmp):
    binary = build("fma", "-Dc_args=-ffp-contract=fast -mfma")
    text = version(binary)
    assert "-ffp-contract=fast -mfma" in text, text
    out = golden_tests(binary, "tolerances", SMALL_GOLDENS[1:3])
    assert out.strip().endswith("\n2 passed, 0 failed"), out
    assert out.count("BUILDS DIFFER in floating-point flags: the golden's bits are not promised here; judged by its "
                     "tolerances; PASS by tolerances") == 2, out


if __name__ == "__main__":
    sys.exit(main(globals()))
