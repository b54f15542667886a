"""The CSV files the figures read (a bench's scaling table, bisect's
--series): columns by name, every value a number; errors name the file, the
line and what was expected."""
import csv


class CsvError(Exception):
    pass


def column_name(header):
    """A column's name without its unit: "x [m]" -> "x" (demtrace's headers, docs/cli.md)."""
    return header.split(" [", 1)[0]


def read_columns(path, required):
    """{column: [float]} for every column; `required` must be among them."""
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            reader.fieldnames = [column_name(c) for c in reader.fieldnames or []]
            header = reader.fieldnames
            missing = [c for c in required if c not in header]
            if missing:
                raise CsvError(f"{path}:1: missing column{'s' if len(missing) > 1 else ''} "
                               f"{', '.join(missing)}; expected a header with {','.join(required)}")
            columns = {c: [] for c in header}
            for line, row in enumerate(reader, start=2):
                for c in header:
                    try:
                        columns[c].append(float(row[c]))
                    except (TypeError, ValueError):
                        raise CsvError(f"{path}:{line}: column {c}: expected a number, got {row[c]!r}")
    except OSError as e:
        raise CsvError(f"{path}: cannot read it: {e.strerror}; expected a CSV with the columns {','.join(required)}")
    except (UnicodeDecodeError, csv.Error):
        raise CsvError(f"{path}: not a CSV (not text); expected a CSV with the columns {','.join(required)}")
    if not columns[required[0]]:
        raise CsvError(f"{path}: no rows after the header; expected at least one")
    return columns
