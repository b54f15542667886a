"""A trace opened read-only: its runs and their identity, step hashes, KPI
series and final KPIs, events, and any snapshot decoded (snapshot.py). The
tables and columns are those of docs/trace-schema.md; this module adds no
meaning to them.
"""
import math
import sqlite3

import numpy as np

from .snapshot import Snapshot

SCHEMA_VERSION = 1
HASH_COLUMNS = ("state_hash", "positions_hash", "velocities_hash", "rotations_hash", "walls_hash",
                "contacts_hash")
HASHES = np.dtype([("step", "<i8"), ("time", "<f8")] + [(c, "<u8") for c in HASH_COLUMNS])


class TraceError(ValueError):
    """A file that is not a trace this reader understands, or a run or step it does not hold."""


def unsigned(value):
    """A hash as stored (the signed reinterpretation of its 64 bits) as the unsigned value."""
    return value & 0xFFFFFFFFFFFFFFFF


class Trace:
    """with Trace("c.db") as t: t.runs(), t.snapshot(1, 5000).positions ..."""

    def __init__(self, path):
        self.path = path
        try:
            self.db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
            version = self.db.execute("PRAGMA user_version").fetchone()[0]
        except sqlite3.Error as e:
            raise TraceError(f"{path}: cannot open the trace: {e}") from None
        if version != SCHEMA_VERSION:
            self.db.close()
            raise TraceError(f"{path}: schema version {version}, this reader reads version {SCHEMA_VERSION}")
        self.db.row_factory = sqlite3.Row

    def close(self):
        self.db.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _rows(self, sql, *args):
        return self.db.execute(sql, args).fetchall()

    def runs(self):
        """Every run's row of `runs` as a dict (identity, build, status), by id;
        the seed as stored (signed)."""
        return [dict(r) for r in self._rows("SELECT * FROM runs ORDER BY id")]

    def run(self, run=1):
        rows = self._rows("SELECT * FROM runs WHERE id = ?", run)
        if not rows:
            raise TraceError(f"{self.path}: no run {run}")
        return dict(rows[0])

    def step_hashes(self, run=1):
        """The steps rows as a structured array: step, time and the six hashes as uint64."""
        self.run(run)
        rows = self._rows(f"SELECT step, time, {', '.join(HASH_COLUMNS)} FROM steps WHERE run = ? ORDER BY step",
                          run)
        return np.array([(r[0], r[1], *(unsigned(v) for v in tuple(r)[2:])) for r in rows], dtype=HASHES)

    def kpi_series(self, run=1):
        """{name: (steps, times, values)} as numpy arrays; a NULL value (a NaN KPI) is NaN."""
        self.run(run)
        series = {}
        for name, step, time, value in self._rows(
                "SELECT name, step, time, value FROM kpi_series WHERE run = ? ORDER BY name, step", run):
            series.setdefault(name, []).append((step, time, math.nan if value is None else value))
        return {name: (np.array([r[0] for r in rows], dtype=np.int64), np.array([r[1] for r in rows]),
                       np.array([r[2] for r in rows])) for name, rows in series.items()}

    def kpi_final(self, run=1):
        """{name: value} of the run's final KPIs (NaN for NULL)."""
        self.run(run)
        return {name: math.nan if value is None else value
                for name, value in self._rows("SELECT name, value FROM kpi_final WHERE run = ? ORDER BY name", run)}

    def events(self, run=1):
        """The run's events in the order recorded: dicts of step, time, kind, message."""
        self.run(run)
        return [dict(r) for r in self._rows("SELECT step, time, kind, message FROM events WHERE run = ? ORDER BY id",
                                            run)]

    def snapshot_steps(self, run=1):
        self.run(run)
        return [r[0] for r in self._rows("SELECT step FROM snapshots WHERE run = ? ORDER BY step", run)]

    def snapshot(self, run=1, step=None):
        """The snapshot at `step` (default: the run's last) decoded."""
        steps = self.snapshot_steps(run)
        if not steps:
            raise TraceError(f"{self.path}: run {run} has no snapshot")
        step = steps[-1] if step is None else step
        rows = self._rows("SELECT format, data FROM snapshots WHERE run = ? AND step = ?", run, step)
        if not rows:
            raise TraceError(f"{self.path}: run {run} has no snapshot at step {step}; it has {steps}")
        if rows[0][0] != 1:
            raise TraceError(f"{self.path}: run {run} step {step}: snapshot format {rows[0][0]}, this reader reads 1")
        snapshot = Snapshot(rows[0][1])
        if snapshot.step != step:
            raise TraceError(f"{self.path}: run {run}: the snapshot row at step {step} holds step {snapshot.step}")
        return snapshot
