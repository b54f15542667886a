"""demtrace's figures and report, drawn from traces (docs/figures.md).

One module per figure family; each has draw(...) -> matplotlib Figure and is
reached from the command line as `python3 -m figures FAMILY ...` (see
__main__.py). Traces are read with Python's sqlite3 (tracedb.py); the
drawing uses matplotlib's Agg backend, so no display is needed.
"""
