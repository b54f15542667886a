"""demtrace from Python: read a trace (runs, identity, step hashes, KPIs,
events, snapshots as numpy arrays) and run the command (a scene, a bisect).
python/README.md shows its use; the formats are docs/trace-schema.md's.
"""
from .command import BisectResult, CommandError, bisect, run_scene
from .snapshot import Snapshot, SnapshotError
from .trace import Trace, TraceError

__all__ = ["Trace", "TraceError", "Snapshot", "SnapshotError", "run_scene", "bisect", "BisectResult",
           "CommandError"]
