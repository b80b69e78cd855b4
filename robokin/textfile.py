"""Reading a user's text file (table, measurements) with one clear error each way."""

from __future__ import annotations

from pathlib import Path

from robokin.errors import RobokinError


def read_text(path: str | Path, error: type[RobokinError], max_bytes: int) -> str:
    """The text of a UTF-8 file (a byte-order mark is dropped).

    Args:
        path: The file.
        error: The RobokinError subclass to raise, with ``source=str(path)``.
        max_bytes: Larger files are refused before decoding.

    Raises:
        error: Missing, unreadable, too large, or not UTF-8.
    """
    source = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError as err:
        raise error("no such file", source=source) from err
    except IsADirectoryError as err:
        raise error("is a folder, not a file", source=source) from err
    except OSError as err:
        raise error(f"cannot read the file ({err.strerror})", source=source) from err
    if len(raw) > max_bytes:
        raise error(f"file larger than {max_bytes} bytes", source=source)
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise error(f"not UTF-8 text (byte {err.start})", source=source) from err
