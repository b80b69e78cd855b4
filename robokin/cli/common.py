"""Helpers shared by the subcommands: joint vectors, JSON, output files."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from robokin.description.urdf import write_atomic
from robokin.errors import JointError, RobokinError


def q_from_text(text: str | None, source: str = "--q") -> np.ndarray | None:
    """Parse ``--q`` (comma-separated SI values, e.g. ``-0.5,1.2``)."""
    if text is None:
        return None
    values = []
    for k, part in enumerate(text.split(","), 1):
        part = part.strip()
        try:
            value = float(part)
        except ValueError as err:
            raise JointError(f"value {k} is not a number: {part[:40]!r}", source=source) from err
        if not math.isfinite(value):
            raise JointError(f"value {k} is not finite: {part!r}", source=source)
        values.append(value)
    return np.array(values)


def jsonable(obj: Any) -> Any:
    """Numpy arrays and scalars to plain lists and floats."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    return obj


def print_json(obj: Any) -> None:
    """Print one JSON object on stdout."""
    json.dump(jsonable(obj), sys.stdout)
    sys.stdout.write("\n")


def write_output(path: str | Path, text: str) -> None:
    """Write an output file atomically (no partial file on failure).

    Raises:
        RobokinError: The file cannot be written (missing folder, permissions).
    """
    try:
        write_atomic(path, text)
    except OSError as err:
        raise RobokinError(
            f"cannot write the file ({err.strerror or err})", source=str(path)
        ) from err
