"""The TIAGo URDF shared by the URDF-chain tests (each wraps it in a fixture)."""

from __future__ import annotations

from importlib.metadata import distribution
from pathlib import Path

from robokin.extract.urdf_chain import tree_from_urdf_file


def tiago_urdf_and_tree():
    """(path, tree) of example-robot-data's TIAGo URDF."""
    files = distribution("example-robot-data").files
    rel = next(f for f in files if str(f).endswith("tiago_description/robots/tiago.urdf"))
    path = Path(rel.locate())
    return path, tree_from_urdf_file(path)
