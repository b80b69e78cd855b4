"""The catalog: the notes' arms and industrial arms, as YAML table files.

The arms are data (``robokin/catalog/data/<name>.yaml``), not code; this module
only finds and reads them.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from robokin.dh.parse import table_from_file
from robokin.dh.table import DHTable
from robokin.errors import TableError

DATA_DIR = Path(__file__).parent / "data"


def names() -> list[str]:
    """Names of every catalog arm, sorted."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def path_of(name: str) -> Path:
    """Path of a catalog arm's table file.

    Raises:
        TableError: No catalog arm has that name (the message lists them).

    """
    path = DATA_DIR / f"{name}.yaml"
    if name not in names():
        raise TableError(f"unknown catalog arm; valid: {', '.join(names())}", source=name)
    return path


@cache
def _load(name: str) -> DHTable:
    return table_from_file(path_of(name))


def load_table(name: str) -> DHTable:
    """Read a catalog arm's table (cached; tables are immutable)."""
    return _load(name)
