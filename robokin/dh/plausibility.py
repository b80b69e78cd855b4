"""Does a table without ``units:`` look as if it were written in degrees or millimetres?

A table file without ``units:`` is read in radians and metres (contract
section 1). A twist of 90 or a length of 400 then still loads (as 90 rad and
400 m) and gives a wrong arm without an error. :func:`check_units` looks at
the values once the table is read and warns, naming the first row at fault:
an angle beyond 2 pi rad looks like degrees, a length beyond 10 m like
millimetres.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

from robokin.dh.table import DHTable

MAX_PLAUSIBLE_ANGLE = 2 * math.pi * (1 + 1e-9)  # [rad]
MAX_PLAUSIBLE_LENGTH = 10.0  # [m]
# beyond these a value is no plausible degree or millimetre either (other checks refuse it)
MAX_DEGREES = 3600.0
MAX_MILLIMETRES = 1e5


class UnitsWarning(UserWarning):
    """A table without ``units:`` holds values that look like degrees or millimetres."""


def _values(table: DHTable) -> Iterator[tuple[str, str, str, float]]:
    """(where, key, kind, value) of every angle and length of the table, SI."""
    for i, row in enumerate(table.rows, 1):
        where = f"row {i}"
        for key in ("alpha", "theta", "beta"):
            yield where, key, "angle", getattr(row, key)
        for key in ("a", "d"):
            yield where, key, "length", getattr(row, key)
        if row.lower is not None:
            kind = "angle" if row.joint == "revolute" else "length"
            yield where, "limits", kind, row.lower
            yield where, "limits", kind, row.upper
    for name in ("base", "tool"):
        pose = getattr(table, name)
        for value in pose.xyz:
            yield name, "xyz", "length", value
        for value in pose.rpy:
            yield name, "rpy", "angle", value


def implausible_units(table: DHTable) -> list[str]:
    """The warnings for ``table`` read without ``units:`` (at most one per kind).

    Each names the first value at fault, e.g. ``row 2: alpha 90 looks like
    degrees: add `units: {angle: deg}```.
    """
    found: dict[str, str] = {}
    for where, key, kind, value in _values(table):
        if kind in found or not math.isfinite(value):
            continue
        if kind == "angle" and MAX_PLAUSIBLE_ANGLE < abs(value) <= MAX_DEGREES:
            found[kind] = (
                f"{where}: {key} {value:g} looks like degrees (more than 2 pi rad): "
                "add `units: {angle: deg}`"
            )
        elif kind == "length" and MAX_PLAUSIBLE_LENGTH < abs(value) <= MAX_MILLIMETRES:
            found[kind] = (
                f"{where}: {key} {value:g} looks like millimetres (more than 10 m): "
                "add `units: {length: mm}`"
            )
    return list(found.values())


def check_units(table: DHTable, source: str | None = None) -> None:
    """Issue a :class:`UnitsWarning` for each implausible kind of value in ``table``."""
    for message in implausible_units(table):
        warnings.warn(UnitsWarning(f"{source or table.name}: {message}"), stacklevel=3)
