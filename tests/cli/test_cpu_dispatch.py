"""The state's bits do not depend on which code paths glibc picks for the
CPU: an EEPA bed is run twice, as this CPU runs it and under
GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2,-FMA4 (the paths a CPU without
FMA gets), and every recorded state hash must be equal (docs/determinism.md,
"Math functions of the state").

The bed's exponents are not 1.5, so every contact evaluates x^m and x^chi
on every step, and x^(1/m) on every loading step; its restitution feeds
ln e. A control runs glibc's own pow under both settings: when those agree
(a CPU without FMA, or not glibc) the test can show nothing here, and says
so."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(__file__))
from clitest import first_differing_recorded_step, grain_box, main, report, rows, run  # noqa: E402

NO_FMA = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA,-AVX2,-FMA4"}

EEPA_BED = grain_box("eepa-bed", 0.01, {
    "model": "eepa", "restitution": 0.3, "friction": 0.4,
    "eepa": {"pull_off_force": -0.0005, "plasticity_ratio": 0.2, "loading_exponent": 1.7,
             "adhesion_exponent": 1.6, "surface_energy": 2.0, "tangential_stiffness_factor": 0.4}})

# glibc's pow over 20,000 arguments like the engine's; about 1 in 1,400
# results differs between the FMA and the non-FMA paths.
CONTROL = ("import math\n"
           "print(hash(tuple(math.pow(1e-12 * 1.0013 ** k, 1 / 1.5) for k in range(20000))))")


def libm_follows_the_tunable():
    def control(env):
        return subprocess.run([sys.executable, "-c", CONTROL], env=dict(os.environ, **env), check=True,
                              capture_output=True, text=True).stdout
    return control({}) != control(NO_FMA)


def test_state_hashes_equal_with_and_without_fma_paths(tmp):
    bed = os.path.join(tmp, "bed.json")
    with open(bed, "w") as f:
        json.dump(EEPA_BED, f)
    plain, no_fma = os.path.join(tmp, "plain.db"), os.path.join(tmp, "no-fma.db")
    run("run", bed, "--trace", plain, "--quiet")
    run("run", bed, "--trace", no_fma, "--quiet", env=NO_FMA)
    steps = rows(plain, "SELECT count(*) FROM steps")[0][0]
    assert steps == rows(no_fma, "SELECT count(*) FROM steps")[0][0] == 2001, steps
    contacts = rows(plain, "SELECT max(value) FROM kpi_series WHERE name = 'contact_count'")[0][0]
    assert contacts and contacts > 100, f"the bed has {contacts} contacts: it exercises no EEPA"
    differs = first_differing_recorded_step(plain, no_fma)
    assert differs is None, f"the state hashes part at step {differs} under {NO_FMA['GLIBC_TUNABLES']}"
    if libm_follows_the_tunable():
        report(f"{steps} state hashes equal with and without glibc's FMA paths (up to {contacts:.0f} contacts); "
               "glibc's own pow differs between them here")
    else:
        report(f"{steps} state hashes equal, but glibc's own pow gives the same bits under both settings here "
               "(no FMA on this CPU, or not glibc): the test shows nothing on this machine")


if __name__ == "__main__":
    sys.exit(main(globals()))
