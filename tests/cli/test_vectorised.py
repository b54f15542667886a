"""The release build's contact law is a vector loop (src/engine/contact_batch.c).

No other test can see it: a scalar law gives the same bits and costs 1.35x
the instructions per step (docs/performance.md, Performance II), which is
what one plain `static inline` helper of the law did, unnoticed, until this
test. The AVX2 clone of every batch law without EEPA must use 256-bit
registers (ymm) and its AVX-512 clone 512-bit ones (zmm); a clone the
linker folded into its identical twin is a jump and is not counted. A
build that is not a GCC release build, or not on x86-64 (where
common/vector_clones.h makes no clones), has nothing to check: it says so
and passes. EEPA's law stays scalar by design (docs/engine.md)."""
import re
import shutil
import subprocess
import sys

import clitest

# the clones common/vector_clones.h makes of the laws (one per combination
# HLR of the three convention rules): NAME_avx2 and NAME_avx512 (gcc may
# add ".constprop.N" when it specialises them)
LAW = re.compile(r"^[0-9a-f]+ <(law_[01]{3}_hertz(?:_rolling)?_avx(?:2|512))(?:\.constprop\.\d+)?>:$")


def test_batch_laws_are_vector_loops(tmp):
    _, version, _ = clitest.run("--version")
    if "release" not in version or "gcc" not in version:
        print(f"  not a GCC release build ({version.splitlines()[-1]}): no clones to check")
        return
    if not shutil.which("objdump"):
        clitest.skip("objdump is not installed (binutils)")
    listing = subprocess.run(["objdump", "-d", "--no-show-raw-insn", clitest.DEMTRACE], capture_output=True,
                             text=True, check=True).stdout
    counts, current = {}, None  # name: [instructions, ymm, zmm]
    for line in listing.splitlines():
        found = LAW.match(line)
        if found:
            current = found[1]
            counts[current] = [0, 0, 0]
        elif not line.strip():
            current = None
        elif current and re.match(r"\s+[0-9a-f]+:", line):
            counts[current][0] += 1
            counts[current][1] += "%ymm" in line
            counts[current][2] += "%zmm" in line
    if not counts and "x86_64" not in subprocess.run(["uname", "-m"], capture_output=True, text=True).stdout:
        print("  not x86-64: no clones to check")
        return
    assert any(name.endswith("avx2") for name in counts), f"no AVX2 clone of a batch law among {sorted(counts)}"
    scalar = []
    for name, (instructions, ymm, zmm) in sorted(counts.items()):
        print(f"  {name}: {instructions} instructions, {ymm} on ymm, {zmm} on zmm")
        # the linker folds identical clones: one is then a jump to its twin
        if instructions > 4 and (ymm if name.endswith("avx2") else zmm) == 0:
            scalar.append(name)
    assert not scalar, f"batch laws compiled to scalar code: {scalar}"

if __name__ == "__main__":
    sys.exit(clitest.main(globals()))
