"""MPI runs (src/parallel/, docs/scaling.md): the same scene under mpirun on
1, 2, 3 and 4 ranks (and 2 ranks x 2 threads) has the serial run's state
hash at every step and its statistics (neighbour builds, clamps, Coulomb
slides, the bytes of its snapshots), on the reduced draw-down while it pours (contacts,
walls, particles crossing slabs, slabs moving with the counts), in its flow
after the slides open (resumed from the golden's snapshot at 0.8 s) and on
an EEPA bed; a run written on 3 ranks resumes on 2 with the same bits; a
rank killed mid-run leaves a trace that resumes, bit-identical. The steps
whose outputs need only the state hash move only the hash blocks' digests
to rank 0 (and the pieces of the blocks a slab boundary cuts to the rank
that digests them), with the serial bits whether the blocks are cut into
interleaved ids, held whole, or scattered. Skips with a line saying so
when the build has no MPI or mpirun is missing."""
import json
import os
import random
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import clitest  # noqa: E402
from clitest import DEMTRACE, SOURCE, grain_box, main, report, rows, run, scene  # noqa: E402

sys.path.insert(0, os.path.join(SOURCE, "scripts"))
from killed_copy import killed_copy  # noqa: E402

# Open MPI refuses root without these; --oversubscribe: more ranks than the
# machine's cores (the tests run 4 on 2)
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}
STEPS = 5000  # of the reduced draw-down's pour: 0.1 s, up to ~500 contacts, a rebuild (exchange) every ~100 steps
EEPA_BED = grain_box("eepa-bed", 0.01, {
    "model": "eepa", "restitution": 0.3, "friction": 0.4,
    "eepa": {"pull_off_force": -0.0005, "plasticity_ratio": 0.2, "loading_exponent": 1.7,
             "adhesion_exponent": 1.6, "surface_energy": 2.0, "tangential_stiffness_factor": 0.4}})


def need_mpi():
    _, out, _ = run("--version")
    if "mpi: built in" not in out:
        clitest.skip("this build has no MPI (meson found no MPI for C: bash scripts/setup.sh installs "
                     "libopenmpi-dev, then meson setup --reconfigure)")
    if not shutil.which("mpirun"):
        clitest.skip("mpirun is not installed (openmpi-bin)")


def mpirun(ranks, *args, check=True):
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks), DEMTRACE, *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=dict(os.environ, **MPI_ENV))
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()[-2000:]}")
    return proc


def hashes(path):
    return rows(path, "SELECT step, state_hash, positions_hash, velocities_hash, rotations_hash, walls_hash,"
                      " contacts_hash FROM steps ORDER BY step")


def assert_same_hashes(serial, other, what):
    a, b = hashes(serial), hashes(other)
    assert len(a) == len(b) and len(a) > 1, f"{what}: {len(b)} steps rows, the serial run has {len(a)}"
    for x, y in zip(a, b):
        if x != y:
            groups = [g for g, u, v in zip(("state", "positions", "velocities", "rotations", "walls", "contacts"),
                                           x[1:], y[1:]) if u != v]
            raise AssertionError(f"{what}: step {x[0]} differs from the serial run ({', '.join(groups)})")
    return len(a)


def stats(path, snapshots=True):
    """The run's counters, not its wall time; without the bytes of snapshots
    written, which a resumed run counts from its resumption."""
    return rows(path, "SELECT name, value FROM stats WHERE name != 'wall_milliseconds' AND "
                "(?1 OR name != 'snapshot_bytes_written') ORDER BY name", snapshots)


def drawdown_args(trace, steps=STEPS, *extra):
    """The reduced draw-down shortened to `steps` steps of 2e-5 s."""
    return ("run", scene("D-drawdown-reduced.json"), "--set", f"duration={steps * 2e-5!r}", "--hash-stride", "1",
            "--trace", trace, "--quiet", *extra)


def test_drawdown_pour_on_1_to_4_ranks_equals_serial(tmp):
    need_mpi()
    serial = os.path.join(tmp, "serial.db")
    run(*drawdown_args(serial))
    contacts = rows(serial, "SELECT max(value) FROM kpi_series WHERE name = 'contact_count'")[0][0]
    assert contacts and contacts > 200, contacts
    checked = []
    for ranks, threads in ((1, 1), (2, 1), (3, 1), (4, 1), (2, 2)):
        trace = os.path.join(tmp, f"r{ranks}t{threads}.db")
        proc = mpirun(ranks, *drawdown_args(trace, STEPS, "--threads", str(threads)))
        n = assert_same_hashes(serial, trace, f"{ranks} ranks x {threads} threads")
        assert stats(trace) == stats(serial), (ranks, threads, stats(trace), stats(serial))
        events = rows(trace, "SELECT kind, message FROM events WHERE kind LIKE 'parallel%' ORDER BY id")
        assert [k for k, _ in events] == ["parallel", "parallel_volume"], (events, proc.stderr)
        assert f"{ranks} MPI ranks x {threads} threads" in events[0][1], events
        info = run("info", trace)[1]
        shown = f"{ranks} MPI rank{'s' if ranks > 1 else ''} x {threads} thread{'s' if threads > 1 else ''}, "
        assert shown in info, info
        assert re.search(r"\n  wall time \d+\.\d s\n", info), info  # rank 0's writer records it
        checked.append(f"{ranks}x{threads}")
        if ranks == 4:
            volume = events[1][1]
    report(f"{n} steps of the draw-down's pour (up to {contacts:.0f} contacts) equal to the serial run's hashes "
           f"and statistics {dict(stats(serial))} on {', '.join(checked)} ranks x threads; {volume}")


def test_eepa_bed_on_2_and_3_ranks_equals_serial(tmp):
    need_mpi()
    bed = os.path.join(tmp, "eepa.json")
    with open(bed, "w") as f:
        json.dump(EEPA_BED, f)
    serial = os.path.join(tmp, "serial.db")
    run("run", bed, "--trace", serial, "--quiet")
    contacts = rows(serial, "SELECT max(value) FROM kpi_series WHERE name = 'contact_count'")[0][0]
    assert contacts and contacts > 100, f"the bed has {contacts} contacts: it exercises no EEPA"
    for ranks in (2, 3):
        trace = os.path.join(tmp, f"r{ranks}.db")
        mpirun(ranks, "run", bed, "--trace", trace, "--quiet")
        n = assert_same_hashes(serial, trace, f"EEPA bed on {ranks} ranks")
        assert stats(trace) == stats(serial), (ranks, stats(trace), stats(serial))
    report(f"{n} steps of a 700-grain EEPA bed (up to {contacts:.0f} contacts) equal on 2 and 3 ranks, and the "
           f"statistics {dict(stats(serial))}")


VOLUME = re.compile(r"([\d.]+) kB a step gathered to rank 0 for the outputs: the whole state after (\d+) steps "
                    r"\(([\d.]+) kB each\); after (\d+) hashed on the ranks, the digests and the cut blocks' pieces "
                    r"it holds \(([\d.]+) kB each\); ([\d.]+) of the (\d+) hash blocks cut by a rank boundary")


def gathered(trace):
    """The run's parallel_volume event, read: kB a step to rank 0, whole-state
    steps, kB each, hashed-only steps, kB each, blocks cut, blocks."""
    (message,), = rows(trace, "SELECT message FROM events WHERE kind = 'parallel_volume'")
    m = VOLUME.search(message)
    assert m, message
    a_step, gathers, whole_kb, hashed, hashed_kb, cut, blocks = m.groups()
    return dict(a_step=float(a_step), gathers=int(gathers), whole_kb=float(whole_kb), hashed=int(hashed),
                hashed_kb=float(hashed_kb), cut=float(cut), blocks=int(blocks), message=message)


def test_hash_only_steps_move_digests_with_the_serial_bits(tmp):
    need_mpi()
    steps, kpi_every, validity_every, snapshot_every = 2000, 70, 50, 300
    with open(scene("D-drawdown-reduced.json")) as f:
        drawdown = json.load(f)
    drawdown["validity"] = {"every": validity_every}
    drawdown["output"]["kpi_every"] = kpi_every
    path = os.path.join(tmp, "drawdown.json")
    with open(path, "w") as f:
        json.dump(drawdown, f)
    args = ("run", path, "--set", f"duration={steps * 2e-5!r}", "--hash-stride", "1", "--snapshot-every",
            str(snapshot_every), "--quiet", "--trace")
    serial = os.path.join(tmp, "serial.db")
    run(*args, serial)
    trace = os.path.join(tmp, "r2.db")
    mpirun(2, *args, trace)
    n = assert_same_hashes(serial, trace, "2 ranks, most steps hashed on the ranks")
    kpis = "SELECT step, name, value FROM kpi_series ORDER BY step, name"
    assert rows(trace, kpis) == rows(serial, kpis), "the KPI samples differ from the serial run's"
    snapshots = "SELECT step FROM snapshots ORDER BY step"
    assert rows(trace, snapshots) == rows(serial, snapshots)
    # the snapshot at 900 is the gathered state of a step no validity check or KPI reads
    _, out, _ = run("replay", trace, "--from", "900", "--to", "1200")
    assert "301 hashes verified" in out, out
    v = gathered(trace)
    needing = sum(1 for s in range(1, steps + 1)
                  if s % kpi_every == 0 or s % validity_every == 0 or s % snapshot_every == 0 or s == steps)
    assert v["gathers"] == needing and v["hashed"] == steps - needing, (needing, v["message"])
    # the reduced draw-down's ids are generated layer by layer, so both of its
    # blocks span the bed's width and the slab boundary cuts them
    assert v["blocks"] == 2 and v["cut"] == 2.0, v["message"]
    # rank 0 receives the digests of the block rank 1 holds: 2 x 4 x 8 bytes
    assert v["hashed_kb"] <= 0.07, v["message"]
    assert v["a_step"] < 0.1 * v["whole_kb"], v["message"]
    report(f"{n} hashes, the KPI samples and snapshots of the serial run on 2 ranks; the whole state gathered after "
           f"{v['gathers']} of {steps} steps ({v['whole_kb']:.1f} kB each), {v['hashed_kb']:.2f} kB after the "
           f"others: {v['a_step']:.1f} kB a step to rank 0")


def lattice_bed(name, order):
    """3,000 spheres of 1 mm on a jittered lattice 30 cm long in x, flying
    at random into each other and onto the floor of a long box; `order`
    numbers them: "x" by x (the id blocks are slices of the bed along x),
    "scattered" at random (every block spans the bed)."""
    rng = random.Random(7)
    particles = []
    for i in range(150):
        for j in range(5):
            for k in range(4):
                position = [0.002 + 0.0022 * i + rng.uniform(-1e-4, 1e-4), 0.002 + 0.0022 * j,
                            0.0012 + 0.0022 * k + rng.uniform(-1e-4, 1e-4)]
                velocity = [rng.uniform(-0.5, 0.5) for _ in range(3)]
                particles.append({"material": "grain", "radius": 0.001, "position": position, "velocity": velocity})
    if order == "scattered":
        rng.shuffle(particles)
    return {
        "name": name, "time_step": 5e-6, "duration": 0.005, "seed": 5, "integrator": "velocity_verlet",
        "gravity": [0, 0, -9.81],
        "materials": {"grain": {"shear_modulus": 1e7, "poisson": 0.25, "density": 2500}},
        "interactions": [{"materials": ["grain", "grain"], "model": "hertz_mindlin", "restitution": 0.3,
                          "friction": 0.4, "rolling_friction": 0.05}],
        "particles": particles,
        "walls": [{"name": n, "type": "plane", "point": p, "normal": v} for n, p, v in (
            ("floor", [0, 0, 0], [0, 0, 1]), ("x0", [0, 0, 0], [1, 0, 0]), ("x1", [0.333, 0, 0], [-1, 0, 0]),
            ("y0", [0, 0, 0], [0, 1, 0]), ("y1", [0, 0.0122, 0], [0, -1, 0]))],
        "output": {"kpi_every": 100, "kpis": ["contact_count"]},
    }


def test_blocks_whole_cut_and_scattered_equal_serial(tmp):
    need_mpi()
    found = []
    # ids by x: the slab boundaries at 1/2 (2 ranks) cut block 1 of [0, 1024),
    # [1024, 2048), [2048, 3000), those at 1/3 and 2/3 (3 ranks) blocks 0 and
    # 1; scattered ids: every boundary cuts every block
    for order, ranks, cut in (("x", 2, 1.0), ("x", 3, 2.0), ("scattered", 2, 3.0)):
        bed = os.path.join(tmp, f"{order}.json")
        with open(bed, "w") as f:
            json.dump(lattice_bed(f"lattice-{order}", order), f)
        serial = os.path.join(tmp, f"{order}-serial.db")
        if not os.path.exists(serial):
            run("run", bed, "--trace", serial, "--quiet")
            contacts = rows(serial, "SELECT max(value) FROM kpi_series WHERE name = 'contact_count'")[0][0]
            assert contacts > 300, f"{order}: {contacts} contacts"
        trace = os.path.join(tmp, f"{order}-r{ranks}.db")
        mpirun(ranks, "run", bed, "--trace", trace, "--quiet")
        assert_same_hashes(serial, trace, f"ids ordered {order} on {ranks} ranks")
        v = gathered(trace)
        assert v["blocks"] == 3 and v["cut"] == cut, v["message"]
        found.append(f"{order} on {ranks} ranks: {v['cut']:g} of 3 blocks cut")
    report(f"3,000 spheres, every step's hash the serial run's with ids {'; '.join(found)}")


def test_drawdown_flow_resumed_from_the_golden_on_3_ranks(tmp):
    need_mpi()
    golden = os.path.join(SOURCE, "golden", "D-drawdown-reduced.db")
    trace = os.path.join(tmp, "flow.db")
    # 0.8 s: the slides half open, the bed flowing into the lower compartment; 1000 steps on
    killed_copy(golden, trace, 40000, duration=0.82)
    mpirun(3, "resume", trace, "--quiet")
    theirs = dict(rows(golden, "SELECT step, state_hash FROM steps WHERE step BETWEEN 40000 AND 41000"))
    ours = dict(rows(trace, "SELECT step, state_hash FROM steps WHERE step BETWEEN 40000 AND 41000"))
    assert len(ours) == len(theirs) == 101, (len(ours), len(theirs))
    differ = [s for s in sorted(theirs) if theirs[s] != ours[s]]
    assert not differ, f"the flow on 3 ranks parts from the golden at step {differ[0]}"
    report("the flowing draw-down (0.8 s, slides opening) resumed on 3 ranks from the golden's snapshot: "
           f"{len(ours)} recorded hashes equal to the golden's")


def test_restart_written_on_3_ranks_resumes_on_2(tmp):
    need_mpi()
    serial = os.path.join(tmp, "serial.db")
    run(*drawdown_args(serial, STEPS, "--snapshot-every", "1000"))
    three = os.path.join(tmp, "three.db")
    mpirun(3, *drawdown_args(three, STEPS, "--snapshot-every", "1000"))
    resumed = os.path.join(tmp, "resumed.db")
    killed_copy(three, resumed, 2000)
    assert rows(resumed, "SELECT max(step) FROM snapshots")[0][0] == 2000
    proc = mpirun(2, "resume", resumed, "--quiet")
    assert "resumed from the snapshot at step 2000" in proc.stdout, proc.stdout
    n = assert_same_hashes(serial, resumed, "written on 3 ranks, resumed on 2 from step 2000")
    # a resumed run's neighbour lists are built at its snapshot, and it
    # rebuilds on its own schedule: its statistics are a serial resume's
    serial_resumed = os.path.join(tmp, "serial-resumed.db")
    killed_copy(serial, serial_resumed, 2000)
    run("resume", serial_resumed, "--quiet")
    assert stats(resumed, False) == stats(serial_resumed, False), (stats(resumed, False), stats(serial_resumed, False))
    report(f"a run written on 3 ranks, resumed on 2 from its snapshot at step 2000: all {n} hashes the serial run's")


def demtrace_children(parent):
    """The pids of the demtrace processes mpirun started."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmdline = f.read().split(b"\0")
        except OSError:
            continue
        if int(fields[1]) == parent and cmdline and cmdline[0].endswith(b"demtrace"):
            found.append(int(pid))
    return sorted(found)


def test_killed_rank_leaves_a_trace_that_resumes_bit_identically(tmp):
    need_mpi()
    steps = 8000
    serial = os.path.join(tmp, "serial.db")
    run(*drawdown_args(serial, steps, "--snapshot-every", "1000"))
    trace = os.path.join(tmp, "killed.db")
    cmd = ["mpirun", "--oversubscribe", "-np", "3", DEMTRACE, *drawdown_args(trace, steps, "--snapshot-every", "1000")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ, **MPI_ENV))
    killed = None
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.2)
        if not os.path.exists(trace):
            continue  # not created yet (connecting would create it)
        try:
            db = sqlite3.connect(f"file:{trace}?mode=ro", uri=True)
            snapshots = db.execute("SELECT count(*) FROM snapshots WHERE step >= 2000").fetchone()[0]
            db.close()
        except sqlite3.Error:
            continue  # being written
        if snapshots:
            children = demtrace_children(proc.pid)
            if len(children) == 3:
                killed = children[-1]
                os.kill(killed, signal.SIGKILL)
                break
    out, err = proc.communicate(timeout=120)
    assert killed, f"no rank to kill: mpirun exited {proc.returncode}: {err[-2000:]}"
    assert proc.returncode != 0, "mpirun completed although a rank was killed"
    assert "signal 9" in err or "killed" in err.lower(), err[-2000:]
    status, = rows(trace, "SELECT status FROM runs")[0]
    last = rows(trace, "SELECT max(step) FROM snapshots")[0][0]
    assert status == "running" and last >= 2000 and last < steps, (status, last)
    resumed = mpirun(2, "resume", trace, "--quiet")
    assert f"resumed from the snapshot at step {last}" in resumed.stdout, resumed.stdout
    n = assert_same_hashes(serial, trace, f"killed on 3 ranks, resumed on 2 from step {last}")
    first_line = next((l for l in err.splitlines() if "signal" in l or "killed" in l.lower()), "")
    report(f"rank pid {killed} of 3 killed after the snapshot at step {last} (mpirun: \"{first_line.strip()}\"); "
           f"resumed on 2 ranks: all {n} hashes the serial run's")


if __name__ == "__main__":
    sys.exit(main(globals()))
