"""Shared fixtures of the calibration tests: the TIAGo URDF and its real data."""

from __future__ import annotations

from importlib.metadata import distribution
from pathlib import Path

import pytest

from robokin.extract.urdf_chain import tree_from_urdf_file


def _tiago_urdf() -> Path:
    files = distribution("example-robot-data").files
    rel = next(f for f in files if str(f).endswith("tiago_description/robots/tiago.urdf"))
    return Path(rel.locate())


@pytest.fixture(scope="module")
def tiago():
    """(path, tree) of example-robot-data's TIAGo URDF."""
    path = _tiago_urdf()
    return path, tree_from_urdf_file(path)
