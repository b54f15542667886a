"""demtrace against its peers, LIGGGHTS and LAMMPS (docs/peers.md): decks,
runs, dump import and the one post-processing both codes' curves go
through. Used by scripts/peer/run-peer.py and tests/cli/test_peer.py.
Standard library only; Debian's /usr/bin/python3. The probes of a dump are the
figures package's (scripts/figures/peerseries.py), which draws them too."""
import csv
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from figures import peerseries  # noqa: E402  (the dump's probes: one definition, the figures' too)

PROGRAMS = {"liggghts": ("liggghts", "liggghts"), "lammps": ("lmp", "lammps")}  # code: (program, package)


def ensure_peer(code):
    """Install the Debian package of `code` when its program is missing."""
    program, package = PROGRAMS[code]
    if shutil.which(program):
        return program
    print(f"installing Debian's {package} ...", flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "install", "-y", "-qq", package], check=True, env=env, stdout=subprocess.DEVNULL)
    return program


def demtrace(binary, *args, cwd=None, check=True):
    proc = subprocess.run([binary, *args], cwd=cwd, capture_output=True, text=True)
    if check and proc.returncode != 0:
        raise RuntimeError(f"demtrace {' '.join(args)}: {proc.stderr.strip()}")
    return proc


def run_deck(code, folder, deck="in.deck", timeout=3600):
    """Run a deck in its folder; returns the program's stdout."""
    program = ensure_peer(code)
    proc = subprocess.run(["nice", program, "-in", deck, "-log", "none", "-echo", "none"], cwd=folder,
                          capture_output=True, text=True, timeout=timeout)
    if "Loop time" not in proc.stdout or proc.returncode != 0:
        raise RuntimeError(f"{program} -in {folder}/{deck} failed: {(proc.stdout + proc.stderr)[-1500:]}")
    return proc.stdout


def deck_text(folder):
    """The deck and data file of a folder (None when absent), to tell whether
    an existing dump belongs to the same deck."""
    try:
        return [open(os.path.join(folder, name)).read() for name in ("in.deck", "data.txt")]
    except OSError:
        return None


def last_dump_step(dump):
    """The step of a dump's last snapshot, or None."""
    step, previous = None, ""
    try:
        with open(dump) as f:
            for line in f:
                if previous.startswith("ITEM: TIMESTEP"):
                    step = int(line)
                previous = line
    except (OSError, ValueError):
        return None
    return step


def column_name(header):
    """A CSV column's name without its unit: "time [s]" -> "time" (docs/cli.md)."""
    return header.split(" [", 1)[0]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {column_name(key): [float(r[key]) for r in rows] for key in rows[0]}


# ---- the probes of scenes A, B and C from either code --------------------

def peer_probes(series, kind):
    """The quantities demtrace's probes give, from a dump series (demtrace
    import --csv), by the figures' definition (scripts/figures/peerseries.py):
    the watched contact is particle 0 with particle 1 (A, B) or with the
    plane z = 0 (C)."""
    p = peerseries.probes(series, pair=kind != "C")
    return {"overlap_ratio": p[peerseries.OVERLAP], "normal_force": p[peerseries.NORMAL],
            "tangential_force": p[peerseries.TANGENTIAL], "vx": p["particle[0].vx"], "vy": p["particle[0].vy"],
            "omega_deg": p[peerseries.OMEGA]}


def demtrace_probes(series):
    """The same from demtrace's --csv (the probe names of include/demtrace/probes.h)."""
    n = len(series["step"])
    pick = lambda key: series.get(key, [0.0] * n)  # noqa: E731
    return {"overlap_ratio": pick("contact.overlap_ratio"), "normal_force": pick("contact.normal_force"),
            "tangential_force": pick("contact.tangential_spring"), "vx": pick("particle[0].vx"),
            "vy": pick("particle[0].vy"), "omega_deg": pick("particle[0].omega_deg")}


def metrics(kind, probes, sample_dt):
    """The scene's curve metrics; the same function for both codes."""
    overlap = probes["overlap_ratio"]
    touching = [k for k, o in enumerate(overlap) if o > 0]
    first = end = touching[0] if touching else 0
    while end + 1 < len(overlap) and overlap[end + 1] > 0:
        end += 1
    m = {"peak overlap ratio": max(overlap),
         "contact duration, s (first contact)": (end - first + 1) * sample_dt if touching else 0.0}
    if kind == "A":
        m["peak normal force, N"] = max(probes["normal_force"])
        m["rebound speed, m/s"] = abs(probes["vx"][-1])
    elif kind == "B":
        m["peak normal force, N"] = max(probes["normal_force"])
        m["peak tangential force, N"] = max(probes["tangential_force"])
        m["final vx, m/s"] = probes["vx"][-1]
        m["final vy, m/s"] = probes["vy"][-1]
    else:
        m["final |omega|, deg/s"] = probes["omega_deg"][-1]
        m["peak |omega|, deg/s"] = max(probes["omega_deg"])
        m["final vx, m/s"] = probes["vx"][-1]
    return m


def relative(a, b):
    """(a - b) / |b|, or the absolute difference when b is 0."""
    if b == 0:
        return a - b
    return (a - b) / abs(b)


# ---- draw-down positions --------------------------------------------------

def export_state(binary, trace, step, scratch):
    """A demtrace trace step's state, one row per particle in id order:
    {column name without its unit: text}, from export's exact CSV, written
    to the file `scratch` and removed."""
    demtrace(binary, "export", trace, "--step", str(step), "--output", scratch)
    with open(scratch) as f:
        rows = [{column_name(k): v for k, v in row.items()} for row in csv.DictReader(f)]
    os.remove(scratch)
    return rows


def export_positions(binary, trace, step, out):
    """A demtrace trace step as a positions file (via export's exact CSV)."""
    with open(out, "w") as g:
        g.write("# demtrace positions v1\n# x,y,z,radius in m, one particle per line\n")
        for row in export_state(binary, trace, step, out + ".state.csv"):
            g.write(f"{row['x']},{row['y']},{row['z']},{row['radius']}\n")


def kpis(binary, positions, scene):
    """demtrace kpi --positions: the name value rows, as a dict."""
    proc = demtrace(binary, "kpi", "--positions", positions, "--scene", scene, check=False)
    values = {}
    for line in proc.stdout.splitlines():
        parts = line.split()  # name value [unit]
        if len(parts) >= 3 and "." in parts[0] and parts[2].startswith("["):
            values[parts[0]] = float(parts[1])
    return values
