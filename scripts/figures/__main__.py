"""python3 -m figures FAMILY ...: one figure from a trace (or a CSV) into a
PNG, or the HTML report. Run with PYTHONPATH=scripts (scripts/figures.sh
does); `demtrace report` runs the `report` command."""
import argparse
import sys

try:
    import matplotlib  # noqa: F401  (checked first: the one dependency beyond the standard library)
except ImportError:
    sys.exit("figures: matplotlib is missing; install Debian's python3-matplotlib (bash scripts/setup.sh) "
             "and run under /usr/bin/python3")

from . import audit, collisions, drawdown, growth, peerseries, plot, report, rolling, scaling
from .csvfile import CsvError
from .outfile import OutFileError
from .tracedb import Trace, TraceError

EXAMPLE = "PYTHONPATH=scripts /usr/bin/python3 -m figures"
PEER_HELP = ("a peer code's run of the same scene, a dump through demtrace import --csv, drawn beside the "
             "runs (repeatable; docs/figures.md, \"Peer series\")")


def with_trace(draw):
    def run(args):
        trace = Trace(args.trace)
        try:
            runs = [r for r in trace.runs() if not args.run or r.id == args.run]
            if args.run and not runs:
                raise TraceError(f"{args.trace}: no run {args.run}; demtrace info {args.trace} lists the runs")
            return draw(trace, runs, args)
        finally:
            trace.close()
    return run


COMMANDS = {
    "collisions": ("scenes A and B: normal force against time and overlap, overlap and velocity against time",
                   "a.db docs/figures/A-hertz.png --cases hertz",
                   with_trace(lambda t, runs, a: collisions.draw(t, runs, a.cases, peerseries.load(a.peer, runs)))),
    "rolling": ("scene C: angular velocity and rolling torque per mu_r, with the rigid-body line",
                "c.db docs/figures/C-rolling.png",
                with_trace(lambda t, runs, a: rolling.draw(t, runs, peerseries.load(a.peer, runs)))),
    "drawdown": ("scene D: side view of the final state with the repose images, windows, edges, fits, angles",
                 "out/D-pellets.db docs/figures/D-pellets.png --demtrace build/src/cli/demtrace",
                 with_trace(lambda t, runs, a: drawdown.draw(t, runs, a.demtrace))),
    "audit": ("demtrace audit's trace: KPI spread per mode and thread count",
              "out/audit-reduced.db docs/figures/audit.png", with_trace(lambda t, runs, a: audit.draw(t, runs))),
    "scaling": ("the scaling study's CSV: minutes per simulated second (and per 1000 particles) against particles",
                "scaling.csv docs/figures/scaling.png", lambda a: scaling.draw(a.trace)),
    "growth": ("bisect --tol --series CSV: growth of the difference between two runs",
               "growth.csv docs/figures/growth.png --tol 1e-6", lambda a: growth.draw(a.trace, a.tol)),
}


def parser():
    p = argparse.ArgumentParser(prog="figures", description="demtrace's figures (docs/figures.md)",
                                epilog=f"example:\n  {EXAMPLE} rolling c.db c.png",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (summary, example, _) in COMMANDS.items():
        c = sub.add_parser(name, help=summary, description=summary, epilog=f"example:\n  {EXAMPLE} {name} {example}",
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        source = "CSV" if name in ("scaling", "growth") else "TRACE"
        c.add_argument("trace", metavar=source, help=f"the {source.lower()} file to read")
        c.add_argument("output", metavar="OUT.png", help="the PNG to write")
        if source == "TRACE":
            c.add_argument("--run", type=int, default=0, help="only this run (default: every run that applies)")
        if name == "collisions":
            c.add_argument("--cases", help="only the cases whose name starts with this (e.g. hertz)")
        if name in ("collisions", "rolling"):
            c.add_argument("--peer", action="append", default=[], metavar="LABEL=SERIES.csv", help=PEER_HELP)
        if name == "drawdown":
            c.add_argument("--demtrace", help="the demtrace binary that exports the final state "
                           "(default: $DEMTRACE, else build/src/cli/demtrace)")
        if name == "growth":
            c.add_argument("--tol", type=float, help="the tolerance bisect was given, drawn as a line (m)")
    r = sub.add_parser("report", help="one self-contained HTML page of a trace (what demtrace report runs)",
                       epilog=f"example:\n  {EXAMPLE} report a.db --output a.html",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("trace", metavar="TRACE")
    r.add_argument("--output", default="report.html", help="the HTML file (default report.html)")
    r.add_argument("--demtrace", help="the demtrace binary (for the draw-down's final state)")
    r.add_argument("--peer", action="append", default=[], metavar="LABEL=SERIES.csv", help=PEER_HELP)
    return p


def main(argv):
    args = parser().parse_args(argv)
    name = "demtrace report" if args.command == "report" else f"figures {args.command}"
    try:
        if args.command == "report":
            size = report.write(args.trace, args.output, args.demtrace, args.peer)
            print(f"{args.output}: report of {args.trace} ({size // 1024} KiB)")
        else:
            plot.save(COMMANDS[args.command][2](args), args.output)
            print(f"{args.output}: {args.command} figure of {args.trace}")
    except (TraceError, CsvError, OutFileError) as err:
        print(f"{name}: {err}", file=sys.stderr)
        return 2
    except OSError as err:
        print(f"{name}: {err.filename}: {err.strerror}", file=sys.stderr)
        return 2
    return 0


sys.exit(main(sys.argv[1:]))
