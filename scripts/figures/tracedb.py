"""Reading a demtrace trace (docs/trace-schema.md) with Python's sqlite3.

The file is opened read-only, so a figure never changes a trace. Errors are
one line naming the file and saying what was expected (TraceError)."""
import json
import os
import sqlite3


class TraceError(Exception):
    pass


class Run:
    """One row of `runs`, with the scene as loaded from its canonical text."""

    def __init__(self, row):
        self.__dict__.update(row)
        self.scene = json.loads(self.scene_text) if self.scene_text else {}

    @property
    def label(self):
        return self.case_name or f"run {self.id}"


class Trace:
    def __init__(self, path):
        self.path = path
        if not os.path.exists(path):
            raise TraceError(f"{path}: no such file; expected a trace written by demtrace run")
        try:
            self.db = sqlite3.connect(f"file:{os.path.abspath(path)}?mode=ro", uri=True)
            self.db.row_factory = sqlite3.Row
            tables = {r[0] for r in self.db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        except sqlite3.DatabaseError as e:
            raise TraceError(f"{path}: not a trace ({e}); expected a trace written by demtrace run")
        if not {"runs", "kpi_series", "kpi_final"} <= tables:
            raise TraceError(f"{path}: not a trace (no runs, kpi_series or kpi_final table); "
                             "expected a trace written by demtrace run")
        self.tables = tables

    def close(self):
        self.db.close()

    def runs(self):
        """Every run, with its wall time (stats.wall_milliseconds; None in a
        trace from before it was recorded)."""
        wall = ("(SELECT value FROM stats WHERE stats.run = runs.id AND name = 'wall_milliseconds')"
                if "stats" in self.tables else "NULL")
        return [Run(dict(r)) for r in self.db.execute(f"SELECT *, {wall} AS wall_milliseconds FROM runs ORDER BY id")]

    def series(self, run, name):
        """(times in s, values) of a KPI series; NaN for NULL."""
        rows = self.db.execute("SELECT time, value FROM kpi_series WHERE run = ? AND name = ? ORDER BY step",
                               (run, name)).fetchall()
        return [r[0] for r in rows], [float("nan") if r[1] is None else r[1] for r in rows]

    def series_names(self, run):
        return [r[0] for r in self.db.execute("SELECT DISTINCT name FROM kpi_series WHERE run = ? ORDER BY name",
                                              (run,))]

    def finals(self, run):
        """{name: (value, details or None)} of a run's final KPIs, in recorded order."""
        out = {}
        for r in self.db.execute("SELECT name, value, details FROM kpi_final WHERE run = ? ORDER BY rowid", (run,)):
            value = float("nan") if r[1] is None else r[1]
            out[r[0]] = (value, json.loads(r[2]) if r[2] else None)
        return out

    def last_snapshot_step(self, run):
        if "snapshots" not in self.tables:
            return None
        return self.db.execute("SELECT max(step) FROM snapshots WHERE run = ?", (run,)).fetchone()[0]

    def reports(self):
        """(kind, created, text) of the reports a tool stored (audit)."""
        if "reports" not in self.tables:
            return []
        return [tuple(r) for r in self.db.execute("SELECT kind, created, text FROM reports ORDER BY id")]


def require_runs(trace, runs, what):
    if not runs:
        raise TraceError(f"{trace.path}: {what}")
    return runs
