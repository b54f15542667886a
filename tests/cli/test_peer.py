"""demtrace against its peers (issue 8; docs/peers.md): convert's round trip
and its scene-A equality, the decks (they run in LIGGGHTS and LAMMPS when
installed; scripts/setup.sh --all installs both), their refusals, and the dump
importer with its messages. Each test takes seconds."""
import base64
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys

from clitest import SOURCE, main, read_csv, report, rows, run, scene, skip

SQRT_5_6 = math.sqrt(5.0 / 6.0)


def beta_of(e):
    return -math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)


def scene_a_card(tmp, restitution):
    """Scene A's materials and interactions, as the case hertz-eE sets them."""
    a = json.load(open(scene("A-normal-collision.json")))
    a["interactions"][0]["restitution"] = restitution
    path = os.path.join(tmp, "card.json")
    json.dump({"materials": a["materials"], "interactions": a["interactions"]}, open(path, "w"))
    return path


def convert(tmp, card, source, target, name):
    """The card written to `name` and the explanation (stderr)."""
    out = os.path.join(tmp, name)
    _, stdout, stderr = run("convert", card, "--from", source, "--to", target, "--output", out)
    assert stdout == f"wrote {out}\n", stdout
    return json.load(open(out)), stderr


def test_convert_to_stdout_is_the_card_alone(tmp):
    # the explanation came first on stdout, so `> card.json` was not JSON
    card = scene_a_card(tmp, 0.1)
    _, stdout, stderr = run("convert", card, "--from", "edem", "--to", "pfc")
    written, _ = convert(tmp, card, "edem", "pfc", "pfc.json")
    assert json.loads(stdout) == written, stdout
    assert "beta_n: 0.591155 (beta(e), edem, c = sqrt(5/6)) -> 0.539648 (pfc, c = 1)" in stderr, stderr


def test_convert_round_trip(tmp):
    card = scene_a_card(tmp, 0.1)
    pfc, why = convert(tmp, card, "edem", "pfc", "pfc.json")
    beta = beta_of(0.1)
    for key in ("beta_normal", "beta_tangential"):
        got = pfc["interactions"][0][key]
        assert abs(got - beta * SQRT_5_6) <= 1e-15 * beta, (key, got)
    assert pfc["convention"] == "pfc"
    assert "beta_n: 0.591155 (beta(e), edem, c = sqrt(5/6)) -> 0.539648 (pfc, c = 1)" in why, why
    assert "clamp" not in why, why  # no convention clamps (models.md, the correction of 2026-12-17)
    back, _ = convert(tmp, os.path.join(tmp, "pfc.json"), "pfc", "edem", "edem.json")
    for key in ("beta_normal", "beta_tangential"):
        got = back["interactions"][0][key]
        assert abs(got - beta) <= 1e-15 * beta, (key, got, beta)
    assert back["materials"] == json.load(open(card))["materials"]
    report(f"edem -> pfc -> edem: beta {back['interactions'][0]['beta_normal']!r} against beta(0.1) = {beta!r}")


def test_convert_explains_what_does_not_convert(tmp):
    card = scene_a_card(tmp, 0.1)
    _, why = convert(tmp, card, "edem", "liggghts", "l.json")
    assert "beta_n: 0.591155 (beta(e)) kept: edem and liggghts both use c = sqrt(5/6)" in why, why
    assert "Coulomb limit: edem limits the spring to mu_s F_n^elastic, damping on top, liggghts limits the " \
           "spring to mu_s |F_n| with F_n including damping" in why, why
    assert "tangential history: edem keeps a force, liggghts a displacement" in why, why
    # scene C's card has rolling resistance: the rolling rules, a wall's bending rate among them
    c = json.load(open(scene("C-rolling-slope.json")))
    rolling_card = os.path.join(tmp, "rolling-card.json")
    json.dump({"materials": c["materials"], "interactions": c["interactions"]}, open(rolling_card, "w"))
    _, why = convert(tmp, rolling_card, "edem", "liggghts", "lr.json")
    assert "rolling: the limit mu_r R* F_n uses F_n^elastic in edem and |F_n| with damping in liggghts" in why, why
    assert "rolling on a wall: a wall contact bends at w in edem and at w (R - delta/2)/(R - delta) in " \
           "liggghts" in why, why
    _, why = convert(tmp, rolling_card, "edem", "pfc", "pr.json")
    assert "rolling" not in why, why


def test_convert_carries_the_clamp(tmp):
    """The clamp is an interaction's own option, not a convention's rule:
    convert keeps it as it is and says so."""
    card = scene_a_card(tmp, 0.1)
    text = json.load(open(card))
    text["interactions"][0]["clamp_normal_force"] = True
    json.dump(text, open(card, "w"))
    pfc, why = convert(tmp, card, "edem", "pfc", "pfc.json")
    assert pfc["interactions"][0]["clamp_normal_force"] is True, pfc
    assert "  clamp_normal_force: true kept: the clamp of the total normal force at >= 0 is the interaction's " \
           "own option, the same in edem and pfc\n" in why, why


def test_converted_pfc_card_reproduces_edem_forces(tmp):
    """Scene A: the pfc run with the converted card has the edem run's
    forces to 1e-12 relative over the whole run, with and without the clamp
    (neither convention clamps unless the interaction asks)."""
    for case, e, clamp in (("hertz-e0.1", 0.1, False), ("hertz-e1", 1.0, False), ("hertz-e0.1", 0.1, True)):
        card = scene_a_card(tmp, e)
        if clamp:
            text = json.load(open(card))
            text["interactions"][0]["clamp_normal_force"] = True
            json.dump(text, open(card, "w"))
        pfc, _ = convert(tmp, card, "edem", "pfc", f"pfc-{case}.json")
        edem_csv, pfc_csv = os.path.join(tmp, f"edem-{case}.csv"), os.path.join(tmp, f"pfc-{case}.csv")
        clamp_set = ["--set", "interactions[0].clamp_normal_force=true"] if clamp else []
        run("run", scene("A-normal-collision.json"), "--case", case, "--no-trace", "--quiet", "--csv", edem_csv,
            *clamp_set)
        run("run", scene("A-normal-collision.json"), "--case", case, "--no-trace", "--quiet", "--csv", pfc_csv,
            "--set", "convention=pfc", "--set", "interactions=" + json.dumps(pfc["interactions"]))
        a, b = read_csv(edem_csv), read_csv(pfc_csv)
        worst = 0.0
        for key in ("contact.normal_force", "contact.normal_elastic_force", "contact.overlap_ratio",
                    "particle[0].vx", "particle[1].vx"):
            assert len(a[key]) == len(b[key])
            for x, y in zip(a[key], b[key]):
                scale = max(abs(x), abs(y))
                if scale > 0:
                    worst = max(worst, abs(x - y) / scale)
        assert worst <= 1e-12, worst
        report(f"{case}{' clamped' if clamp else ''}: {len(a['step'])} samples agree to {worst:.3g} relative, "
               f"rebound {-a['particle[0].vx'][-1]:.6f} m/s")


def test_convert_errors(tmp):
    card = os.path.join(tmp, "card.json")
    cases = [
        ({"convention": "pfc", "interactions": []}, "card.json: convention: the card says pfc; expected edem (--from)"),
        ({"interactions": [], "time_step": 1},
         "card.json: time_step: unknown key; expected one of convention, materials, interactions"),
        ({"materials": {}}, "card.json: interactions: missing required key; expected an array of interactions"),
        ({"interactions": [{"materials": ["a", "a"], "model": "hertz_mindlin", "restitution": 2, "friction": 0}]},
         "card.json: interactions[0].restitution: expected a number in (0, 1], got 2"),
    ]
    for text, message in cases:
        json.dump(text, open(card, "w"))
        status, _, stderr = run("convert", "card.json", "--from", "edem", "--to", "pfc", check=False, cwd=tmp)
        assert status == 2 and stderr.strip() == message, (status, stderr)
    status, _, stderr = run("convert", card, "--from", "edem", "--to", "yade", check=False)
    assert stderr.strip() == 'demtrace convert: --to: expected one of edem, pfc, liggghts, got "yade"', stderr


def need_peer(program):
    if not shutil.which(program):
        skip(f"{program} is not installed (bash scripts/setup.sh --all installs it)")


def run_peer(program, folder, deck="in.deck"):
    proc = subprocess.run([program, "-in", deck, "-log", "none", "-echo", "none"], cwd=folder,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0 and "Loop time" in proc.stdout, (proc.stdout + proc.stderr)[-2000:]


def deck(tmp, scene_file, code, case=None, *sets):
    folder = os.path.join(tmp, f"{code}-{case or 'scene'}")
    args = ["deck", scene(scene_file), "--code", code, "--output", folder]
    if case:
        args += ["--case", case]
    for s in sets:
        args += ["--set", s]
    run(*args)
    return folder


def peer_series(tmp, folder, code):
    """The peer's dump of `folder` as demtrace's CSV series."""
    series_csv = os.path.join(tmp, f"{code}.csv")
    run("import", os.path.join(folder, "out.dump"), "--code", code, "--csv", series_csv)
    return read_csv(series_csv)


def demtrace_series(tmp, case, convention, *sets, scene_file="A-normal-collision.json"):
    """A scene's case (scene A's by default) in demtrace under `convention`,
    with --set settings."""
    out = os.path.join(tmp, f"demtrace-{len(os.listdir(tmp))}.csv")
    args = ["run", scene(scene_file), "--case", case, "--set", f"convention={convention}",
            "--no-trace", "--quiet", "--csv", out]
    for s in sets:
        args += ["--set", s]
    run(*args)
    return read_csv(out)


def peer_peak(series):
    return max(-f for f in series["particle[0].fx"])


def rebound(series):
    return -series["particle[0].vx"][-1]


def test_liggghts_deck_runs_and_agrees(tmp):
    """Scene A, e = 0.1, in LIGGGHTS: the peak force of the dump agrees with
    demtrace's liggghts convention to 1e-12 (measured: 1e-16)."""
    need_peer("liggghts")
    folder = deck(tmp, "A-normal-collision.json", "liggghts", "hertz-e0.1")
    text = open(os.path.join(folder, "in.deck")).read()
    assert "pair_style gran model hertz tangential history\n" in text, text
    run_peer("liggghts", folder)
    peer, own = peer_series(tmp, folder, "liggghts"), demtrace_series(tmp, "hertz-e0.1", "liggghts")
    theirs, ours = peer_peak(peer), max(own["contact.normal_force"])
    assert abs(theirs - ours) <= 1e-12 * theirs, (theirs, ours)
    report(f"peak normal force: LIGGGHTS {theirs!r} N, demtrace liggghts {ours!r} N")
    # LIGGGHTS' default (limitForce off) does not clamp: it rebounds at e, as demtrace does
    theirs, ours = rebound(peer), rebound(own)
    report(f"rebound: LIGGGHTS {theirs!r} m/s, demtrace liggghts {ours!r} m/s")
    assert abs(theirs - ours) <= 1e-9 * ours and abs(ours - 0.1) < 0.01 * 0.1, (theirs, ours)


def test_lammps_deck_runs_and_agrees(tmp):
    """Scene A at e = 0.5 in LAMMPS (damping tsuji with alpha = sqrt(5) beta)."""
    need_peer("lmp")
    folder = deck(tmp, "A-normal-collision.json", "lammps", "hertz-e1", "interactions[0].restitution=0.5")
    text = open(os.path.join(folder, "in.deck")).read()
    assert re.search(r"pair_coeff \* \* hertz/material 13000000 0\.\d+ 0\.29999999999999999 tangential mindlin "
                     r"NULL 0\.\d+ 0\.10000000000000001 damping tsuji\n", text), text
    run_peer("lmp", folder)
    theirs = peer_peak(peer_series(tmp, folder, "lammps"))
    ours = max(demtrace_series(tmp, "hertz-e1", "liggghts", "interactions[0].restitution=0.5")["contact.normal_force"])
    assert abs(theirs - ours) <= 1e-12 * theirs, (theirs, ours)
    report(f"peak normal force: LAMMPS {theirs!r} N, demtrace liggghts {ours!r} N")


def test_liggghts_wall_rolling_agrees(tmp):
    """Scene C at mu_r = 0.2, where the sphere stops on the slope and its
    rolling spring holds it, and at 0.1, where it rolls on the limit:
    LIGGGHTS' angular velocity at every dump agrees with demtrace's liggghts
    convention to 1e-12 of its peak (measured: 1e-15 and 3e-16). Without
    scaled_wall_rolling (the wall contact bending at w, not at LIGGGHTS'
    w (R - delta/2)/(R - delta)) it differs by 1e-4 and 8e-8 of it."""
    need_peer("liggghts")
    for case, unscaled_at_least in (("mu_r0.2", 1e-6), ("mu_r0.1", 1e-9)):
        wall_rolling_against_liggghts(tmp, case, unscaled_at_least)


def wall_rolling_against_liggghts(tmp, case, unscaled_at_least):
    folder = deck(tmp, "C-rolling-slope.json", "liggghts", case)
    run_peer("liggghts", folder)
    peer = peer_series(tmp, folder, "liggghts")

    def worst_difference(*sets):
        own = demtrace_series(tmp, case, "liggghts", *sets, scene_file="C-rolling-slope.json")
        at = {step: k for k, step in enumerate(own["step"])}
        common = [(k, at[step]) for k, step in enumerate(peer["step"]) if step in at]
        assert len(common) > 100, len(common)
        return max(abs(peer["particle[0].omegay"][p] - own["particle[0].wy"][o]) for p, o in common)

    peak = max(abs(w) for w in peer["particle[0].omegay"])
    scaled = worst_difference()
    unscaled = worst_difference('convention_rules={"scaled_wall_rolling": false}')
    report(f"{case}: peak |omega_y| {peak:.6g} rad/s; worst difference from LIGGGHTS {scaled:.3g} with the "
           f"rule, {unscaled:.3g} without")
    assert scaled <= 1e-12 * peak, (case, scaled, peak)
    assert unscaled > unscaled_at_least * peak, (case, unscaled, peak)


def test_trace_against_liggghts_names_the_first_divergent_step(tmp):
    """scripts/peer/trace-against-liggghts.py on the reduced draw-down at
    mu_r = 0.8 (docs/conventions.md): every value agrees to rounding until
    step 799, where pellets 18 and 19 touch again with the history LIGGGHTS
    kept for them (the difference not reproduced); with scaled_wall_rolling
    off the two part earlier, at step 478, on pellet 18 alone (it starts to
    spin on a slide)."""
    need_peer("liggghts")
    rolling = ["--set", "interactions[0].rolling_friction=0.8", "--set", "interactions[1].rolling_friction=0.8"]

    def trace(name, *sets):
        proc = subprocess.run([sys.executable, os.path.join(SOURCE, "scripts", "peer", "trace-against-liggghts.py"),
                               scene("D-drawdown-reduced.json"), "--steps", "1000", "--every", "250",
                               "--work", os.path.join(tmp, name), *rolling, *sets],
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        found = re.search(r"first step beyond 1e-09: (\d+) .*\n((?:  particle .*\n)+)", proc.stdout)
        assert found, proc.stdout
        report(f"{name}: {found.group(0).strip()}")
        return int(found.group(1)), [int(p) for p in re.findall(r"particle (\d+):", found.group(2))]

    assert trace("liggghts") == (799, [18, 19])
    assert trace("wall-rate-off", "--set", 'convention_rules={"scaled_wall_rolling": false}') == (478, [18])


def liggghts_report(tmp, scene_file, case, name):
    """A case run by LIGGGHTS from its deck and imported as a series, the same
    case run by demtrace in the liggghts convention, and the report of the
    run with the peer beside it: (trace, series CSV, page)."""
    folder = deck(tmp, scene_file, "liggghts", case)
    run_peer("liggghts", folder)
    series_csv = os.path.join(tmp, f"{name}-liggghts.csv")
    run("import", os.path.join(folder, "out.dump"), "--code", "liggghts", "--csv", series_csv)
    trace, page = os.path.join(tmp, f"{name}.db"), os.path.join(tmp, f"{name}.html")
    run("run", scene(scene_file), "--case", case, "--set", "convention=liggghts", "--trace", trace, "--quiet")
    run("report", trace, "--output", page, "--peer", f"LIGGGHTS={series_csv}")
    return trace, series_csv, page


def test_report_draws_a_liggghts_series_beside_the_run(tmp):
    """report --peer: scene A's LIGGGHTS dump, imported, in the report's
    peer table (its peak normal force that of the dump's forces, which the
    liggghts convention's run repeats to 1e-12) and in the collision figure;
    figures collisions --peer draws it too."""
    need_peer("liggghts")
    trace, series_csv, page = liggghts_report(tmp, "A-normal-collision.json", "hertz-e0.1", "a")
    text = open(page).read()
    row = re.search(r'<tr data-series="contact.normal_force">(.*?)</tr>', text.split('id="peers"', 1)[1]).group(1)
    peak = float(re.search(r'data-peer="LIGGGHTS" data-value="([^"]+)"', row).group(1))
    theirs = peer_peak(read_csv(series_csv))
    ours = max(v for (v,) in rows(trace, "SELECT value FROM kpi_series WHERE name = 'contact.normal_force'"))
    assert abs(peak - theirs) <= 1e-12 * theirs and abs(peak - ours) <= 1e-12 * ours, (peak, theirs, ours)
    assert 'id="fig-collisions"' in text and "LIGGGHTS" in text.split('id="fig-collisions"', 1)[0]
    report(f"report's LIGGGHTS peak normal force {peak!r} N, the run's {ours!r} N")
    figure = os.path.join(tmp, "a.png")
    proc = subprocess.run(["/usr/bin/python3", "-m", "figures", "collisions", trace, figure, "--peer",
                           f"LIGGGHTS={series_csv}"], env=dict(os.environ, PYTHONPATH=os.path.join(SOURCE, "scripts")),
                          capture_output=True, text=True)
    assert proc.returncode == 0 and open(figure, "rb").read(8) == b"\x89PNG\r\n\x1a\n", proc.stderr
    status, _, stderr = run("report", trace, "--output", page, "--peer", f"LIGGGHTS={trace}", check=False)
    assert status == 2 and stderr.startswith(f"demtrace report: {trace}: not a CSV (not text); expected a CSV "
                                             "with the columns step,particle[0].radius,"), stderr[:300]


CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--disable-dev-shm-usage"]


def screenshot(tmp, page, png, width=1200, height=3000):
    """The page rendered by headless Chromium into `png`; the PNG's (width,
    height) and the share of its pixels that are not white."""
    if not os.access(CHROMIUM, os.X_OK):
        skip(f"{CHROMIUM} is not installed (bash scripts/setup.sh --all installs chromium)")
    from PIL import Image  # python3-pil: a dependency of python3-matplotlib, which the report needs
    profile = os.path.join(tmp, "chromium-profile")
    proc = subprocess.run([CHROMIUM, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--screenshot={png}",
                           f"--window-size={width},{height}", "file://" + os.path.abspath(page)],
                          capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0 and os.path.exists(png), (proc.returncode, proc.stderr[-2000:])
    with Image.open(png) as image:
        grey = image.convert("L")
        size = grey.size
        histogram = grey.histogram()
    return size, 1.0 - sum(histogram[250:]) / (size[0] * size[1])


def test_scene_c_report_with_liggghts_in_chromium(tmp):
    """The report of scene C (mu_r = 0.1, the liggghts convention) with the
    LIGGGHTS run of the same scene beside it (docs/peers.md, "Scene C's
    report"): the peer's series in the page's table agree with the run's
    (|omega| at 0.8 s to 1e-12, measured 0; the normal force at rest, the
    weight taken out of the dump's force, to 1e-6), the rolling figure draws
    both on the same axes, each figure is an inline PNG, and headless
    Chromium renders the page (exit 0, a PNG that is not blank)."""
    need_peer("liggghts")
    if not os.access(CHROMIUM, os.X_OK):
        skip(f"{CHROMIUM} is not installed (bash scripts/setup.sh --all installs chromium)")
    trace, series_csv, page = liggghts_report(tmp, "C-rolling-slope.json", "mu_r0.1", "c")
    text = open(page).read()
    peers = text.split('id="peers"', 1)[1].split("</table>", 1)[0]

    def peer_values(name):
        row = re.search(rf'<tr data-series="{re.escape(name)}">(.*?)</tr>', peers).group(1)
        return [float(v) for v in re.findall(r'data-peer="LIGGGHTS" data-value="([^"]+)"', row)]  # peak, last

    own = {name: [v for (v,) in rows(trace, "SELECT value FROM kpi_series WHERE name = ? ORDER BY step", name)]
           for name in ("particle[0].omega_deg",)}
    _, last_omega = peer_values("particle[0].omega_deg")
    assert abs(last_omega - own["particle[0].omega_deg"][-1]) <= 1e-12 * last_omega, (last_omega, own)
    # at rest on the plane before the tilt the contact carries the weight:
    # the dump's force less m g is the contact's (undamped at rest)
    series = read_csv(series_csv)
    at = series["step"].index(29000)
    fz = series["particle[0].fz"][at]
    mass = 3900 * 4.0 / 3.0 * math.pi * 0.005 ** 3
    assert abs(fz) < 1e-6 * mass * 9.66, fz  # LIGGGHTS' force includes the weight: it balances at rest
    sys.path.insert(0, os.path.join(SOURCE, "scripts"))
    from figures import peerseries, rolling, tracedb  # noqa: E402 (needs the scripts folder on the path)
    t = tracedb.Trace(trace)
    try:
        runs = t.runs()
        (peer,) = peerseries.load([f"LIGGGHTS={series_csv}"], runs)
        k = [round(x / 1e-5) for x in peer.times].index(29000)
        at_rest = peer.series[peerseries.NORMAL][k]
        (ours,) = rows(trace, "SELECT value FROM kpi_series WHERE name = 'contact.normal_elastic_force' AND "
                              "step = 29000")[0]
        assert abs(at_rest - ours) <= 1e-6 * ours and abs(ours - mass * 9.66) < 1e-3 * ours, (at_rest, ours)
        # the rolling figure: the run and the peer on the same axes, both in its legend
        figure = rolling.draw(t, runs, peers=[peer])
        omega_axes = figure.axes[0]
        labels = [line.get_label() for line in omega_axes.get_lines()]
        assert "LIGGGHTS" in labels and any(label.startswith("mu_r0.1") for label in labels), labels
        legend = [x.get_text() for x in omega_axes.get_legend().get_texts()]
        assert "LIGGGHTS" in legend, legend
    finally:
        t.close()
    # every figure inline, a PNG that decodes
    images = re.findall(r'<img id="(fig-[a-z]+)" alt="[^"]*" src="data:image/png;base64,([^"]+)"', text)
    assert [name for name, _ in images] == ["fig-rolling", "fig-series"], [name for name, _ in images]
    from PIL import Image
    for name, data in images:
        with Image.open(io.BytesIO(base64.b64decode(data))) as image:
            assert image.format == "PNG" and image.size[0] > 300 and image.size[1] > 200, (name, image.size)
    assert "LIGGGHTS" in text.split('id="fig-rolling"', 1)[1].split("</figure>", 1)[0], "the caption names the peer"
    png = os.path.join(tmp, "c.png")
    size, inked = screenshot(tmp, page, png)
    assert size == (1200, 3000) and inked > 0.02, (size, inked)
    report(f"scene C with LIGGGHTS: |omega| at 0.8 s {last_omega!r} deg/s (the run's "
           f"{own['particle[0].omega_deg'][-1]!r}); page rendered, {inked:.1%} of the screenshot inked")


CLAMP = "interactions[0].clamp_normal_force=true"


def test_liggghts_deck_honours_the_clamp(tmp):
    """clamp_normal_force on is LIGGGHTS' limitForce on: the rebounds agree
    (the clamp acts late in the rebound, so the rebound speed shows it)."""
    need_peer("liggghts")
    folder = deck(tmp, "A-normal-collision.json", "liggghts", "hertz-e0.1", CLAMP)
    text = open(os.path.join(folder, "in.deck")).read()
    assert "pair_style gran model hertz tangential history limitForce on\n" in text, text
    run_peer("liggghts", folder)
    theirs = rebound(peer_series(tmp, folder, "liggghts"))
    ours, free = (rebound(demtrace_series(tmp, "hertz-e0.1", "liggghts", *sets)) for sets in ((CLAMP,), ()))
    report(f"clamped rebound: LIGGGHTS {theirs!r} m/s, demtrace liggghts {ours!r} m/s (unclamped {free:.6f})")
    assert abs(theirs - ours) <= 1e-9 * ours and ours > 2 * free, (theirs, ours, free)


def test_lammps_deck_honours_the_clamp(tmp):
    """clamp_normal_force on is LAMMPS' limit_damping (scene A at e = 0.5,
    where LAMMPS' damping tsuji reproduces the damping)."""
    need_peer("lmp")
    sets = (CLAMP, "interactions[0].restitution=0.5")
    folder = deck(tmp, "A-normal-collision.json", "lammps", "hertz-e1", *sets)
    text = open(os.path.join(folder, "in.deck")).read()
    assert re.search(r"damping tsuji limit_damping\n", text), text
    run_peer("lmp", folder)
    theirs = rebound(peer_series(tmp, folder, "lammps"))
    ours, free = (rebound(demtrace_series(tmp, "hertz-e1", "liggghts", *s)) for s in (sets, sets[1:]))
    report(f"clamped rebound: LAMMPS {theirs!r} m/s, demtrace liggghts {ours!r} m/s (unclamped {free:.6f})")
    assert abs(theirs - ours) <= 1e-9 * ours and ours > free, (theirs, ours, free)


def test_drawdown_deck_parses_in_liggghts(tmp):
    """The draw-down deck (primitive walls, STL slides, fix move/mesh, three
    run chunks) runs a few steps of each chunk."""
    need_peer("liggghts")
    folder = deck(tmp, "D-drawdown-reduced.json", "liggghts")
    text = open(os.path.join(folder, "in.deck")).read()
    assert "fix move_slide_left all move/mesh mesh slide_left linear -0.20000000000000001 0 0\n" in text, text
    assert re.findall(r"^run (\d+)$", text, re.M) == ["25000", "12500", "42500"], text
    short = re.sub(r"^run \d+$", "run 5", text, flags=re.M)
    open(os.path.join(folder, "short.deck"), "w").write(short)
    run_peer("liggghts", folder, "short.deck")
    positions = os.path.join(tmp, "d.csv")
    _, stdout, _ = run("import", os.path.join(folder, "out.dump"), "--code", "liggghts", "--output", positions)
    assert stdout.strip() == f"{positions}: 1750 particles of step 0", stdout


def test_deck_refusals(tmp):
    out = os.path.join(tmp, "deck")
    a, d = scene("A-normal-collision.json"), scene("D-drawdown-reduced.json")
    cases = [
        ([a, "--case", "eepa-e0.1", "--code", "liggghts"],
         f"{a}: interactions[0] is EEPA, which has no counterpart in LIGGGHTS 3.8 or LAMMPS (Debian); "
         "expected hertz_mindlin"),
        ([a, "--case", "hertz-e0.01", "--code", "liggghts"],
         f"{a}: the sphere-sphere restitution 0.01 is outside LIGGGHTS 3.8's range (0.05, 1]; expected e > 0.05"),
        ([a, "--case", "hertz-e0.1", "--code", "lammps"],
         f"{a}: interactions: beta 0.591155 needs a Tsuji alpha of sqrt(5) beta = 1.32186, above alpha(e = 0) = "
         "1.2728, the most LAMMPS' damping tsuji gives; no damping of LAMMPS 2021 reproduces it (expected beta <= "
         "0.569213, e >= 0.113612)"),
        ([d, "--code", "lammps"],
         f"{d}: 2 materials; the LAMMPS deck takes one material for particles and walls (pair_coeff mixing of "
         "hertz/material is not mapped), expected one"),
        ([d, "--code", "liggghts", "--set", "interactions[0].clamp_normal_force=true"],
         f"{d}: the pellet-geometry interaction does not clamp the normal force while another does; LIGGGHTS' "
         "limitForce holds for every pair, expected clamp_normal_force the same in every interaction"),
        ([a, "--case", "hertz-e1", "--code", "cfdem"], 'demtrace deck: --code: expected liggghts or lammps, got "cfdem"'),
    ]
    for args, message in cases:
        status, _, stderr = run("deck", *args, "--output", out, check=False)
        assert status == 2 and stderr.strip() == message, (status, stderr)
        assert not os.path.exists(out), f"a refused deck left {out}"  # it left an empty folder
    status, _, stderr = run("deck", a, "--set", "time_step=x", "--code", "liggghts", "--output", out, check=False)
    assert status == 2 and stderr.strip() == f'{a}: time_step: expected a number > 0, got a string "x" (set on the ' \
        'command line)' and not os.path.exists(out), stderr


DUMP_HEAD = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n" \
            "ITEM: ATOMS id type radius x y z\n"


def test_import_positions(tmp):
    dump = os.path.join(tmp, "a.dump")
    open(dump, "w").write(DUMP_HEAD.format(n=2) + "2 1 0.5 1 2 3\n1 1 0.25 -1 -2.5e-1 -3\n"
                          + DUMP_HEAD.replace("\n0\n", "\n100\n", 1).format(n=2) + "1 1 0.25 7 8 9\n2 1 0.5 4 5 6\n")
    out = os.path.join(tmp, "p.csv")
    _, stdout, _ = run("import", dump, "--code", "lammps", "--output", out, "--step", "0")
    assert stdout.strip() == f"{out}: 2 particles of step 0", stdout
    rows = [line for line in open(out).read().splitlines() if not line.startswith("#")]
    assert rows == ["-1,-0.25,-3,0.25", "1,2,3,0.5"], rows
    run("import", dump, "--code", "lammps", "--output", out)  # the last snapshot
    rows = [line for line in open(out).read().splitlines() if not line.startswith("#")]
    assert rows == ["7,8,9,0.25", "4,5,6,0.5"], rows


def test_import_errors(tmp):
    head = DUMP_HEAD.format(n=2)
    cases = [
        ("ITEM: TIMESTEP\nx\n", "a.dump:2: expected the step number (a whole number >= 0), got \"x\""),
        ("", "a.dump: expected a snapshot (\"ITEM: TIMESTEP\"), got an empty file"),
        ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX\n",
         "a.dump:5: expected \"ITEM: BOX BOUNDS\", got \"ITEM: BOX\""),
        (head + "1 1 0.5 1 2 3\n1 1 0.25 -1 -2\n", "a.dump:11: expected 6 numbers (id type ...), got \"1 1 0.25 -1 -2\""),
        (head + "1 1 0.5 1 2 3\n", "a.dump:11: expected 2 atoms in step 0, got the end of the file after 1"),
        (head + "1 1 0.5 nan 2 3\n2 1 0.5 1 2 3\n",
         "a.dump:10: expected a finite number in column 4 (x), got \"1 1 0.5 nan 2 3\""),
        (head + "1 1 0.5 1 2 3\n1 1 0.5 1 2 3\n", "a.dump:11: atom id 1 appears twice in step 0"),
        (head.replace("radius x", "x") + "1 1 1 2 3\n2 1 1 2 3\n".replace("1 1 1", "1 1 1"),
         "a.dump: the dump has no column \"radius\"; expected id, x, y, z and radius (dump custom ... id type "
         "radius x y z)"),
        (head + "1 1 0.5 1 2 3\n2 1 0.5 1 2 3\n" + head.replace("radius ", ""),
         "a.dump:20: expected the same columns as the first snapshot (line 9)"),
        ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0\n",
         "a.dump:7: expected a box bound: 2 numbers lo hi (3 with a tilt), got \"0\""),
    ]
    dump = os.path.join(tmp, "a.dump")
    for text, message in cases:
        open(dump, "w").write(text)
        status, _, stderr = run("import", "a.dump", "--code", "liggghts", "--output", "p.csv", check=False, cwd=tmp)
        assert status == 2 and stderr.strip() == message, (text, stderr)
    open(dump, "w").write(head + "1 1 0.5 1 2 3\n2 1 0.5 1 2 3\n")
    status, _, stderr = run("import", "a.dump", "--code", "liggghts", "--output", "p.csv", "--step", "7",
                            check=False, cwd=tmp)
    assert stderr.strip() == "a.dump: no snapshot of step 7; expected a step the dump holds (1 snapshots, steps 0 " \
                             "to 0)", stderr


if __name__ == "__main__":
    raise SystemExit(main(globals()))
