"""Reading a user's file (table, URDF, measurements) with a size bound and one clear error.

:func:`read_bytes` never reads more than ``max_bytes + 1`` bytes, so
``/dev/zero`` or a 200 MB file fails at once instead of being read whole.
"""

from __future__ import annotations

import csv
import os
import stat
from pathlib import Path

from robokin.errors import RobokinError
from robokin.limits import MAX_CELL_CHARS, MAX_CSV_COLUMNS

# the longest line MAX_CSV_COLUMNS quoted cells of MAX_CELL_CHARS characters can make
MAX_LINE_CHARS = MAX_CSV_COLUMNS * (MAX_CELL_CHARS + 3)

CHUNK = 1 << 20


def read_bytes(path: str | Path, error: type[RobokinError], max_bytes: int) -> bytes:
    """The bytes of a file, read in chunks and stopped past ``max_bytes``.

    Args:
        path: The file.
        error: The RobokinError subclass to raise, with ``source=str(path)``.
        max_bytes: Largest accepted size [bytes].

    Raises:
        error: Missing, a folder, a FIFO or socket, unreadable, or larger
            than ``max_bytes``.
    """
    source = str(path)
    try:
        mode = os.stat(path).st_mode
    except OSError:
        mode = 0  # open() below reports it
    if stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode):
        raise error("is a FIFO or socket, not a file (opening it could block)", source=source)
    try:
        with open(path, "rb") as handle:
            chunks, total = [], 0
            while total <= max_bytes:
                chunk = handle.read(min(CHUNK, max_bytes + 1 - total))
                if not chunk:
                    break
                chunks.append(chunk)
                total += len(chunk)
    except FileNotFoundError as err:
        raise error("no such file", source=source) from err
    except IsADirectoryError as err:
        raise error("is a folder, not a file", source=source) from err
    except OSError as err:
        raise error(f"cannot read the file ({err.strerror or err})", source=source) from err
    if total > max_bytes:
        raise error(f"file larger than the limit of {max_bytes} bytes", source=source)
    return b"".join(chunks)


def read_text(path: str | Path, error: type[RobokinError], max_bytes: int) -> str:
    """The text of a UTF-8 file (a byte-order mark is dropped), at most ``max_bytes``.

    Raises:
        error: Missing, unreadable, too large, or not UTF-8.
    """
    raw = read_bytes(path, error, max_bytes)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error(f"not UTF-8 text (byte {err.start})", source=str(path)) from err


def csv_cells(line: str, error: type[RobokinError], source: str, line_no: int) -> list[str]:
    """The cells of one CSV line; over-long cells and CSV syntax errors raise ``error``.

    Args:
        line: One line of text (no newline).
        error: The RobokinError subclass to raise.
        source: The file, for the message.
        line_no: The line's number (1-based), for the message.
    """
    if len(line) > MAX_LINE_CHARS:  # before the CSV parser splits it into millions of cells
        raise error(
            f"line is {len(line)} characters long (limit {MAX_LINE_CHARS})",
            source=source,
            where=f"line {line_no}",
        )
    try:
        cells = next(csv.reader([line]), [])
    except csv.Error as err:
        raise error(f"not CSV: {err}", source=source, where=f"line {line_no}") from err
    for k, cell in enumerate(cells, 1):
        if len(cell) > MAX_CELL_CHARS:
            raise error(
                f"cell {k} is {len(cell)} characters long (limit {MAX_CELL_CHARS})",
                source=source,
                where=f"line {line_no}",
            )
    return cells
