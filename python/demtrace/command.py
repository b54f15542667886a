"""Running the demtrace command from Python: a scene into a trace, and a
bisect of two traces. Plain subprocess calls of the command; its output
is returned as it printed it, with the first differing step parsed.
"""
import os
import re
import shutil
import subprocess


class CommandError(RuntimeError):
    """demtrace exited with an error; the message is its stderr."""


def find_demtrace(demtrace=None):
    """The command: `demtrace`, else $DEMTRACE, else the one on PATH."""
    found = demtrace or os.environ.get("DEMTRACE") or shutil.which("demtrace")
    if not found:
        raise CommandError("demtrace is not on PATH; install it (meson install) or set DEMTRACE")
    return found


def call(*args, demtrace=None, ok=(0,)):
    proc = subprocess.run([find_demtrace(demtrace), *map(str, args)], capture_output=True, text=True)
    if proc.returncode not in ok:
        raise CommandError(f"demtrace {' '.join(map(str, args))} exited {proc.returncode}: {proc.stderr.strip()}")
    return proc


def run_scene(scene, trace, *options, demtrace=None):
    """`demtrace run SCENE --trace TRACE --force OPTIONS...`; returns the trace's path."""
    call("run", scene, "--trace", trace, "--force", "--quiet", *options, demtrace=demtrace)
    return trace


class BisectResult:
    """identical: the runs agree; first_step: the first differing step (None
    when identical); output: what bisect printed; status: its exit status."""

    def __init__(self, proc):
        self.status, self.output = proc.returncode, proc.stdout
        found = re.search(r"^FIRST DIFFERING STEP: (\d+)", proc.stdout, re.M)
        self.first_step = int(found.group(1)) if found else None
        self.identical = proc.returncode == 0 and self.first_step is None


def bisect(a, b, *options, demtrace=None):
    """`demtrace bisect A B OPTIONS...` (exit 0 identical, 1 differing)."""
    return BisectResult(call("bisect", a, b, *options, demtrace=demtrace, ok=(0, 1)))
