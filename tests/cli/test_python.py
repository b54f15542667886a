"""The Python package python/demtrace against the command: every snapshot of
every golden trace decodes to the state `demtrace export` writes at that
step, bit for bit (the CSV's %.17g reads back as the same doubles), and to
the group hashes its steps row records, contacts and their history
included; the KPI series equal the run's own CSV; a damaged snapshot is
refused; a scene and a bisect run from Python. So the snapshot format has
one definition (src/trace/snapshot.h) and this test holds the Python
reader to it."""
import glob
import os
import sqlite3
import sys

import clitest
from clitest import read_csv, run, scene

sys.path.insert(0, os.path.join(clitest.SOURCE, "python"))
import numpy as np  # noqa: E402
import zstandard  # noqa: E402

import demtrace  # noqa: E402
from demtrace import snapshot as snapshot_format  # noqa: E402

GOLDEN = sorted(glob.glob(os.path.join(clitest.SOURCE, "golden", "*.db")))


def bits(a):
    return np.ascontiguousarray(a, dtype="<f8").view("<u8")


BLOCK = 1024  # DT_HASH_BLOCK: particles per id block of the hash (src/trace/canonical.h)


def blocked_hash(xxh3, n, block_bytes):
    """A group's hash, version 2: XXH3-64 of its id blocks' digests in order,
    each digest XXH3-64 of block_bytes(lo, hi)."""
    digests = [xxh3(block_bytes(lo, min(lo + BLOCK, n))) for lo in range(0, n, BLOCK)]
    return xxh3(np.array(digests, dtype="<u8").tobytes())


def array_hash(xxh3, array):
    """px[lo..hi), py[lo..hi), pz[lo..hi) per block, from an (n, 3) array."""
    return blocked_hash(xxh3, len(array), lambda lo, hi: np.ascontiguousarray(array[lo:hi].T).tobytes())


def contacts_hash(xxh3, n, pairs, walls):
    """Per block: its pair records by (i, j), then its wall records (j tagged)."""
    def block(lo, hi):
        return b"".join(r[(r["i"] >= lo) & (r["i"] < hi)].tobytes() for r in (pairs, walls))
    return blocked_hash(xxh3, n, block)


def test_every_golden_snapshot_equals_the_export(tmp):
    checked = 0
    for path in GOLDEN:
        with demtrace.Trace(path) as trace:
            for info in trace.runs():
                for step in trace.snapshot_steps(info["id"]):
                    snap = trace.snapshot(info["id"], step)
                    csv_path = os.path.join(tmp, "state.csv")
                    run("export", path, "--run", str(info["id"]), "--step", str(step), "--output", csv_path)
                    csv = read_csv(csv_path)
                    assert snap.step == step and len(csv["id"]) == info["particle_count"] == len(snap.positions)
                    for name, array, columns in (("positions", snap.positions, ("x", "y", "z")),
                                                 ("velocities", snap.velocities, ("vx", "vy", "vz")),
                                                 ("omega", snap.omega, ("wx", "wy", "wz"))):
                        expected = np.array([csv[c] for c in columns]).T
                        assert np.array_equal(bits(array), bits(expected)), f"{path} step {step}: {name}"
                    checked += 1
    assert checked == 28, checked  # 5 + 5 + 5 + 8 + 5 snapshots in golden/
    clitest.report(f"{checked} snapshots of {len(GOLDEN)} golden traces equal to their export bit for bit")


def test_every_golden_snapshot_hashes_to_its_step(tmp):
    if snapshot_format.xxhash is None:
        clitest.skip("python3-xxhash is not installed (bash scripts/setup.sh installs it)")
    xxh3 = snapshot_format.xxhash.xxh3_64_intdigest
    contacts = 0
    for path in GOLDEN:
        with demtrace.Trace(path) as trace:
            for info in trace.runs():
                hashes = {int(r["step"]): r for r in trace.step_hashes(info["id"])}
                for step in trace.snapshot_steps(info["id"]):
                    snap = trace.snapshot(info["id"], step)
                    assert snap.verified
                    row = hashes[step]
                    # the canonical groups by id blocks: px.. py.. pz.. of each block, ... (src/trace/canonical.h)
                    n = len(snap.positions)
                    for column, array in (("positions_hash", snap.positions), ("velocities_hash", snap.velocities),
                                          ("rotations_hash", snap.omega)):
                        assert array_hash(xxh3, array) == row[column], (path, step, column)
                    walls = snap.wall_contacts.copy()
                    walls["j"] |= snapshot_format.WALL_FLAG
                    assert contacts_hash(xxh3, n, snap.pair_contacts, walls) == row["contacts_hash"], (path, step)
                    contacts += len(snap.pair_contacts) + len(snap.wall_contacts)
                    if info["scene_name"] == "D-drawdown-reduced" and step == 40000:
                        # two blocks, each with contacts; the canonical bytes are the snapshot's as they were
                        assert n > BLOCK and np.any(snap.pair_contacts["i"] >= BLOCK)
                        records = np.concatenate([snap.pair_contacts, walls])
                        assert records.tobytes() == bytes(snap.contact_bytes())
                        assert snap.rolling and not snap.eepa and np.any(records["rolling"] != 0)
    assert contacts > 10000, contacts
    clitest.report(f"positions, velocities, rotations and {contacts} contacts hash to their steps' rows")


def test_identity_hashes_kpis_and_events(tmp):
    trace_path, csv_path = os.path.join(tmp, "c.db"), os.path.join(tmp, "c.csv")
    run("run", scene("C-rolling-slope.json"), "--case", "mu_r0.1", "--set", "duration=0.05", "--perturb", "2000:0:vx",
        "--trace", trace_path, "--csv", csv_path, "--quiet")
    with demtrace.Trace(trace_path) as trace:
        (info,) = trace.runs()
        assert (info["scene_name"], info["case_name"], info["integrator"], info["status"]) == \
            ("C-rolling-slope", "mu_r0.1", "velocity_verlet", "completed"), info
        hashes = trace.step_hashes()
        assert list(hashes["step"]) == list(range(5001)) and hashes["state_hash"].dtype == np.uint64
        db = sqlite3.connect(trace_path)
        (hex_hash,) = db.execute("SELECT printf('%016x', state_hash) FROM steps WHERE step = 4321").fetchone()
        assert f"{int(hashes['state_hash'][4321]):016x}" == hex_hash
        csv = read_csv(csv_path)
        series = trace.kpi_series()
        assert series and set(series) == set(csv) - {"step", "time"}, (sorted(series), sorted(csv))
        for name, (steps, times, values) in series.items():
            # the CSV's time is %.9g; the trace's the double step * time_step
            assert list(steps) == csv["step"] and list(values) == csv[name], name
            assert np.array_equal(times, steps * info["time_step"]), name
            assert np.allclose(times, csv["time"], rtol=1e-9, atol=0), name
        assert [e["kind"] for e in trace.events()] == ["perturbation"] and trace.events()[0]["step"] == 2000
        assert trace.kpi_final() == {}
        try:
            trace.snapshot(1, 1234)
            raise AssertionError("a step without a snapshot was read")
        except demtrace.TraceError as e:
            assert "no snapshot at step 1234" in str(e), e


def test_damaged_snapshots_are_refused(tmp):
    with demtrace.Trace(GOLDEN[0]) as trace:
        raw = bytearray(trace.snapshot(1, 1000).raw)
    cases = [(8, "format version"), (200, "the body is corrupt"), (16, "the header is corrupt")]
    if snapshot_format.xxhash is None:
        cases = cases[:1]
    for offset, message in cases:
        damaged = bytearray(raw)
        damaged[offset] ^= 0x10
        try:
            demtrace.Snapshot(zstandard.ZstdCompressor().compress(bytes(damaged)))
            raise AssertionError(f"a snapshot altered at byte {offset} was read")
        except demtrace.SnapshotError as e:
            assert message in str(e), (offset, e)
    try:
        demtrace.Snapshot(b"not zstd")
        raise AssertionError("a non-zstd blob was read")
    except demtrace.SnapshotError as e:
        assert "not a zstd frame" in str(e), e


def test_run_and_bisect_from_python(tmp):
    base, flipped, again = (os.path.join(tmp, f"{n}.db") for n in ("base", "flipped", "again"))
    options = ("--case", "mu_r0.1", "--set", "duration=0.05")
    demtrace.run_scene(scene("C-rolling-slope.json"), base, *options, demtrace=clitest.DEMTRACE)
    demtrace.run_scene(scene("C-rolling-slope.json"), again, *options, demtrace=clitest.DEMTRACE)
    demtrace.run_scene(scene("C-rolling-slope.json"), flipped, *options, "--perturb", "3000:0:vy",
                       demtrace=clitest.DEMTRACE)
    same = demtrace.bisect(base, again, demtrace=clitest.DEMTRACE)
    assert same.identical and same.status == 0 and same.first_step is None, same.output
    differ = demtrace.bisect(base, flipped, demtrace=clitest.DEMTRACE)
    assert not differ.identical and differ.status == 1 and differ.first_step == 3000, differ.output
    try:
        demtrace.run_scene(scene("nonexistent.json"), base, demtrace=clitest.DEMTRACE)
        raise AssertionError("a missing scene ran")
    except demtrace.CommandError as e:
        assert "exited 2" in str(e), e


if __name__ == "__main__":
    raise SystemExit(clitest.main(globals()))
