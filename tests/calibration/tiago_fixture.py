"""The TIAGo URDF shared by the URDF-chain tests (each wraps it in a fixture)."""

from __future__ import annotations

import os
from importlib.metadata import distribution
from pathlib import Path

from robokin.extract.urdf_chain import tree_from_urdf_file


def tiago_data() -> Path:
    """The folder of the real TIAGo sessions: $ROBOKIN_TIAGO_DATA, or the steering
    repository's shared/data/tiago beside this checkout, or /work/shared/data/tiago."""
    root = Path(__file__).resolve().parents[2]
    for folder in (
        os.environ.get("ROBOKIN_TIAGO_DATA"),
        root.parent / "shared" / "data" / "tiago",
        "/work/shared/data/tiago",
    ):
        if folder and (Path(folder) / "qualisys_2021-11-30_static_postures.csv").is_file():
            return Path(folder)
    return Path("/work/shared/data/tiago")  # absent: the tests that need it skip


def tiago_urdf_and_tree():
    """(path, tree) of example-robot-data's TIAGo URDF."""
    files = distribution("example-robot-data").files
    rel = next(f for f in files if str(f).endswith("tiago_description/robots/tiago.urdf"))
    path = Path(rel.locate())
    return path, tree_from_urdf_file(path)
