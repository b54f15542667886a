"""demtrace against LIGGGHTS and LAMMPS (issue 8; docs/peers.md): exports
each scene as a deck of each peer, runs it (installing Debian's liggghts
and lammps when missing), imports the dumps and puts both codes through the
same post-processing; writes docs/results-peers.md.

  scenes A, B, C: the curve metrics (peak force, overlap, contact duration,
                  rebound speed, angular velocity) of the peer, of demtrace
                  under the liggghts convention and under edem, with their
                  relative differences;
  draw-down:      D-drawdown-reduced (1,750 pellets) from identical initial
                  positions: the KPIs of LIGGGHTS and of demtrace under each
                  convention, at the settle time and at the end.

Run: /usr/bin/python3 scripts/peer/run-peer.py [--no-drawdown] [--work DIR] [--output FILE] [--proposed BINARY]
(about 5 minutes of one core; DEMTRACE names the binary, default build/src/cli/demtrace)"""
import argparse
import datetime
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peerlib  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BINARY = os.path.abspath(os.environ.get("DEMTRACE", os.path.join(ROOT, "build/src/cli/demtrace")))
SCENES = {"A": "A-normal-collision.json", "B": "B-shear-collision.json", "C": "C-rolling-slope.json"}
# (scene, case, extra --set, label)
CURVES = [("A", "hertz-e1", [], "hertz-e1"), ("A", "hertz-e0.1", [], "hertz-e0.1"),
          ("A", "hertz-e0.01", [], "hertz-e0.01"),
          ("A", "hertz-e1", ["interactions[0].restitution=0.5"], "hertz-e0.5 (--set restitution=0.5)"),
          ("B", "mu0.1-e1", [], "mu0.1-e1"), ("B", "mu0.3-e1", [], "mu0.3-e1"), ("B", "mu0.5-e1", [], "mu0.5-e1"),
          ("C", "mu_r0", [], "mu_r0"), ("C", "mu_r0.1", [], "mu_r0.1"), ("C", "mu_r0.2", [], "mu_r0.2")]
DRAWDOWN = "D-drawdown-reduced.json"


def scene_path(name):
    return os.path.join(ROOT, "scenes", name)


def sets_args(sets):
    return [a for s in sets for a in ("--set", s)]


def peer_curve(code, kind, case, sets, folder):
    """The peer's metrics, or the refusal message of `demtrace deck`."""
    proc = peerlib.demtrace(BINARY, "deck", scene_path(SCENES[kind]), "--case", case, *sets_args(sets), "--code",
                            code, "--output", folder, check=False)
    if proc.returncode != 0:
        return None, proc.stderr.strip()
    peerlib.run_deck(code, folder)
    series_csv = os.path.join(folder, "series.csv")
    peerlib.demtrace(BINARY, "import", os.path.join(folder, "out.dump"), "--code", code, "--csv", series_csv)
    return peerlib.peer_probes(peerlib.read_csv(series_csv), kind), None


# scene C's file has no overlap probe; the comparison adds it
EXTRA_KPIS = {"C": ['output.kpis=["particle[0].omega_deg","particle[0].vx","particle[0].vy",'
                    '"contact.overlap_ratio","contact.normal_force","contact.tangential_spring"]']}


def demtrace_curve(binary, kind, case, sets, convention, out_csv):
    sets = sets + EXTRA_KPIS.get(kind, [])
    peerlib.demtrace(binary, "run", scene_path(SCENES[kind]), "--case", case, *sets_args(sets), "--set",
                     f"convention={convention}", "--no-trace", "--quiet", "--csv", out_csv)
    series = peerlib.read_csv(out_csv)
    sample_dt = series["time"][1] - series["time"][0]
    return peerlib.demtrace_probes(series), sample_dt


def fmt(x):
    return f"{x:.6g}"


def pct(x):
    if x is None:
        return "≈ 0 (both < 1e-9)"
    return f"{100 * x:+.3g} %" if x != 0 else "0"


def delta(a, b):
    """The relative difference, or None when both values are round-off zeros
    (a sphere at rest on C's mu_r0.2 slope: |omega| ~ 1e-14 deg/s)."""
    if max(abs(a), abs(b)) < 1e-9:
        return None
    return peerlib.relative(a, b)


def curves_section(work, variants, lines):
    lines.append("## Scenes A, B and C: the curves\n")
    lines.append("Each case: LIGGGHTS' value, then each demtrace variant's with its relative difference from "
                 "LIGGGHTS, then LAMMPS' with the first variant's difference from it. Δ = (demtrace − peer) / "
                 "|peer|.\n")
    worst = {label: [] for label, _, _ in variants}
    for kind, case, sets, label in CURVES:
        tag = f"{kind}-{label.split()[0]}"
        ours = []
        for k, (_, binary, convention) in enumerate(variants):
            probes, sample_dt = demtrace_curve(binary, kind, case, sets, convention,
                                               os.path.join(work, f"{tag}-{k}-{convention}.csv"))
            ours.append(peerlib.metrics(kind, probes, sample_dt))
        peers, refusals = {}, {}
        for code in ("liggghts", "lammps"):
            probes, refusal = peer_curve(code, kind, case, sets, os.path.join(work, f"{tag}-{code}"))
            if refusal:
                refusals[code] = refusal
            else:
                peers[code] = peerlib.metrics(kind, probes, sample_dt)
        lines.append(f"### {kind}, {label}\n")
        lines.append("| metric | LIGGGHTS | " + " | ".join(f"{v[0]} | Δ" for v in variants) + " | LAMMPS | Δ |")
        lines.append("|---|---|" + "---|---|" * len(variants) + "---|---|")
        peaks = [0.0] * len(variants)
        for name in ours[0]:
            lig, lmp = peers.get("liggghts", {}).get(name), peers.get("lammps", {}).get(name)
            row = [name, fmt(lig) if lig is not None else "–"]
            for k, metrics in enumerate(ours):
                row += [fmt(metrics[name]), pct(delta(metrics[name], lig)) if lig is not None else "–"]
                if lig is not None and name.startswith("peak") and delta(metrics[name], lig) is not None:
                    peaks[k] = max(peaks[k], abs(delta(metrics[name], lig)))
            row += [fmt(lmp), pct(delta(ours[0][name], lmp))] if lmp is not None else ["–", "–"]
            lines.append("| " + " | ".join(row) + " |")
        for code, refusal in refusals.items():
            lines.append(f"\n{code}: not run; `demtrace deck` refused: `{refusal}`")
        lines.append("")
        if "liggghts" in peers:
            for k, (variant, _, _) in enumerate(variants):
                worst[variant].append((f"{kind} {label}", peaks[k]))
    lines.append("Largest relative difference of a peak value against LIGGGHTS:\n")
    lines.append("| case | " + " | ".join(v[0] for v in variants) + " |")
    lines.append("|---|" + "---|" * len(variants))
    for k, (case, _) in enumerate(worst[variants[0][0]]):
        lines.append(f"| {case} | " + " | ".join(f"{worst[v[0]][k][1]:.3g}" for v in variants) + " |")
    lines.append("")


def drawdown_section(work, variants, lines):
    scene = scene_path(DRAWDOWN)
    folder = os.path.join(work, "D-liggghts")
    dt, settle, duration = 2e-5, 0.5, 1.6  # the scene's time step, t_open and duration
    steps = {"settled (t = 0.5 s)": round(settle / dt), "end (t = 1.6 s)": round(duration / dt)}
    dump = os.path.join(folder, "out.dump")
    before = peerlib.deck_text(folder)
    peerlib.demtrace(BINARY, "deck", scene, "--code", "liggghts", "--output", folder)
    if before == peerlib.deck_text(folder) and peerlib.last_dump_step(dump) == steps["end (t = 1.6 s)"]:
        print("draw-down: LIGGGHTS dump of this very deck found, not run again", flush=True)
        peer_note = "LIGGGHTS' dump of this deck was reused from an earlier run of the script"
    else:
        print("draw-down: LIGGGHTS run ...", flush=True)
        started = datetime.datetime.now()
        peerlib.run_deck("liggghts", folder, timeout=4 * 3600)
        peer_note = f"LIGGGHTS ran {(datetime.datetime.now() - started).total_seconds():.0f} s on one core"
    table = {}
    for when, step in steps.items():
        positions = os.path.join(work, f"D-liggghts-{step}.csv")
        peerlib.demtrace(BINARY, "import", dump, "--code", "liggghts", "--step", str(step), "--output", positions)
        table[("LIGGGHTS", when)] = peerlib.kpis(BINARY, positions, scene)
    for k, (variant, binary, convention) in enumerate(variants):
        print(f"draw-down: {variant} ...", flush=True)
        trace = os.path.join(work, f"D-{k}-{convention}.db")
        peerlib.demtrace(binary, "run", scene, "--set", f"convention={convention}", "--trace", trace, "--force",
                         "--quiet")
        for when, step in steps.items():
            positions = os.path.join(work, f"D-{k}-{convention}-{step}.csv")
            peerlib.export_positions(binary, trace, step, positions)
            table[(variant, when)] = peerlib.kpis(BINARY, positions, scene)
    lines.append("## Draw-down, D-drawdown-reduced (1,750 pellets, Hertz–Mindlin + rolling)\n")
    lines.append(f"Identical initial positions (the scene's seeded packing, written exactly into the deck's data "
                 f"file); {peer_note}. KPIs by `demtrace kpi --positions` on the positions of each code (so the "
                 f"kinetic energy density is 0 for all and left out). Δ is relative to LIGGGHTS.\n")
    for when in steps:
        lines.append(f"### {when}\n")
        lines.append("| KPI | LIGGGHTS | " + " | ".join(f"{v[0]} | Δ" for v in variants) + " |")
        lines.append("|---|---|" + "---|---|" * len(variants))
        for name, lig in table[("LIGGGHTS", when)].items():
            if name.startswith("kinetic_energy"):
                continue
            row = [name, fmt(lig)]
            for variant, _, _ in variants:
                v = table[(variant, when)].get(name)
                row += [fmt(v), pct(delta(v, lig))] if v is not None else ["–", "–"]
            lines.append("| " + " | ".join(row) + " |")
        lines.append("")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--work", default="/tmp/demtrace-peer")
    parser.add_argument("--output", default=os.path.join(ROOT, "docs", "results-peers.md"))
    parser.add_argument("--no-drawdown", action="store_true")
    parser.add_argument("--proposed", metavar="BINARY",
                        help="a demtrace built with a proposed physics change: adds its liggghts convention")
    args = parser.parse_args()
    variants = [("demtrace liggghts", BINARY, "liggghts"), ("demtrace edem", BINARY, "edem")]
    if args.proposed:
        variants.append(("demtrace liggghts, proposed", os.path.abspath(args.proposed), "liggghts"))
    os.makedirs(args.work, exist_ok=True)
    for code in peerlib.PROGRAMS:
        peerlib.ensure_peer(code)
    lines = ["# demtrace against LIGGGHTS and LAMMPS\n",
             f"Made by `{' '.join(['/usr/bin/python3', 'scripts/peer/run-peer.py'] + sys.argv[1:])}` "
             f"(DEMTRACE={BINARY}) on {datetime.date.today()} with Debian's "
             "LIGGGHTS 3.8.0 and LAMMPS 29 Sep 2021 (docs/peers.md explains the decks). For one case by hand:\n",
             "    demtrace deck scenes/A-normal-collision.json --case hertz-e0.1 --code liggghts --output a",
             "    (cd a && liggghts -in in.deck)",
             "    demtrace import a/out.dump --code liggghts --csv a-liggghts.csv",
             "    demtrace run scenes/A-normal-collision.json --case hertz-e0.1 --set convention=liggghts "
             "--no-trace --csv a-demtrace.csv\n"]
    if args.proposed:
        lines.append("\"proposed\" is demtrace built with the Coulomb-limit fix of docs/peers.md (μ_s in the "
                     "liggghts convention's limit), not the tree's physics.\n")
    curves_section(args.work, variants, lines)
    if not args.no_drawdown:
        drawdown_section(args.work, variants + [("demtrace pfc", BINARY, "pfc")], lines)
    with open(args.output, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
