"""demtrace export --vtk / --vtk-series: the XML VTK files parse, and hold
the same values as the CSV export of the same step (both write %.17g, so
the comparison is exact); walls are polygons where the scene puts them."""
import os
import xml.etree.ElementTree as ET

import clitest
from clitest import near, read_csv, run, scene

GOLDEN_D = os.path.join(clitest.SOURCE, "golden", "D-drawdown-reduced.db")


def arrays(path, section):
    """{Name: [numbers]} of the DataArrays under the Piece's `section`."""
    piece = ET.parse(path).getroot().find("./*/Piece")
    out = {}
    for a in piece.find(section).findall("DataArray"):
        out[a.get("Name")] = [float(v) for v in (a.text or "").split()]
    return piece, out


def triples(values):
    return [values[k:k + 3] for k in range(0, len(values), 3)]


def assert_same_as_csv(vtu, csv_path):
    csv = read_csv(csv_path)
    piece, points = arrays(vtu, "Points")
    _, data = arrays(vtu, "PointData")
    n = len(csv["id"])
    assert int(piece.get("NumberOfPoints")) == n and int(piece.get("NumberOfCells")) == n, piece.attrib
    assert data["id"] == csv["id"]
    assert data["radius"] == csv["radius"]
    for name, columns in (("position", "xyz"), ("velocity", ("vx", "vy", "vz")),
                          ("angular_velocity", ("wx", "wy", "wz"))):
        values = points["position"] if name == "position" else data[name]
        expected = [[csv[c][k] for c in columns] for k in range(n)]
        assert triples(values) == expected, f"{vtu}: {name} differs from {csv_path}"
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
                               f"{os.path.join(tmp, f'c{step}-walls.vtp')}"), out
        run("export", trace, "--step", str(step), "--output", csv_path)
        data = assert_same_as_csv(vtu, csv_path)
        assert data["contact_count"] == [contacts], data["contact_count"]
        root = ET.parse(vtu).getroot()
        assert root.get("type") == "UnstructuredGrid" and root.get("version") == "1.0"
        time = [float(a.text) for a in root.iter("DataArray") if a.get("Name") == "TimeValue"]
        assert time == [step * 1e-5], time
    # the plane z = 0 as one square in z = 0, centred under the sphere
    piece, walls = arrays(os.path.join(tmp, "c35000-walls.vtp"), "Points")
    assert piece.get("NumberOfPolys") == "1" and piece.get("NumberOfPoints") == "4"
    corners = triples(walls["position"])
    assert all(c[2] == 0.0 for c in corners), corners
    x = read_csv(os.path.join(tmp, "c35000.csv"))["x"][0]
    near(sum(c[0] for c in corners) / 4, x, 1e-9, "square centre x")
    _, cells = arrays(os.path.join(tmp, "c35000-walls.vtp"), "CellData")
    assert cells["infinite_plane"] == [1.0] and cells["wall"] == [0.0]


def test_drawdown_walls_are_the_open_slides(tmp):
    vtu = os.path.join(tmp, "d.vtu")
    run("export", GOLDEN_D, "--step", "40000", "--vtk", vtu)
    piece, points = arrays(os.path.join(tmp, "d-walls.vtp"), "Points")
    assert piece.get("NumberOfPolys") == "7", piece.attrib
    _, polys = arrays(os.path.join(tmp, "d-walls.vtp"), "Polys")
    assert polys["offsets"] == [4.0 * (k + 1) for k in range(7)]
    quads = [triples(points["position"])[4 * k:4 * k + 4] for k in range(7)]
    floor = [q for q in quads if all(c[2] == 0.5 for c in q)]
    # t = 0.8 s, after the slides opened (0.5 s to 0.75 s) by 0.05 m each:
    # the left one spans x = 0.075 -/+ 0.125, the right one 0.425 -/+ 0.125
    spans = sorted((min(c[0] for c in q), max(c[0] for c in q)) for q in floor)
    assert len(spans) == 2, spans
    for (lo, hi), (want_lo, want_hi) in zip(spans, [(-0.05, 0.2), (0.3, 0.55)]):
        near(lo, want_lo, 1e-12, "slide low x")
        near(hi, want_hi, 1e-12, "slide high x")
    _, data = arrays(vtu, "PointData")
    assert len(data["radius"]) == 1750 and max(data["contact_count"]) > 0


def test_series_matches_csv_at_every_step(tmp):
    trace = os.path.join(tmp, "b.db")
    run("run", scene("B-shear-collision.json"), "--case", "mu0.3-e1", "--set", "duration=0.1",
        "--snapshot-every", "600", "--trace", trace, "--quiet")
    folder = os.path.join(tmp, "vtk")
    _, out, _ = run("export", trace, "--vtk-series", folder, "--every", "250")
    assert out.strip() == f"{folder}/series.pvd: 9 states, steps 0 to 2000 every 250", out
    pvd = ET.parse(os.path.join(folder, "series.pvd")).getroot()
    sets = pvd.find("Collection").findall("DataSet")
    assert [d.get("file") for d in sets[:4]] == ["particles_000000000.vtu", "walls_000000000.vtp",
                                                 "particles_000000250.vtu", "walls_000000250.vtp"]
    assert len(sets) == 18
    # 250, 500 are stepped on from the state before; 750 restores the
    # snapshot at 600 first: either way the bits of an export of that step
    for d in sets[::2]:
        step = int(d.get("file")[10:19])
        assert float(d.get("timestep")) == step * 5e-5, d.attrib
        csv_path = os.path.join(tmp, f"b{step}.csv")
        run("export", trace, "--step", str(step), "--output", csv_path)
        assert_same_as_csv(os.path.join(folder, d.get("file")), csv_path)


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
