#!/usr/bin/python3
"""The spread of a chaotic golden's KPIs, from which its cross-build
tolerances are derived (golden/README.md, "Tolerances").

    /usr/bin/python3 scripts/golden_spread.py DEMTRACE NAME RUNS -- RUN ARGS...

Runs the golden's command RUNS times, each from another starting bed: the
generator's seed set to 2, 3, ... (`--set seed=K`; the golden's own is 1). That is the spread a
build of another compiler or with FMA contraction meets: a position one ULP
apart flips one of the loose generator's overlap tests, and from there the
generator draws another bed. (Flipping one bit of the golden's own bed
instead, `--perturb 0:P:x`, gives a spread four to ten times narrower on
the settled bed's voidage and density: the bed keeps the memory of its
pour; an FMA build's voidage lies 9.4 of those standard deviations away,
measured on 2026-12-18.) Writes
golden/spread-NAME.json: per final KPI the runs' values, mean, standard
deviation, min and max. Two runs at a time (the machine's two cores).
"""
import concurrent.futures
import json
import math
import os
import sqlite3
import subprocess
import sys
import tempfile


def final_kpis(path):
    db = sqlite3.connect(path)
    try:
        return dict(db.execute("SELECT name, value FROM kpi_final WHERE value IS NOT NULL"))
    finally:
        db.close()


def main(argv):
    demtrace, name, runs = argv[0], argv[1], int(argv[2])
    args = argv[argv.index("--") + 1:]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    golden = os.path.join(root, "golden", name + ".db")
    with tempfile.TemporaryDirectory() as tmp:
        def one(k):
            trace = os.path.join(tmp, f"{k}.db")
            subprocess.run([demtrace, "run", *args, "--set", f"seed={k + 2}", "--trace", trace, "--quiet"],
                           cwd=root, check=True)
            return f"seed={k + 2}", final_kpis(trace)
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
            results = list(pool.map(one, range(runs)))
    reference = final_kpis(golden)
    kpis = {}
    for kpi in sorted(reference):
        values = [r[kpi] for _, r in results if kpi in r]
        if len(values) < 2:
            continue
        mean = sum(values) / len(values)
        sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (len(values) - 1))
        kpis[kpi] = {"golden": reference[kpi], "values": values, "mean": mean, "sd": sd,
                     "min": min(values), "max": max(values)}
    out = {"golden": name, "runs": runs, "variants": [p for p, _ in results], "command": args, "kpis": kpis}
    path = os.path.join(root, "golden", f"spread-{name}.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    for kpi, s in kpis.items():
        print(f"{kpi:45s} golden {s['golden']:.6g}  mean {s['mean']:.6g}  sd {s['sd']:.3g}  "
              f"[{s['min']:.6g}, {s['max']:.6g}]")
    print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1:])
