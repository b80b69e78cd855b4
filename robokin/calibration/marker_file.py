"""Marker measurement files (contract section 5.1): joints by name, K markers per row.

Header columns, in any order:

- joint columns named by the chain's joints (``torso_lift_joint,arm_1_joint,...``)
  or ``q1..qn`` in chain order [rad or m];
- marker columns ``m<k>.x,m<k>.y,m<k>.z`` (k = 1..K) [m]: K points rigid with
  the tip link, measured in one measurement frame. Any subset of them may be
  present, and an empty cell means "not measured". Files that name markers
  ``x<k>,y<k>,z<k>`` (as Qualisys exports do) are read the same way when no
  ``m<k>.*`` column is present;
- an optional ``sigma`` column [m]: the position std of each row's coordinates;
- anything else is ignored, with one warning listing the columns.

The section 5 format (``q1..qn,x,y,z[,qx,qy,qz,qw]``, tool0 in base_link;
joint columns by name in any order, a ``sigma`` column, other columns ignored
with a warning) is read too: it becomes one marker at the tip link's origin
(known), measured in base_link (a known frame); a full pose adds three
markers 0.1 m along the tip axes, so the orientation is fitted as positions.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from robokin.calibration.measurements import (
    MAX_FILE_BYTES,
    column_index,
    data_lines,
    ignored_warnings,
    measurements_from_text,
    parse_rows,
    row_sigmas,
)
from robokin.errors import MeasurementError
from robokin.textfile import read_text

AXIS_LENGTH = 0.1  # [m] virtual markers along the tip axes for full-pose data
MAX_MARKERS = 64
_MARKER = re.compile(r"^m(\d+)\.([xyz])$")
_RAW_MARKER = re.compile(r"^([xyz])(\d+)$")


@dataclass(frozen=True)
class MarkerData:
    """Measured marker positions at known joint values.

    Attributes:
        Q: Joint values (l, n) in chain order, SI.
        Y: Marker positions (l, K, 3) in the measurement frame [m]; NaN where
            a coordinate was not measured.
        sigma: Per-row position std (l,) [m], or None.
        markers: Marker names (``m1`` ...), K of them.
        known_markers: Marker positions (K, 3) in the tip link when the file
            fixes them (section 5 files), else None.
        known_frame: Whether the measurement frame is base_link (section 5 files).
        source: The file, for messages.
        warnings: What the reader noticed (ignored columns).
    """

    Q: np.ndarray
    Y: np.ndarray
    sigma: np.ndarray | None
    markers: tuple[str, ...]
    known_markers: np.ndarray | None = None
    known_frame: bool = False
    source: str = "<measurements>"
    warnings: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        """Number of rows (poses)."""
        return len(self.Q)

    @property
    def observed(self) -> np.ndarray:
        """Mask (l, K, 3) of the measured coordinates."""
        return np.isfinite(self.Y)

    @property
    def equations(self) -> int:
        """Number of measured scalar coordinates."""
        return int(self.observed.sum())

    def only(self, names) -> MarkerData:
        """The same data with only the markers ``names`` (in that order).

        Raises:
            RobokinError: A name that is not a marker of the file, or none at all.
        """
        from dataclasses import replace

        from robokin.errors import RobokinError

        names = [n.strip() for n in names if n.strip()]
        for n in names:
            if n not in self.markers:
                raise RobokinError(
                    f"no marker {n!r} in {self.source}; it has {','.join(self.markers)}",
                    source="--markers",
                )
        if not names:
            raise RobokinError("give at least one marker", source="--markers")
        idx = [self.markers.index(n) for n in names]
        known = None if self.known_markers is None else self.known_markers[idx]
        return replace(self, Y=self.Y[:, idx], markers=tuple(names), known_markers=known)

    def subset(self, rows) -> MarkerData:
        """The same data restricted to some rows."""
        from dataclasses import replace

        sig = None if self.sigma is None else self.sigma[rows]
        return replace(self, Q=self.Q[rows], Y=self.Y[rows], sigma=sig)


def read_marker_file(path: str | Path, joint_names: list[str]) -> MarkerData:
    """Read a marker (or section 5) measurement file for a chain's joints.

    Raises:
        MeasurementError: Unreadable file, missing joint columns, no marker
            columns, a bad value (naming line and column).
    """
    text = read_text(path, MeasurementError, MAX_FILE_BYTES)
    return marker_data_from_text(text, joint_names, source=str(path))


def _from_section5(text: str, joint_names: list[str], source: str) -> MarkerData:
    meas = measurements_from_text(text, source=source, nq=len(joint_names), joint_names=joint_names)
    pts = [meas.p]
    known = [np.zeros(3)]
    if meas.has_orientation:
        for k in range(3):
            pts.append(meas.p + AXIS_LENGTH * meas.R[:, :, k])
            known.append(AXIS_LENGTH * np.eye(3)[k])
    Y = np.stack(pts, axis=1)
    names = tuple(f"m{k + 1}" for k in range(Y.shape[1]))
    known = np.array(known)
    return MarkerData(meas.Q, Y, meas.sigma, names, known, True, source, list(meas.warnings))


def marker_data_from_text(
    text: str, joint_names: list[str], source: str = "<measurements>"
) -> MarkerData:
    """Parse marker CSV text (see :func:`read_marker_file`)."""
    lines, names = data_lines(text, source)
    where = f"line {lines[0][0]}"
    n = len(joint_names)
    if {"x", "y", "z"} <= set(names):
        return _from_section5(text, joint_names, source)
    col = column_index(names, source, where)
    by_name = [col.get(j) for j in joint_names]
    by_number = [col.get(f"q{k}") for k in range(1, n + 1)]
    if all(c is not None for c in by_name):
        jcols = by_name
    elif all(c is not None for c in by_number):
        jcols = by_number
    else:
        missing = [j for j, c in zip(joint_names, by_name, strict=True) if c is None]
        raise MeasurementError(
            f"no column for joint(s) {', '.join(missing)[:200]}; the chain's joints are "
            f"{','.join(joint_names)} (or q1..q{n} in that order)",
            source=source,
            where=where,
        )
    markers: dict[int, dict[str, int]] = {}
    pattern, key = _MARKER, lambda m: (int(m.group(1)), m.group(2))
    if not any(_MARKER.match(c) for c in names):
        pattern, key = _RAW_MARKER, lambda m: (int(m.group(2)), m.group(1))
    for c, name in enumerate(names):
        m = pattern.match(name)
        if m:
            k, axis = key(m)
            if not 1 <= k <= MAX_MARKERS:
                raise MeasurementError(
                    f"marker number {k} outside 1..{MAX_MARKERS}", source=source, where=where
                )
            markers.setdefault(k, {})[axis] = c
    if not markers:
        raise MeasurementError(
            "no marker columns: expected m1.x,m1.y,m1.z (... m<K>.z) or x,y,z",
            source=source,
            where=where,
        )
    used = set(jcols) | {c for m in markers.values() for c in m.values()}
    sig_col = col.get("sigma")
    if sig_col is not None:
        used.add(sig_col)
    ignored = [names[c] for c in range(len(names)) if c not in used]
    marker_cols = [c for m in markers.values() for c in m.values()]
    skip = [col[c] for c in ignored]
    data = parse_rows(lines[1:], names, source, empty_ok=marker_cols, skip=skip)
    if len(data) == 0:
        raise MeasurementError("no measurements after the header", source=source)
    ks = sorted(markers)
    Y = np.full((len(data), len(ks), 3), np.nan)
    for a, k in enumerate(ks):
        for b, axis in enumerate("xyz"):
            if axis in markers[k]:
                Y[:, a, b] = data[:, markers[k][axis]]
    sigma = row_sigmas(data, sig_col, lines, source)
    if not np.isfinite(Y).any():
        raise MeasurementError("no marker coordinate is measured", source=source)
    warnings = list(ignored_warnings(source, ignored))
    names_out = tuple(f"m{k}" for k in ks)
    return MarkerData(data[:, jcols], Y, sigma, names_out, None, False, source, warnings)
