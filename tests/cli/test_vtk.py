"""demtrace export --vtk / --vtk-series: the binary, zlib-compressed XML
VTK files open in VTK's own readers (Debian's python3-vtk9, the readers
ParaView uses) and hold the state of the CSV export of the same step bit
for bit, the forces the trace's snapshot recorded (decoded by the Python
package), speed and material; walls are polygons where the scene puts them;
the contact network is a line per contact of the trace's snapshot, whose
forces, added up in the engine's order with m g, are the particles' force
arrays bit for bit; a series is three collections, particles.pvd,
walls.pvd and contacts.pvd."""
import json
import os
import sys
import xml.etree.ElementTree as ET

import clitest
from clitest import near, read_csv, run, scene

sys.path.insert(0, os.path.join(clitest.SOURCE, "python"))
import numpy as np  # noqa: E402

import demtrace  # noqa: E402

try:
    import vtkmodules.vtkIOXML as vtk_xml
    from vtkmodules.util.numpy_support import vtk_to_numpy
except ImportError:
    vtk_xml = None

GOLDEN_D = os.path.join(clitest.SOURCE, "golden", "D-drawdown-reduced.db")


def read(path):
    """A .vtu or .vtp read by VTK's reader: {"points": (n, 3), "point": {name:
    array}, "cell": {...}, "field": {...}, "cells": connectivity, "offsets": offsets}."""
    if vtk_xml is None:
        clitest.skip("python3-vtk9 is not installed (bash scripts/setup.sh installs it)")
    reader = (vtk_xml.vtkXMLUnstructuredGridReader if path.endswith(".vtu") else vtk_xml.vtkXMLPolyDataReader)()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    assert reader.GetErrorCode() == 0 and data.GetNumberOfPoints() >= 0, path

    def arrays(attributes):
        return {attributes.GetArrayName(k): vtk_to_numpy(attributes.GetAbstractArray(k))
                for k in range(attributes.GetNumberOfArrays())}

    cells = data.GetCells() if path.endswith(".vtu") else data.GetLines() if data.GetNumberOfLines() else \
        data.GetPolys()
    return {"points": vtk_to_numpy(data.GetPoints().GetData()) if data.GetNumberOfPoints() else np.zeros((0, 3)),
            "point": arrays(data.GetPointData()), "cell": arrays(data.GetCellData()),
            "field": arrays(data.GetFieldData()),
            "cells": vtk_to_numpy(cells.GetConnectivityArray()), "offsets": vtk_to_numpy(cells.GetOffsetsArray())}


def bits(a):
    return np.ascontiguousarray(a, dtype="<f8").view("<u8")


def columns(csv, names):
    return np.array([csv[c] for c in names]).T


def assert_same_as_csv(vtu, csv_path):
    csv = read_csv(csv_path)
    data = read(vtu)
    n = len(csv["id"])
    assert len(data["points"]) == n and list(data["offsets"]) == list(range(n + 1)), vtu
    point = data["point"]
    assert list(point["id"]) == csv["id"]
    assert np.array_equal(bits(point["radius"]), bits(csv["radius"]))
    assert np.array_equal(bits(data["points"]), bits(columns(csv, "xyz"))), f"{vtu}: position"
    for name, names in (("velocity", ("vx", "vy", "vz")), ("angular_velocity", ("wx", "wy", "wz"))):
        assert np.array_equal(bits(point[name]), bits(columns(csv, names))), f"{vtu}: {name} differs from {csv_path}"
    v = columns(csv, ("vx", "vy", "vz"))
    speed = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])
    assert np.array_equal(bits(point["speed"]), bits(speed)), vtu
    return data


def test_one_step_equals_csv_and_counts_contacts(tmp):
    trace = os.path.join(tmp, "c.db")
    run("run", scene("C-rolling-slope.json"), "--case", "mu_r0.1", "--set", "duration=0.35", "--trace", trace,
        "--quiet")
    # step 0: the sphere is 17.5 mm above the plane, no contact; at 0.35 s it
    # rolls on it: one contact
    for step, contacts in ((0, 0), (35000, 1)):
        vtu, csv_path = os.path.join(tmp, f"c{step}.vtu"), os.path.join(tmp, f"c{step}.csv")
        _, out, _ = run("export", trace, "--step", str(step), "--vtk", vtu)
        assert out.strip() == (f"{vtu}: 1 particles at step {step} (t = {step * 1e-5:.9g} s); walls in "
                               f"{os.path.join(tmp, f'c{step}-walls.vtp')}; {contacts} contacts in "
                               f"{os.path.join(tmp, f'c{step}-contacts.vtp')}"), out
        run("export", trace, "--step", str(step), "--output", csv_path)
        data = assert_same_as_csv(vtu, csv_path)
        assert list(data["point"]["contact_count"]) == [contacts], data["point"]["contact_count"]
        assert list(data["field"]["TimeValue"]) == [step * 1e-5] and list(data["field"]["step"]) == [step]
    # the plane z = 0 as one square in z = 0, centred under the sphere
    walls = read(os.path.join(tmp, "c35000-walls.vtp"))
    corners = walls["points"]
    assert corners.shape == (4, 3) and list(walls["offsets"]) == [0, 4], walls
    assert np.all(corners[:, 2] == 0.0), corners
    x = read_csv(os.path.join(tmp, "c35000.csv"))["x"][0]
    near(corners[:, 0].mean(), x, 1e-9, "square centre x")
    assert list(walls["cell"]["infinite_plane"]) == [1] and list(walls["cell"]["wall"]) == [0]
    # the one contact: a line from the centre to the plane under it, pressed
    # by the normal part of m g (rolling: no bounce left at 0.35 s)
    network = read(os.path.join(tmp, "c35000-contacts.vtp"))
    sphere = read(os.path.join(tmp, "c35000.vtu"))
    cell = network["cell"]
    assert list(network["cells"]) == [0, 1] and list(network["offsets"]) == [0, 2], network
    assert (list(cell["particle"]), list(cell["partner"]), list(cell["wall"])) == ([0], [-1], [0]), cell
    centre, point = network["points"]
    assert np.array_equal(bits(centre), bits(sphere["points"][0])), (centre, sphere["points"])
    assert abs(point[2]) <= 1e-15 and point[0] == centre[0] and point[1] == centre[1], (point, centre)
    assert list(cell["normal"][0]) == [0.0, 0.0, -1.0], cell["normal"]
    mass, g_n = sphere["point"]["mass"][0], 9.66096405704976
    near(cell["normal_force"][0], mass * g_n, 1e-3 * mass * g_n, "normal force")
    near(cell["overlap"][0], 0.005 - centre[2], 1e-12, "overlap")
    # it holds the sphere against gravity along the slope too: the contact's
    # force and m g are the particle's force, to the bit
    g = (1.7034886229125867, 0.0, -9.66096405704976)
    for c in range(3):
        assert mass * g[c] + cell["force"][0][c] == sphere["point"]["force"][0][c], (c, cell["force"])
    near(cell["tangential_force"][0], float(np.hypot(cell["force"][0][0], cell["force"][0][1])), 1e-9,
         "tangential force")


def test_drawdown_walls_are_the_open_slides(tmp):
    vtu = os.path.join(tmp, "d.vtu")
    _, out, _ = run("export", GOLDEN_D, "--step", "40000", "--vtk", vtu, "--no-contacts")
    assert out.strip().endswith(f"walls in {os.path.join(tmp, 'd-walls.vtp')}"), out
    assert not os.path.exists(os.path.join(tmp, "d-contacts.vtp"))
    walls = read(os.path.join(tmp, "d-walls.vtp"))
    assert list(walls["offsets"]) == [4 * k for k in range(8)], walls["offsets"]
    quads = walls["points"].reshape(7, 4, 3)
    floor = [q for q in quads if np.all(q[:, 2] == 0.5)]
    # t = 0.8 s, after the slides opened (0.5 s to 0.75 s) by 0.05 m each:
    # the left one spans x = 0.075 -/+ 0.125, the right one 0.425 -/+ 0.125
    spans = sorted((q[:, 0].min(), q[:, 0].max()) for q in floor)
    assert len(spans) == 2, spans
    for (lo, hi), (want_lo, want_hi) in zip(spans, [(-0.05, 0.2), (0.3, 0.55)]):
        near(lo, want_lo, 1e-12, "slide low x")
        near(hi, want_hi, 1e-12, "slide high x")
    data = read(vtu)["point"]
    assert len(data["radius"]) == 1750 and max(data["contact_count"]) > 0


def test_forces_and_material_are_the_recorded_state(tmp):
    """At each snapshot step the force array is the snapshot's recorded
    force (the Python package's decoding: the last force evaluation, gravity
    included) and every sphere carries the material its generator names."""
    with demtrace.Trace(GOLDEN_D) as trace:
        info = trace.run()
        materials = list(json.loads(info["scene_text"])["materials"])
        generated = json.loads(info["scene_text"])["particles"]["generate"]["material"]
        for step in trace.snapshot_steps():
            vtu, csv_path = os.path.join(tmp, f"d{step}.vtu"), os.path.join(tmp, f"d{step}.csv")
            # without the network each state is the snapshot restored
            run("export", GOLDEN_D, "--step", str(step), "--vtk", vtu, "--no-contacts")
            run("export", GOLDEN_D, "--step", str(step), "--output", csv_path)
            data = assert_same_as_csv(vtu, csv_path)
            snap = trace.snapshot(1, step)
            assert np.array_equal(bits(data["point"]["force"]), bits(snap.forces)), f"step {step}: force"
            assert set(data["point"]["material"]) == {materials.index(generated)}, data["point"]["material"]
    assert np.any(snap.forces != 0)


def canonical_sums(n, mass, g, network):
    """Each particle's force as the engine sums it (src/engine/forces.c): m g,
    then its particle contacts by increasing partner id (a pair (i, j) adds
    its force to i, its negation to j), then its wall contacts by wall
    index; in Python floats, the same IEEE double additions."""
    cell = network["cell"]
    terms = [[] for _ in range(n)]  # (partner key, force on this particle)
    for k in range(len(cell["particle"])):
        i, j, wall, f = int(cell["particle"][k]), int(cell["partner"][k]), int(cell["wall"][k]), cell["force"][k]
        if wall >= 0:
            terms[i].append(((1, wall), [float(x) for x in f]))
        else:
            terms[i].append(((0, j), [float(x) for x in f]))
            terms[j].append(((0, i), [-float(x) for x in f]))
    sums = np.empty((n, 3))
    for p in range(n):
        s = [float(mass[p]) * g[c] for c in range(3)]
        for _, f in sorted(terms[p], key=lambda t: t[0]):
            s = [s[c] + f[c] for c in range(3)]
        sums[p] = s
    return sums


def test_contact_network_is_the_engines(tmp):
    """The golden draw-down at 0.8 s (the slides open, the bed flowing) and
    at step 0: a line per live contact of the trace's snapshot, in its order;
    every file compressed binary; overlaps and elastic forces positive (Hertz:
    no adhesion); and the contacts' forces, added in the engine's order to
    m g, give every particle's force array to the bit: the forces are the
    ones the step summed."""
    with demtrace.Trace(GOLDEN_D) as trace:
        text = json.loads(trace.run()["scene_text"])
        g = [float(x) for x in text["gravity"]]
        for step in (40000, 0):
            vtu = os.path.join(tmp, f"d{step}.vtu")
            network_path = os.path.join(tmp, f"d{step}-contacts.vtp")
            _, out, _ = run("export", GOLDEN_D, "--step", str(step), "--vtk", vtu)
            snap = trace.snapshot(1, step)
            pairs, walls = snap.pair_contacts, snap.wall_contacts
            assert out.strip().endswith(f"; {len(pairs) + len(walls)} contacts in {network_path}"), out
            for path in (vtu, os.path.join(tmp, f"d{step}-walls.vtp"), network_path):
                root = ET.parse(path).getroot()  # well-formed XML: the data is inline base64
                assert (root.get("compressor"), root.get("header_type")) == ("vtkZLibDataCompressor", "UInt64")
                formats = {a.get("Name"): a.get("format") for a in root.iter("DataArray")}
                assert formats.pop("TimeValue") == formats.pop("step") == "ascii"
                assert set(formats.values()) == {"binary"}, formats
            particles, network = read(vtu), read(network_path)
            cell, n = network["cell"], len(particles["points"])
            # the state stepped to is the snapshot's, forces included
            assert np.array_equal(bits(particles["points"]), bits(snap.positions)), step
            assert np.array_equal(bits(particles["point"]["force"]), bits(snap.forces)), step
            # one line per live contact, pairs then walls, in the snapshot's order
            m, p = len(cell["particle"]), len(pairs)
            assert m == len(pairs) + len(walls), (m, len(pairs), len(walls))
            assert np.array_equal(cell["particle"], np.concatenate([pairs["i"], walls["i"]]).astype(np.int32))
            assert np.array_equal(cell["partner"][:p], pairs["j"].astype(np.int32)) and np.all(cell["partner"][p:] == -1)
            assert np.all(cell["wall"][:p] == -1) and np.array_equal(cell["wall"][p:], walls["j"].astype(np.int32))
            ends = network["cells"].reshape(m, 2)
            assert np.array_equal(ends[:p], np.stack([pairs["i"], pairs["j"]], axis=1)), "pair lines"
            assert np.array_equal(ends[p:, 0], walls["i"]) and np.array_equal(ends[p:, 1], n + np.arange(m - p))
            assert np.array_equal(bits(network["points"][:n]), bits(particles["points"])), "line ends: the centres"
            counts = np.bincount(np.concatenate([pairs["i"], pairs["j"], walls["i"]]).astype(np.int64), minlength=n)
            assert np.array_equal(particles["point"]["contact_count"], counts), step
            if m:
                assert np.all(cell["overlap"] > 0) and np.all(cell["elastic_normal_force"] > 0), step
                assert np.all(np.abs(np.linalg.norm(cell["normal"], axis=1) - 1) < 1e-12), step
                along = np.sum(cell["force"] * cell["normal"], axis=1)
                assert np.allclose(-along, cell["normal_force"], rtol=1e-9, atol=1e-12), step
                tangential = np.linalg.norm(cell["force"] + cell["normal_force"][:, None] * cell["normal"], axis=1)
                assert np.array_equal(tangential, cell["tangential_force"]) or \
                    np.allclose(tangential, cell["tangential_force"], rtol=1e-12, atol=1e-15), step
            # the wall contacts' points lie radius - overlap from the centre
            if m > p:
                reach = np.linalg.norm(network["points"][n:] - particles["points"][walls["i"]], axis=1)
                radius = particles["point"]["radius"][walls["i"]]
                assert np.allclose(reach, radius - cell["overlap"][p:], rtol=0, atol=1e-15), step
            sums = canonical_sums(n, particles["point"]["mass"], g, network)
            wrong = np.flatnonzero(np.any(bits(sums) != bits(particles["point"]["force"]), axis=1))
            assert len(wrong) == 0, (step, len(wrong), wrong[:5], sums[wrong[:1]], particles["point"]["force"][wrong[:1]])
            clitest.report(f"D at step {step}: {m} contacts ({p} pairs, {m - p} wall), "
                           f"largest normal force {max(cell['normal_force'], default=0):.4g} N; {n} particle "
                           f"forces equal to the bit; {os.path.getsize(network_path)} bytes of network, "
                           f"{os.path.getsize(vtu)} of particles")
    assert len(pairs) == 0 and len(walls) == 0  # step 0: the generated bed touches nothing yet


def test_series_matches_csv_at_every_step(tmp):
    trace = os.path.join(tmp, "b.db")
    run("run", scene("B-shear-collision.json"), "--case", "mu0.3-e1", "--set", "duration=0.1",
        "--snapshot-every", "600", "--trace", trace, "--quiet")
    folder = os.path.join(tmp, "vtk")
    _, out, _ = run("export", trace, "--vtk-series", folder, "--every", "250")
    assert out.strip() == f"{folder}/particles.pvd, walls.pvd, contacts.pvd: 9 states, steps 0 to 2000 every 250", out
    steps = [250 * k for k in range(9)]
    for kind, extension in (("particles", "vtu"), ("walls", "vtp"), ("contacts", "vtp")):
        sets = ET.parse(os.path.join(folder, f"{kind}.pvd")).getroot().find("Collection").findall("DataSet")
        assert [d.get("file") for d in sets] == [f"{kind}_{s:09d}.{extension}" for s in steps], sets
        assert [float(d.get("timestep")) for d in sets] == [s * 5e-5 for s in steps]
        for d in sets:  # scene B has no walls: its wall files are empty, and read as such
            data = read(os.path.join(folder, d.get("file")))
            assert data["points"].shape[0] == {"particles": 2, "walls": 0, "contacts": 2}[kind], d.get("file")
    # 250, 500 are stepped on from the state before; 750 restores the
    # snapshot at 600 first: either way the bits of an export of that step,
    # and the network of the export of that step alone
    touching = 0
    for step in steps:
        csv_path, vtu = os.path.join(tmp, f"b{step}.csv"), os.path.join(tmp, f"b{step}.vtu")
        run("export", trace, "--step", str(step), "--output", csv_path)
        assert_same_as_csv(os.path.join(folder, f"particles_{step:09d}.vtu"), csv_path)
        run("export", trace, "--step", str(step), "--vtk", vtu)
        alone, carried = read(os.path.join(tmp, f"b{step}-contacts.vtp")), read(
            os.path.join(folder, f"contacts_{step:09d}.vtp"))
        assert set(alone["cell"]) == set(carried["cell"]), carried["cell"]
        for name in alone["cell"]:
            assert np.array_equal(alone["cell"][name], carried["cell"][name]), (step, name)
        particle = read(vtu)["point"]
        count = len(carried["cell"]["particle"])
        assert list(particle["contact_count"]) == [count, count], (step, particle["contact_count"])
        touching += count
        if count:
            sums = canonical_sums(2, particle["mass"], [0.0, 0.0, 0.0], carried)
            assert np.array_equal(bits(sums), bits(particle["force"])), (step, sums, particle["force"])
    assert touching > 0, "the spheres never touched at the states exported"


def test_errors(tmp):
    rc, _, err = run("export", GOLDEN_D, "--step", "0", "--vtk", "a.vtu", "--output", "a.csv", check=False)
    assert rc == 2 and err.startswith("demtrace export: expected a trace and one of --step STEP --output"), err
    rc, _, err = run("export", GOLDEN_D, "--every", "5", "--step", "0", "--vtk", "a.vtu", check=False)
    assert rc == 2 and "see demtrace export --help" in err, err
    blocker = os.path.join(tmp, "file")
    open(blocker, "w").close()
    rc, _, err = run("export", GOLDEN_D, "--vtk-series", blocker, check=False)
    assert rc == 2 and err.strip() == f"{blocker}: cannot create the folder: a file of that name exists", err
    rc, _, err = run("export", GOLDEN_D, "--step", "0", "--vtk", os.path.join(tmp, "no", "a.vtu"), check=False)
    assert rc == 2 and err.strip() == f"{tmp}/no/a.vtu: cannot write the VTK file: the folder {tmp}/no does not exist", err
    # a step after the run's end was simulated from the last snapshot: a
    # state the run never had, written as if it were recorded
    trace, csv_path = os.path.join(tmp, "a.db"), os.path.join(tmp, "a.csv")
    run("run", scene("A-normal-collision.json"), "--steps", "300", "--trace", trace, "--quiet")
    rc, _, err = run("export", trace, "--step", "999999", "--output", csv_path, check=False)
    assert rc == 2 and err.strip() == (f"{trace}: run 1: step 999999 is after the last recorded step 300; "
                                       "expected a step from 0 to 300"), err
    assert not os.path.exists(csv_path)
    run("export", trace, "--step", "300", "--output", csv_path)
    assert len(read_csv(csv_path)["id"]) == 2


if __name__ == "__main__":
    raise SystemExit(clitest.main(globals()))
