"""URDF from a DH table, through the xacro model and the xacro processor."""

from __future__ import annotations

from pathlib import Path

from robokin.description.xacro_model import MACROS_FILE, MACROS_NAME, xacro_from_table
from robokin.dh.table import DHTable
from robokin.errors import DescriptionError
from robokin.outputs import write_atomic  # noqa: F401 (re-exported)


def urdf_from_xacro_text(text: str, source: str = "<xacro>") -> str:
    """Process xacro XML text (with no includes) into URDF text."""
    import xacro  # ~10 ms; not needed when the URDF comes from the cache

    try:
        doc = xacro.parse(text)
        xacro.process_doc(doc)
    except Exception as err:  # xacro raises many types; wrap them at the edge
        raise DescriptionError(f"xacro failed: {err}", source=source) from err
    return doc.toprettyxml(indent="  ")


def urdf_from_xacro_file(path: str | Path) -> str:
    """Process a xacro file (includes relative to it) into URDF text."""
    import xacro

    path = Path(path).resolve()
    try:
        doc = xacro.process_file(str(path))
    except Exception as err:
        raise DescriptionError(f"xacro failed: {err}", source=str(path)) from err
    return doc.toprettyxml(indent="  ")


def urdf_from_table(table: DHTable, cache: bool = False) -> str:
    """The URDF of a table: its xacro model, processed by xacro.

    Frames: ``base_link`` (root), ``link_0`` .. ``link_N`` (exactly DH frames
    0..N), ``tool0``; row i's joint is ``joint_i``. All values SI.
    With ``cache``, the text is kept on disk for the next process
    (:mod:`robokin.description.urdf_cache`; for tables read from files, not for
    the many tables a program makes).
    """
    source = table.source or table.name
    text = xacro_from_table(table)
    if not cache:
        return urdf_from_xacro_text(text, source=source)
    from robokin.description.urdf_cache import cached_urdf

    return cached_urdf(text, lambda t: urdf_from_xacro_text(t, source=source))


__all__ = [
    "MACROS_FILE",
    "MACROS_NAME",
    "urdf_from_table",
    "urdf_from_xacro_file",
    "urdf_from_xacro_text",
    "write_atomic",
    "xacro_from_table",
]
