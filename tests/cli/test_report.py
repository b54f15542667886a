"""demtrace report, checked as a person would see it: the page is loaded in
Debian's headless Chromium, driven through chromedriver's WebDriver HTTP API
(urllib, no client library), and JavaScript run in the page asserts that
the figures are there and decoded and that the KPI table holds the trace's
values. Without Chromium the browser test skips, saying so; under
DT_REQUIRE_TOOLS=1 (scripts/test.sh, so CI, which installs it with
scripts/setup.sh --all) that skip is a failure."""
import contextlib
import json
import os
import socket
import sqlite3
import subprocess
import time
import urllib.error
import urllib.request

import clitest
from clitest import run, scene

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
GOLDEN_D = os.path.join(clitest.SOURCE, "golden", "D-drawdown-reduced.db")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-dev-shm-usage"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def call(base, method, path, body=None, timeout=60):
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=timeout) as r:
            return json.load(r)["value"]
    except urllib.error.HTTPError as e:
        raise AssertionError(f"WebDriver {method} {path}: {e.code} {e.read().decode()[:500]}")


@contextlib.contextmanager
def browser(tmp):
    """A WebDriver session of headless Chromium; yields (base URL, session id)."""
    for binary in (CHROMIUM, CHROMEDRIVER):
        if not os.access(binary, os.X_OK):
            clitest.skip(f"{binary} is not installed (bash scripts/setup.sh --all installs chromium and "
                         "chromium-driver)")
    port = free_port()
    log = open(os.path.join(tmp, "chromedriver.log"), "w")
    driver = subprocess.Popen([CHROMEDRIVER, f"--port={port}", "--allowed-ips=127.0.0.1"], stdout=log,
                              stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                if call(base, "GET", "/status", timeout=5)["ready"]:
                    break
            except (urllib.error.URLError, ConnectionError, AssertionError):
                pass
            assert time.monotonic() < deadline and driver.poll() is None, "chromedriver did not start"
            time.sleep(0.2)
        options = {"binary": CHROMIUM, "args": FLAGS + [f"--user-data-dir={os.path.join(tmp, 'profile')}"]}
        session = call(base, "POST", "/session",
                       {"capabilities": {"alwaysMatch": {"browserName": "chrome", "goog:chromeOptions": options}}},
                       timeout=120)["sessionId"]
        try:
            yield base, session
        finally:
            call(base, "DELETE", f"/session/{session}")
    finally:
        driver.terminate()
        driver.wait(timeout=30)
        log.close()


def page_facts(base, session, path):
    call(base, "POST", f"/session/{session}/url", {"url": "file://" + os.path.abspath(path)})
    script = """
        const imgs = Array.from(document.images).map(i => ({id: i.id, complete: i.complete,
            width: i.naturalWidth, height: i.naturalHeight, inline: i.src.startsWith('data:image/png;base64,')}));
        const kpis = {};
        document.querySelectorAll('#kpis tr[data-kpi]').forEach(tr => {
            kpis[tr.dataset.kpi] = Array.from(tr.querySelectorAll('td[data-run]')).map(td => td.dataset.value || null);
        });
        const runs = document.querySelectorAll('#identity tr:first-child th').length - 1;
        const missing = Array.from(document.querySelectorAll('.note')).map(p => p.textContent);
        const wall = Array.from(document.querySelectorAll('#identity tr')).filter(
            tr => tr.cells[0].textContent === 'wall time').map(tr => Array.from(tr.cells).slice(1).map(
            td => td.textContent))[0] || null;
        return {title: document.title, imgs, kpis, runs, missing, wall};"""
    # images decode asynchronously: wait until every one is complete
    for _ in range(50):
        facts = call(base, "POST", f"/session/{session}/execute/sync", {"script": script, "args": []})
        if all(i["complete"] for i in facts["imgs"]):
            return facts
        time.sleep(0.1)
    return facts


def trace_finals(path):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        return {name: value for name, value in db.execute("SELECT name, value FROM kpi_final WHERE run = 1")}
    finally:
        db.close()


def test_report_in_headless_chromium(tmp):
    drawdown = os.path.join(tmp, "d.html")
    _, out, _ = run("report", GOLDEN_D, "--output", drawdown)
    assert out.startswith(f"{drawdown}: report of {GOLDEN_D} ("), out
    study = os.path.join(tmp, "c.db")
    run("run", scene("C-rolling-slope.json"), "--all-cases", "--set", "duration=0.4", "--trace", study, "--quiet")
    rolling = os.path.join(tmp, "c.html")
    run("report", study, "--output", rolling)
    with browser(tmp) as (base, session):
        d = page_facts(base, session, drawdown)
        c = page_facts(base, session, rolling)
    assert d["title"] == "demtrace report: D-drawdown-reduced.db", d["title"]
    assert [i["id"] for i in d["imgs"]] == ["fig-drawdown", "fig-series"], d["imgs"]
    for i in d["imgs"] + c["imgs"]:
        assert i["complete"] and i["width"] > 300 and i["height"] > 200 and i["inline"], i
    assert d["missing"] == [] and c["missing"] == [], (d["missing"], c["missing"])
    # the KPI table holds the trace's values, to the bit
    finals = trace_finals(GOLDEN_D)
    heaps = {f"angle_of_repose.{level}.{side}" for level in ("top", "bottom") for side in ("left", "right", "mean")}
    assert set(finals) == {"bulk_density.before_opening", "kinetic_energy_density.before_opening",
                           "mass_lower_compartment.before_opening", "voidage.before_opening",
                           "mass_lower_compartment.end"} | heaps, finals
    assert set(d["kpis"]) == set(finals), d["kpis"]
    for name, value in finals.items():
        assert d["kpis"][name] == [repr(value)], (name, d["kpis"][name], value)
    assert d["runs"] == 1
    # three runs of scene C, side by side, with the rolling figure
    assert c["runs"] == 3 and [i["id"] for i in c["imgs"]] == ["fig-rolling", "fig-series"], c
    # each run's wall time as its trace recorded it, "-" where its build did not record one (the golden's)
    def walls(path, runs):
        recorded = dict(clitest.rows(path, "SELECT run, value FROM stats WHERE name = 'wall_milliseconds'"))
        return [f"{recorded[k] / 1000:.1f} s" if k in recorded else "-" for k in runs]
    assert c["wall"] == walls(study, (1, 2, 3)) and d["wall"] == walls(GOLDEN_D, (1,)), (c["wall"], d["wall"])
    assert "-" not in c["wall"], c["wall"]


def test_report_errors(tmp):
    missing = os.path.join(tmp, "none.db")
    rc, _, err = run("report", missing, check=False)
    assert rc == 2 and err.strip() == f"{missing}: cannot open the trace: No such file or directory", err
    rc, _, err = run("report", check=False)
    assert rc == 2 and err.strip() == "demtrace report: expected a trace file; see demtrace report --help", err
    env = dict(os.environ, DEMTRACE_PYTHON=os.path.join(tmp, "python3"))
    proc = subprocess.run([clitest.DEMTRACE, "report", GOLDEN_D, "--output", os.path.join(tmp, "r.html")],
                          env=env, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"demtrace report: {tmp}/python3: not found; install python3 and python3-matplotlib "
        "(bash scripts/setup.sh) or set DEMTRACE_PYTHON"), proc.stderr
    env = dict(os.environ, DEMTRACE_SCRIPTS=tmp)
    proc = subprocess.run([clitest.DEMTRACE, "report", GOLDEN_D], env=env, capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.strip() == (
        f"demtrace report: {tmp}/figures/report.py: not found; set DEMTRACE_SCRIPTS to the scripts folder "
        "of the demtrace source"), proc.stderr
    # the page is written whole: nothing is left where it could not go
    page = os.path.join(tmp, "no", "r.html")
    rc, _, err = run("report", GOLDEN_D, "--output", page, check=False)
    assert rc == 2 and err.strip() == (f"demtrace report: {page}: cannot write the report: the folder "
                                       f"{tmp}/no does not exist"), err
    rc, _, err = run("report", GOLDEN_D, "--output", tmp, check=False)
    assert rc == 2 and err.strip() == f"demtrace report: {tmp}: cannot write the report: it is a folder", err
    assert os.listdir(tmp) == [], os.listdir(tmp)
    # a --peer series that is missing, or not what demtrace import --csv writes
    series = os.path.join(tmp, "lig.csv")
    needed = ("step,particle[0].radius,particle[0].x,particle[0].y,particle[0].z,particle[0].fx,particle[0].fy,"
              "particle[0].fz,particle[0].omegax,particle[0].omegay,particle[0].omegaz")
    rc, _, err = run("report", GOLDEN_D, "--output", os.path.join(tmp, "r.html"), "--peer", f"LIGGGHTS={series}",
                     check=False)
    assert rc == 2 and err.strip() == (f"demtrace report: {series}: cannot read it: No such file or directory; "
                                       f"expected a CSV with the columns {needed} (--peer LIGGGHTS: the series "
                                       "demtrace import --csv writes from the peer's dump)"), err
    open(series, "w").write("step,x,y\n0,1,2\n")
    rc, _, err = run("report", GOLDEN_D, "--output", os.path.join(tmp, "r.html"), "--peer", f"LIGGGHTS={series}",
                     check=False)
    assert rc == 2 and err.strip().startswith(f"demtrace report: {series}:1: missing columns particle[0].radius, "
                                              "particle[0].x,"), err
    assert err.strip().endswith(f"expected a header with {needed} (--peer LIGGGHTS: the series demtrace import "
                                "--csv writes from the peer's dump)"), err
    os.remove(series)
    rc, out, _ = run("report", "--help")
    assert rc == 0 and "examples:\n  demtrace report out/audit-reduced.db --output audit.html" in out


if __name__ == "__main__":
    raise SystemExit(clitest.main(globals()))
