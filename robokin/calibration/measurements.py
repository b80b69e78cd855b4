"""Measurement files (contract section 5): reading, validating, writing.

A measurement file is CSV with one header line, then one line per measured
pose: ``q1..qn`` (active joints, SI: rad or m), then ``x,y,z`` (position of
tool0 in base_link [m]) or ``x,y,z,qx,qy,qz,qw`` (full pose; unit quaternion,
Hamilton convention, scalar last). As contract section 5.1 allows, the joint
columns may instead be named by the source's joints (``joint_1,...`` for a
table), in any order, an optional ``sigma`` column [m] gives each row's
position std, and columns the format does not name are ignored with one
warning. Blank lines and lines starting with ``#`` are ignored. Every
problem raises :class:`~robokin.errors.MeasurementError` naming the file,
the line (and column) and what is wrong.

A quaternion whose norm differs from 1 by more than :data:`QUATERNION_TOL`
is rejected (it is not a rotation, or it was written with too few digits);
within the tolerance it is normalised.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robokin.errors import MeasurementError
from robokin.limits import (
    MAX_CSV_BYTES,
    MAX_CSV_COLUMNS,
    MAX_CSV_ROWS,
    MAX_MEASURED_VALUE,
)
from robokin.spatial import R_from_quaternion, quaternion_from_R  # noqa: F401 (re-exported)
from robokin.textfile import csv_cells, read_text

QUATERNION_TOL = 1e-6
MAX_FILE_BYTES = MAX_CSV_BYTES  # limits in robokin.limits
POSITION_COLUMNS = ("x", "y", "z")
QUATERNION_COLUMNS = ("qx", "qy", "qz", "qw")


@dataclass(frozen=True)
class Measurements:
    """Measured tool poses at known joint values.

    Attributes:
        Q: Joint values (l, nq), SI.
        p: Measured tool0 positions in base_link (l, 3) [m].
        R: Measured tool0 orientations (l, 3, 3), or None for position-only data.
        source: File the data came from, for messages.
        sigma: Per-row position std (l,) [m] from a ``sigma`` column, or None.
        warnings: What the reader noticed (ignored columns), one line each.
    """

    Q: np.ndarray
    p: np.ndarray
    R: np.ndarray | None = None
    source: str = "<measurements>"
    sigma: np.ndarray | None = None
    warnings: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Number of measured poses l."""
        return len(self.Q)

    @property
    def nq(self) -> int:
        """Number of joint columns."""
        return self.Q.shape[1]

    @property
    def has_orientation(self) -> bool:
        """Whether the data are full poses."""
        return self.R is not None

    @property
    def rows_per_pose(self) -> int:
        """Scalar equations per pose: 3 (position) or 6 (pose)."""
        return 6 if self.has_orientation else 3


def header(nq: int, orientation: bool) -> list[str]:
    """The column names of a measurement file."""
    cols = [f"q{k}" for k in range(1, nq + 1)] + list(POSITION_COLUMNS)
    return cols + list(QUATERNION_COLUMNS) if orientation else cols


def read_measurements(
    path: str | Path, nq: int | None = None, joint_names: list[str] | None = None
) -> Measurements:
    """Read and validate a measurement file.

    Args:
        path: The CSV file.
        nq: Expected number of joint columns (the table's active joints), or
            None to accept any.
        joint_names: The source's joint names (in q order), which may name the
            joint columns instead of ``q1..qn``.

    Raises:
        MeasurementError: Missing/unreadable file, wrong header, wrong number
            of values on a line, a value that is not a finite number, a
            non-unit quaternion, or no data lines.
    """
    text = read_text(path, MeasurementError, MAX_FILE_BYTES)
    return measurements_from_text(text, source=str(path), nq=nq, joint_names=joint_names)


def measurements_from_text(
    text: str,
    source: str = "<measurements>",
    nq: int | None = None,
    joint_names: list[str] | None = None,
) -> Measurements:
    """Parse measurement CSV text (see :func:`read_measurements`)."""
    lines, names = data_lines(text, source)
    head_line = lines[0][0]
    where = f"line {head_line}"
    n_q = sum(1 for c in names if c.startswith("q") and c[1:].isdigit())
    orientation = len(names) - n_q == 7
    expected = header(n_q, orientation)
    if (names != expected or n_q == 0) and set(POSITION_COLUMNS) <= set(names):
        return _by_column_names(lines, names, source, nq, joint_names)
    if names != expected or n_q == 0:
        kinds = "x,y,z or x,y,z,qx,qy,qz,qw"
        if any(re.match(r"^m\d+\.[xyz]$", c) for c in names):
            kinds += " (marker columns m<k>.x,... are read by robokin calibrate)"
        raise MeasurementError(
            f"bad header {','.join(names)[:120]!r}; expected q1..qn then {kinds}",
            source=source,
            where=where,
        )
    if nq is not None and n_q != nq:
        raise MeasurementError(
            f"{n_q} joint columns, but the table has {nq} active joints "
            f"(expected {','.join(header(nq, orientation))})",
            source=source,
            where=where,
        )
    data = parse_rows(lines[1:], names, source)
    if len(data) == 0:
        raise MeasurementError("no measurements after the header", source=source)
    Q, p = data[:, :n_q], data[:, n_q : n_q + 3]
    R = None
    if orientation:
        R = _rotations(data[:, n_q + 3 :], lines, source)
    return Measurements(Q=Q, p=p, R=R, source=source)


def _rotations(quat: np.ndarray, lines: list[tuple[int, str]], source: str) -> np.ndarray:
    """Rotation matrices (l, 3, 3) of unit quaternions (l, 4) xyzw, checked."""
    norm = np.linalg.norm(quat, axis=1)
    bad = np.flatnonzero(np.abs(norm - 1.0) > QUATERNION_TOL)
    if bad.size:
        k = bad[0]
        raise MeasurementError(
            f"quaternion norm {norm[k]:.9g} is not 1 (tolerance {QUATERNION_TOL:g})",
            source=source,
            where=f"line {lines[k + 1][0]}, columns qx,qy,qz,qw",
        )
    return R_from_quaternion(quat / norm[:, None])


def _by_column_names(lines, names, source, nq, joint_names) -> Measurements:
    """A file whose columns are found by name (contract 5.1): see the module docstring."""
    where = f"line {lines[0][0]}"
    col = column_index(names, source, where)
    n = len(joint_names) if joint_names is not None else nq
    if n is None:
        n = sum(1 for c in names if c.startswith("q") and c[1:].isdigit())
    by_number = [col.get(f"q{k}") for k in range(1, n + 1)]
    by_name = [col.get(j) for j in joint_names or ()]
    if joint_names and None not in by_name:
        jcols = by_name
    elif n and None not in by_number:
        jcols = by_number
    else:
        named = f"{','.join(joint_names)} (any order) or " if joint_names else ""
        raise MeasurementError(
            f"bad header {','.join(names)[:120]!r}: not a column for every joint; "
            f"expected {named}q1..q{n}",
            source=source,
            where=where,
        )
    quat = [col.get(c) for c in QUATERNION_COLUMNS]
    if any(c is not None for c in quat) and None in quat:
        raise MeasurementError("a full pose needs all of qx,qy,qz,qw", source=source, where=where)
    orientation = quat[0] is not None
    used = set(jcols) | {col[c] for c in POSITION_COLUMNS} | set(quat if orientation else ())
    sig_col = col.get("sigma")
    used |= {sig_col} - {None}
    ignored = [c for i, c in enumerate(names) if i not in used]
    data = parse_rows(lines[1:], names, source, skip=[col[c] for c in ignored])
    if len(data) == 0:
        raise MeasurementError("no measurements after the header", source=source)
    sigma = row_sigmas(data, sig_col, lines, source)
    R = _rotations(data[:, quat], lines, source) if orientation else None
    p = data[:, [col[c] for c in POSITION_COLUMNS]]
    return Measurements(data[:, jcols], p, R, source, sigma, ignored_warnings(source, ignored))


def column_index(names: list[str], source: str, where: str) -> dict[str, int]:
    """Column name -> its index in the header; a repeated name is a MeasurementError."""
    dup = sorted({c for c in names if names.count(c) > 1})
    if dup:
        raise MeasurementError(
            f"repeated columns: {', '.join(dup)[:200]}", source=source, where=where
        )
    return {c: i for i, c in enumerate(names)}


def row_sigmas(data: np.ndarray, column: int | None, lines, source: str) -> np.ndarray | None:
    """The ``sigma`` column's values (l,) [m], checked positive, or None without one."""
    if column is None:
        return None
    sigma = data[:, column]
    bad = np.flatnonzero(~(sigma > 0))
    if bad.size:
        raise MeasurementError(
            f"sigma must be positive [m], got {float(sigma[bad[0]]):g}",
            source=source,
            where=f"line {lines[1 + bad[0]][0]}, column sigma",
        )
    return sigma


def ignored_warnings(source: str, ignored: list[str]) -> tuple[str, ...]:
    """The one warning line naming the columns a reader ignored (none if none were)."""
    if not ignored:
        return ()
    return (
        f"{source}: ignored {len(ignored)} column(s) the format does not name: "
        + ", ".join(ignored)[:300],
    )


def data_lines(text: str, source: str) -> tuple[list[tuple[int, str]], list[str]]:
    """The (line number, text) of the header and data lines, and the column names.

    Raises:
        MeasurementError: No header, too many lines or columns.
    """
    lines = []
    for k, line in enumerate(io.StringIO(text, newline=None), 1):
        line = line.rstrip("\n")
        if line.strip() and not line.lstrip().startswith("#"):
            lines.append((k, line))
            if len(lines) > MAX_CSV_ROWS + 1:  # stop before the rest is split
                break
    if not lines:
        raise MeasurementError(
            "empty file: expected a header line (q1..qn,x,y,z[,qx,qy,qz,qw], or joint "
            "names and m1.x,m1.y,m1.z,...)",
            source=source,
        )
    if len(lines) - 1 > MAX_CSV_ROWS:  # before anything is allocated for them
        raise MeasurementError(f"more than {MAX_CSV_ROWS} data lines (the limit)", source=source)
    head_line, head_text = lines[0]
    names = [c.strip() for c in csv_cells(head_text, MeasurementError, source, head_line)]
    if len(names) > MAX_CSV_COLUMNS:
        raise MeasurementError(
            f"{len(names)} columns, more than the limit of {MAX_CSV_COLUMNS}",
            source=source,
            where=f"line {head_line}",
        )
    return lines, names


def parse_rows(
    lines: list[tuple[int, str]], names: list[str], source: str, empty_ok=None, skip=()
) -> np.ndarray:
    """The values (rows, columns) of data lines, checked finite and bounded.

    Args:
        lines: (line number, text) of the data lines.
        names: Column names (for messages; their count is the width).
        source: File name, for messages.
        empty_ok: Column indices whose empty cells are "not measured" (NaN).
        skip: Column indices not parsed at all (NaN).
    """
    width = len(names)
    empty_ok = set(empty_ok or ())
    skip = set(skip)
    data = np.full((len(lines), width), np.nan)
    for r, (line_no, line) in enumerate(lines):
        cells = csv_cells(line, MeasurementError, source, line_no)
        if len(cells) != width:
            raise MeasurementError(
                f"{len(cells)} values, expected {width} ({','.join(names)[:200]})",
                source=source,
                where=f"line {line_no}",
            )
        for c, cell in enumerate(cells):
            if c in skip or (c in empty_ok and not cell.strip()):
                continue
            try:
                value = float(cell)
            except ValueError as err:
                raise MeasurementError(
                    f"not a number: {cell.strip()[:40]!r}",
                    source=source,
                    where=f"line {line_no}, column {names[c]}",
                ) from err
            if not math.isfinite(value) or abs(value) > MAX_MEASURED_VALUE:
                raise MeasurementError(
                    f"value must be finite and at most {MAX_MEASURED_VALUE:g} in size, "
                    f"got {cell.strip()!r}",
                    source=source,
                    where=f"line {line_no}, column {names[c]}",
                )
            data[r, c] = value
    return data


def text_from_measurements(meas: Measurements) -> str:
    """CSV text of measurements (17 significant digits: exact round trip)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header(meas.nq, meas.has_orientation))
    cols = [meas.Q, meas.p]
    if meas.has_orientation:
        cols.append(quaternion_from_R(meas.R))
    for row in np.hstack(cols):
        writer.writerow([repr(float(v)) for v in row])
    return buf.getvalue()


def write_measurements(path: str | Path, meas: Measurements) -> None:
    """Write a measurement file atomically."""
    from robokin.description.urdf import write_atomic

    write_atomic(path, text_from_measurements(meas))


def outside_ranges(Q_fit: np.ndarray, Q: np.ndarray, names: list[str]) -> tuple[np.ndarray, list]:
    """Rows of Q (l, n) with a joint outside the range the fitting data Q_fit covered.

    Returns:
        (mask (l,), names of the joints that leave their range).
    """
    lo, hi = Q_fit.min(axis=0), Q_fit.max(axis=0)
    out = (Q < lo) | (Q > hi)
    return out.any(axis=1), [n for n, o in zip(names, out.any(axis=0), strict=True) if o]
