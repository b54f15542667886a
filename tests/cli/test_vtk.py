"""demtrace export --vtk / --vtk-series: the binary, zlib-compressed XML
VTK files open in VTK's own readers (Debian's python3-vtk9, the readers
ParaView uses) and hold the state of the CSV export of the same step bit
for bit, the forces the trace's snapshot recorded (decoded by the Python
package), speed and material; walls are polygons where the scene puts them;
a series is two collections, particles.pvd and walls.pvd."""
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

    cells = data.GetCells() if path.endswith(".vtu") else data.GetPolys()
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


def test_files_are_compressed_binary(tmp):
    vtu = os.path.join(tmp, "d.vtu")
    run("export", GOLDEN_D, "--step", "40000", "--vtk", vtu)
    for path in (vtu, os.path.join(tmp, "d-walls.vtp")):
        root = ET.parse(path).getroot()  # well-formed XML: the data is inline base64
        assert (root.get("compressor"), root.get("header_type")) == ("vtkZLibDataCompressor", "UInt64"), root.attrib
        formats = {a.get("Name"): a.get("format") for a in root.iter("DataArray")}
        assert formats.pop("TimeValue") == formats.pop("step") == "ascii"
        assert set(formats.values()) == {"binary"}, formats
    clitest.report(f"D at step 40000: {os.path.getsize(vtu)} bytes for 1750 particles")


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
                               f"{os.path.join(tmp, f'c{step}-walls.vtp')}"), out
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


def test_drawdown_walls_are_the_open_slides(tmp):
    vtu = os.path.join(tmp, "d.vtu")
    run("export", GOLDEN_D, "--step", "40000", "--vtk", vtu)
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
            run("export", GOLDEN_D, "--step", str(step), "--vtk", vtu)
            run("export", GOLDEN_D, "--step", str(step), "--output", csv_path)
            data = assert_same_as_csv(vtu, csv_path)
            snap = trace.snapshot(1, step)
            assert np.array_equal(bits(data["point"]["force"]), bits(snap.forces)), f"step {step}: force"
            assert set(data["point"]["material"]) == {materials.index(generated)}, data["point"]["material"]
    assert np.any(snap.forces != 0)


def test_series_matches_csv_at_every_step(tmp):
    trace = os.path.join(tmp, "b.db")
    run("run", scene("B-shear-collision.json"), "--case", "mu0.3-e1", "--set", "duration=0.1",
        "--snapshot-every", "600", "--trace", trace, "--quiet")
    folder = os.path.join(tmp, "vtk")
    _, out, _ = run("export", trace, "--vtk-series", folder, "--every", "250")
    assert out.strip() == f"{folder}/particles.pvd, walls.pvd: 9 states, steps 0 to 2000 every 250", out
    steps = [250 * k for k in range(9)]
    for kind, extension in (("particles", "vtu"), ("walls", "vtp")):
        sets = ET.parse(os.path.join(folder, f"{kind}.pvd")).getroot().find("Collection").findall("DataSet")
        assert [d.get("file") for d in sets] == [f"{kind}_{s:09d}.{extension}" for s in steps], sets
        assert [float(d.get("timestep")) for d in sets] == [s * 5e-5 for s in steps]
        for d in sets:  # scene B has no walls: its wall files are empty, and read as such
            data = read(os.path.join(folder, d.get("file")))
            assert data["points"].shape[0] == (2 if kind == "particles" else 0), d.get("file")
    # 250, 500 are stepped on from the state before; 750 restores the
    # snapshot at 600 first: either way the bits of an export of that step
    for step in steps:
        csv_path = os.path.join(tmp, f"b{step}.csv")
        run("export", trace, "--step", str(step), "--output", csv_path)
        assert_same_as_csv(os.path.join(folder, f"particles_{step:09d}.vtu"), csv_path)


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
