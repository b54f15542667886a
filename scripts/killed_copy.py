"""A copy of a trace as a run killed just after its snapshot at a step would
leave it, for the tests and benchmarks that resume a run from the middle:
the rows after that step gone (steps, snapshots, KPI samples, events), no
final KPIs and no statistics (an older build's kill, without the wall
time), status running and no end. The state and hashes up to the step are
the source's. Standard library only."""
import json
import shutil
import sqlite3


def killed_copy(source, path, step, duration=None, threads=None):
    """Copy `source` to `path` as killed after its snapshot at `step`. With
    `duration` (s) the recorded scene ends there; with `threads` the resume
    runs on that many (the run's recorded thread count)."""
    shutil.copy(source, path)
    db = sqlite3.connect(path)
    for table in ("steps", "snapshots", "kpi_series", "events"):
        db.execute(f"DELETE FROM {table} WHERE step > ?", (step,))
    db.execute("DELETE FROM stats")
    db.execute("DELETE FROM kpi_final")
    db.execute("UPDATE runs SET status = 'running', ended_utc = NULL")
    if threads is not None:
        db.execute("UPDATE runs SET threads = ?", (threads,))
    if duration is not None:
        (text,) = db.execute("SELECT scene_text FROM runs").fetchone()
        scene_json = json.loads(text)
        scene_json["duration"] = duration
        db.execute("UPDATE runs SET scene_text = ?", (json.dumps(scene_json, sort_keys=True),))
    db.commit()
    db.close()
    return path
