"""The vector clones (src/common/vector_clones.h): each forced by
DEMTRACE_VECTOR_ISA must give the goldens' hashes, and a clone the CPU
cannot run is refused, naming the variable and what the CPU runs
(docs/determinism.md, "What the bits hold across").

Under each clone the CPU runs, the goldens of scenes A-C are replayed
whole (`demtrace verify --replay`: every snapshot interval re-executed
against every recorded hash), and so is the draw-down under SSE2, the
clone a CPU without AVX runs; under AVX2 and AVX-512 the draw-down is
replayed for 2000 steps after each of its snapshots (a tenth of it: the
whole of it takes 20 s a clone, and the default clone, AVX-512 here,
re-runs it whole in cli-golden and replays it whole in cli-verify). The
refusal is shown under qemu-x86_64's qemu64 CPU, which has
SSE2 and no AVX: there the default is the SSE2 clone, which replays a
golden too."""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import DEMTRACE, SOURCE, main, report, rows, run, skip  # noqa: E402

GOLDEN = os.path.join(SOURCE, "golden")
DRAWDOWN = "D-drawdown-reduced.db"
CLONES = ["sse2", "avx2", "avx512"]
VARIABLE = "DEMTRACE_VECTOR_ISA"


def clone_line(env=None):
    _, out, _ = run("--version", env=env)
    line = out.splitlines()[-1]
    assert line.startswith("vector clone: "), out
    return line


def runnable():
    """The clones this CPU runs, from --version: "... this CPU runs sse2, avx2" / "of sse2, avx2; ..."."""
    found = re.search(r"(?:of|runs) ((?:sse2|avx2|avx512)(?:, (?:sse2|avx2|avx512))*)", clone_line())
    assert found, clone_line()
    return found.group(1).split(", ")


def test_version_names_the_widest_clone_the_cpu_runs(tmp):
    can = runnable()
    assert can[0] == "sse2" and can == CLONES[:len(can)], can
    line = clone_line()
    assert line == (f"vector clone: {can[-1]} (the widest this CPU runs, of {', '.join(can)}; "
                     f"{VARIABLE}=sse2|avx2|avx512 forces one)"), line
    report(line)


def test_every_forced_clone_gives_the_goldens_hashes(tmp):
    can = runnable()
    goldens = sorted(f for f in os.listdir(GOLDEN) if f.endswith(".db"))
    for clone in CLONES:
        if clone not in can:
            report(f"{clone}: not tested here, this CPU cannot run it")
            continue
        env = {VARIABLE: clone}
        assert clone_line(env).startswith(f"vector clone: {clone} (forced by {VARIABLE}; "), clone_line(env)
        checks, stretches = 0, []
        for name in goldens:
            path = os.path.join(GOLDEN, name)
            if name != DRAWDOWN or clone == "sse2":
                code, out, err = run("verify", path, "--replay", env=env, check=False)
                assert code == 0 and "verified" in out, f"{clone}: {name}: {out.strip()} {err.strip()}"
                checks += sum(int(n) for n in re.findall(r"(\d+) hash checks agree", out))
                continue
            for (start,) in rows(path, "SELECT step FROM snapshots ORDER BY step")[:-1]:
                code, out, err = run("replay", path, "--from", str(start), "--to", str(start + 2000), env=env,
                                     check=False)
                assert code == 0 and f"hashes verified, steps {start} to {start + 2000}" in out, \
                    f"{clone}: {name} from {start}: {out.strip()} {err.strip()}"
                checks += int(re.search(r"(\d+) hashes verified", out).group(1))
                stretches.append(start)
        whole = "whole" if not stretches else f"A-C whole, the draw-down after its snapshots at {stretches}"
        report(f"{clone} forced: {len(goldens)} goldens replayed ({whole}), {checks} hash checks agree")
    if len(can) == 1:
        skip("this CPU runs only the SSE2 clone: the wider clones cannot be forced here")


def test_a_value_that_names_no_clone_is_refused(tmp):
    for value in ("avx9", "AVX2", "generic"):
        code, out, err = run("--version", env={VARIABLE: value}, check=False)
        assert code == 2 and not out and err.strip() == (
            f"demtrace: {VARIABLE}={value}: expected sse2, avx2 or avx512"), err
    # a command is refused before it does anything
    code, _, err = run("run", os.path.join(SOURCE, "scenes", "A-normal-collision.json"), "--no-trace", "--quiet",
                       env={VARIABLE: "avx9"}, check=False)
    assert code == 2 and err.strip() == f"demtrace: {VARIABLE}=avx9: expected sse2, avx2 or avx512", err
    # empty is unset
    assert "widest this CPU runs" in clone_line({VARIABLE: ""})


def test_a_clone_the_cpu_lacks_is_refused(tmp):
    qemu = shutil.which("qemu-x86_64")
    if not qemu:
        skip("qemu-x86_64 is not installed (qemu-user; scripts/setup.sh installs it)")

    def under_qemu64(*args, value=None):
        env = dict(os.environ)
        env.pop(VARIABLE, None)
        if value:
            env[VARIABLE] = value
        return subprocess.run([qemu, "-cpu", "qemu64", DEMTRACE, *args], capture_output=True, text=True,
                              env=env, timeout=600, cwd=SOURCE)
    proc = under_qemu64("--version")
    assert proc.returncode == 0 and proc.stdout.splitlines()[-1] == (
        f"vector clone: sse2 (the widest this CPU runs, of sse2; {VARIABLE}=sse2|avx2|avx512 forces one)"), proc.stdout
    for clone, needs in (("avx2", "x86-64-v3 (AVX2, FMA, BMI2)"), ("avx512", "x86-64-v4 (AVX-512 F, BW, CD, DQ, VL)")):
        proc = under_qemu64("--version", value=clone)
        assert proc.returncode == 2 and proc.stderr.strip() == (
            f"demtrace: {VARIABLE}={clone}: this CPU cannot run the {clone} clone, which needs {needs}; it runs "
            "sse2"), proc.stderr
        report(proc.stderr.strip())
    golden = os.path.join(GOLDEN, "B-shear-collision-mu0.3-e1.db")
    proc = under_qemu64("verify", golden, "--replay")
    assert proc.returncode == 0 and "verified" in proc.stdout, proc.stdout + proc.stderr
    report("qemu64 (SSE2 only): " + proc.stdout.strip().splitlines()[-1][:90] + "...")


if __name__ == "__main__":
    sys.exit(main(globals()))
