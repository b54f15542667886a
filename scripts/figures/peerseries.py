"""A peer code's run beside a trace's: the series `demtrace import --csv`
writes from a LIGGGHTS or LAMMPS dump (step, then particle[K].COLUMN per
atom), turned into the probe names demtrace's own series carry, so that a
figure or the report draws both alike (docs/figures.md, "Peer series").

The dump holds positions, velocities, forces and angular velocities only;
the contact's quantities come from them as scripts/peer/peerlib.py's
comparison takes them: the watched contact is particle 0 with particle 1
(two particles: scenes A, B) or with the plane z = 0 (one particle: scene
C), its overlap from the positions, its normal force -f0.n, the tangential
force the remainder. Scenes A and B have no gravity, so particle 0's force
is the contact's; in scene C the dump's force holds the sphere's weight
too (LIGGGHTS' fix gravity adds m g to it), which is taken out first: m
from the run's scene (density, radius), g at the dump's step from its
gravity schedule, as the deck gives it to LIGGGHTS. Times are step x the
trace run's time step: the peer's deck is the same scene's (`demtrace
deck`), which carries it."""
import math

from .csvfile import CsvError, read_columns

OVERLAP, NORMAL, TANGENTIAL = "contact.overlap_ratio", "contact.normal_force", "contact.tangential_spring"
OMEGA = "particle[0].omega_deg"


def weight(scene, time_step):
    """step -> particle 0's weight m g (N, 3 components) at that step's force
    evaluation, from a run's scene text: its first particle's material and
    radius, the gravity vector or schedule ({"from": s, "g": [...]}, each
    segment from its time on). None when the scene gives no such particle
    (a generated bed) or no gravity."""
    try:
        particle = scene["particles"][0]
        density = scene["materials"][particle["material"]]["density"]
        mass = density * 4.0 / 3.0 * math.pi * particle["radius"] ** 3
        gravity = scene.get("gravity")
    except (KeyError, IndexError, TypeError):
        return None
    if not gravity:
        return None
    schedule = gravity if isinstance(gravity[0], dict) else [{"from": 0.0, "g": gravity}]

    def at(step):
        g, t = [0.0, 0.0, 0.0], step * time_step
        for segment in schedule:
            if t >= segment["from"]:
                g = segment["g"]
        return [mass * c for c in g]
    return at


def probes(columns, pair, weight=None):
    """{probe name: values} of a dump series: the contact's overlap ratio,
    normal and tangential force, every particle's vx, vy, vz and particle
    0's |omega| in deg/s. pair: the contact is particle 0 with particle 1,
    else with the plane z = 0. weight: step -> m g of particle 0, taken out
    of its force (the dump's force includes it), or None."""
    out = {OVERLAP: [], NORMAL: [], TANGENTIAL: [], OMEGA: []}
    for k in range(len(columns["step"])):
        p0 = [columns[f"particle[0].{c}"][k] for c in "xyz"]
        f0 = [columns[f"particle[0].f{c}"][k] for c in "xyz"]
        if weight:
            f0 = [f - w for f, w in zip(f0, weight(columns["step"][k]))]
        r0 = columns["particle[0].radius"][k]
        if pair:
            p1 = [columns[f"particle[1].{c}"][k] for c in "xyz"]
            d = [b - a for a, b in zip(p0, p1)]
            dist = math.sqrt(sum(c * c for c in d))
            n, overlap = [c / dist for c in d], columns["particle[1].radius"][k] + r0 - dist
        else:
            n, overlap = [0.0, 0.0, -1.0], r0 - p0[2]
        touching = overlap > 0
        fn = -sum(a * b for a, b in zip(f0, n)) if touching else 0.0  # repulsive > 0
        ft = [a + fn * b for a, b in zip(f0, n)]
        out[OVERLAP].append(overlap / r0 if touching else 0.0)
        out[NORMAL].append(fn)
        out[TANGENTIAL].append(math.sqrt(sum(c * c for c in ft)) if touching else 0.0)
        w = [columns[f"particle[0].omega{c}"][k] for c in "xyz"]
        out[OMEGA].append(math.degrees(math.sqrt(sum(c * c for c in w))))
    for name in columns:
        if name.startswith("particle[") and name.rsplit(".", 1)[1] in ("vx", "vy", "vz"):
            out[name] = columns[name]
    return out


class PeerSeries:
    """label: the name it is shown by ("LIGGGHTS"); times (s); series: {probe name: values}."""

    def __init__(self, label, path, time_step, pair, weight=None):
        needed = ["step", "particle[0].radius"] + [f"particle[0].{c}" for c in
                                                    ("x", "y", "z", "fx", "fy", "fz", "omegax", "omegay", "omegaz")]
        if pair:
            needed += ["particle[1].radius", "particle[1].x", "particle[1].y", "particle[1].z"]
        try:
            columns = read_columns(path, needed)
        except CsvError as err:
            raise CsvError(f"{err} (--peer {label}: the series demtrace import --csv writes from the peer's "
                           "dump)") from None
        self.label, self.path, self.time_step = label, path, time_step
        self.times = [step * time_step for step in columns["step"]]
        self.series = probes(columns, pair, weight)

    def names(self):
        return list(self.series)


def parse(spec):
    """"LABEL=FILE" -> (label, file); a bare FILE is labelled by its name."""
    label, sep, path = spec.partition("=")
    if not sep:
        label, path = spec.rsplit("/", 1)[-1].rsplit(".", 1)[0], spec
    if not label or not path:
        raise CsvError(f"--peer {spec!r}: expected LABEL=SERIES.csv (demtrace import --csv)")
    return label, path


def load(specs, runs):
    """The peer series of `specs` ("LABEL=FILE") beside `runs`: the first
    run's time step and particle count (2: a pair contact; 1: the plane,
    with the sphere's weight from its scene) apply."""
    if not specs or not runs:  # no run: the figure says so itself
        return []
    first = runs[0]
    pair = first.particle_count == 2
    mg = None if pair else weight(first.scene, first.time_step)
    return [PeerSeries(label, path, first.time_step, pair, mg) for label, path in map(parse, specs)]
