"""Resolving a SOURCE argument: a catalog name, a table file or a URDF file."""

from __future__ import annotations

from pathlib import Path

from robokin import catalog
from robokin.dh.parse import table_from_file
from robokin.dh.table import DHTable
from robokin.errors import TableError

TABLE_SUFFIXES = (".yaml", ".yml")
URDF_SUFFIXES = (".urdf", ".xml")


def is_urdf(source: str | Path) -> bool:
    """Whether SOURCE names a URDF file (by its suffix)."""
    return Path(str(source)).suffix.lower() in URDF_SUFFIXES


def table_from_source(source: str | Path) -> DHTable:
    """The DH table named by SOURCE: a catalog name or a table file.

    Raises:
        TableError: Unknown catalog name, missing or invalid file (a URDF file
            has no DH table; ``robokin dh-from-urdf`` extracts one).

    """
    text = str(source)
    if is_urdf(text):  # with or without a folder in the path
        raise TableError(
            "a URDF file has no DH table here; use a catalog name or a table "
            "file (robokin dh-from-urdf extracts a table)",
            source=text,
        )
    if isinstance(source, Path) or Path(text).suffix.lower() in TABLE_SUFFIXES or "/" in text:
        return table_from_file(text)
    if text in catalog.names():
        return catalog.load_table(text)
    if Path(text).exists():
        return table_from_file(text)
    from robokin import robots_by_name

    urdf = robots_by_name.urdf_of(text)
    if urdf is not None:
        raise TableError(
            f"a URDF of example-robot-data ({urdf}) has no DH table here; robokin "
            "dh-from-urdf extracts one, and fk, jacobian, ik and view take the name",
            source=text,
        )
    raise TableError(unknown_name_message(text, robots_by_name.names()), source=text)


def unknown_name_message(name: str, extra_names: list[str] = ()) -> str:
    """Why ``name`` is not a source, with a "did you mean" from the catalog (and extra names)."""
    import difflib

    close = difflib.get_close_matches(name, [*catalog.names(), *extra_names], n=3, cutoff=0.6)
    hint = f"did you mean {' or '.join(close)}? " if close else ""
    return (
        f"not a catalog arm nor a table file; {hint}valid catalog names: "
        f"{', '.join(catalog.names())} (robokin list; robokin list --all for every name)"
    )
