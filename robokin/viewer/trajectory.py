"""Trajectory files for the viewer: CSV rows of q (SI)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from robokin.errors import JointError
from robokin.limits import MAX_CSV_BYTES, MAX_CSV_ROWS, MAX_MEASURED_VALUE
from robokin.textfile import csv_cells, read_text


def q_rows_from_csv(path: str | Path) -> np.ndarray:
    """Read (N, n) joint values from a CSV file.

    A header row is optional; if it names columns ``q1..qn`` only those are
    used (so a measurement file works too), else every column is a joint.

    Raises:
        JointError: Missing file, non-numeric or ragged rows, no rows.
    """
    source = str(path)
    text = read_text(path, JointError, MAX_CSV_BYTES)  # bounded, UTF-8 checked
    rows = []
    for line_no, line in enumerate(io.StringIO(text, newline=None), 1):
        row = csv_cells(line.rstrip("\n"), JointError, source, line_no)
        if row and any(c.strip() for c in row):
            rows.append(row)
            if len(rows) > MAX_CSV_ROWS + 1:
                raise JointError(f"more than {MAX_CSV_ROWS} rows (the limit)", source=source)
    if not rows:
        raise JointError("no rows", source=source)
    cols = None
    first = [c.strip() for c in rows[0]]
    try:
        [float(c) for c in first]
    except ValueError:
        names = [c.lower() for c in first]
        qs = [k for k, c in enumerate(names) if c.startswith("q") and c[1:].isdigit()]
        cols = sorted(qs, key=lambda k: int(names[k][1:])) or None
        rows = rows[1:]
    out = []
    for line, row in enumerate(rows, 2 if cols is not None else 1):
        try:
            values = [row[k] for k in cols] if cols else row
            out.append([float(v) for v in values])
        except (ValueError, IndexError) as err:
            raise JointError(
                f"not a row of numbers: {row[:8]}", source=source, where=f"line {line}"
            ) from err
    widths = {len(r) for r in out}
    if not out or len(widths) != 1:
        raise JointError("rows must all have the same number of values", source=source)
    Q = np.array(out)
    if not np.all(np.isfinite(Q)) or np.abs(Q).max() > MAX_MEASURED_VALUE:
        raise JointError(f"values must be finite and at most {MAX_MEASURED_VALUE:g}", source=source)
    return Q
