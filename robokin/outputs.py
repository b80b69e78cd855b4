"""Writing files atomically: nothing partial is ever left, modes are kept.

Every file is written to a temporary file in its own folder and renamed into
place only when all the files of the call are complete (a failed rename puts
back what was replaced). An overwritten file keeps its mode; a new one gets
the usual 0666 & ~umask. The command-line checks (an output that is an input,
a FIFO, a device) are :func:`robokin.cli.common.check_outputs`, on top.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path

from robokin.errors import OutputError
from robokin.stops import check_stop


def _new_mode(path: Path) -> int:
    try:
        return stat.S_IMODE(os.stat(path).st_mode)  # keep an overwritten file's mode
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_files(outputs: Iterable[tuple[str | Path, str | bytes]]) -> None:
    """Write files all or none.

    Each is written to a temporary file next to it, and only when every
    temporary file is complete are they renamed into place; if a rename
    fails, the outputs already renamed are put back as they were (through
    hard-link backups). An overwritten file keeps its mode.

    Args:
        outputs: (path, text or bytes) pairs; text is written as UTF-8.

    Raises:
        OutputError: A file cannot be written; then no output is changed.
    """
    outputs = list(outputs)
    staged: list[tuple[str, Path]] = []
    placed: list[tuple[Path, str | None]] = []  # (output, backup of what it replaced)
    current = "output"
    try:
        for item, data in outputs:
            path = Path(item)
            current = str(item)
            folder = path.parent if str(path.parent) else Path(".")
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.name}.", suffix=".tmp")
            staged.append((tmp, path))
            with os.fdopen(fd, "wb") as handle:
                handle.write(data.encode("utf-8") if isinstance(data, str) else data)
            os.chmod(tmp, _new_mode(path))
        check_stop()  # a Ctrl-C or SIGTERM swallowed by a finaliser still stops the job here
        for tmp, path in staged:
            current = str(path)
            backup = _backup(path)
            os.replace(tmp, path)
            placed.append((path, backup))
    except BaseException as err:
        _roll_back(staged, placed)
        if isinstance(err, OSError):
            raise OutputError(
                f"cannot write the file ({err.strerror or err})", source=current
            ) from err
        raise
    for _, backup in placed:
        if backup is not None:
            os.unlink(backup)


def _backup(path: Path) -> str | None:
    """A hard link to the file an output replaces (to restore it), or None."""
    if not os.path.lexists(path):
        return None
    backup = f"{path.parent / ('.' + path.name)}.{os.getpid()}.{id(path)}.bak"
    try:
        os.link(path, backup, follow_symlinks=False)
    except OSError:  # no hard links here: the earlier outputs cannot be restored
        return None
    return backup


def _roll_back(staged: list[tuple[str, Path]], placed: list[tuple[Path, str | None]]) -> None:
    """Undo a failed write_outputs: temporary files removed, placed outputs restored."""
    for tmp, _ in staged:
        if os.path.exists(tmp):
            os.unlink(tmp)
    for path, backup in reversed(placed):
        if backup is not None:
            os.replace(backup, path)
        elif os.path.lexists(path):
            os.unlink(path)


def write_atomic(path: str | Path, data: str | bytes) -> None:
    """Write one file atomically, keeping an overwritten file's mode (:func:`write_files`)."""
    write_files([(path, data)])


__all__ = ["write_atomic", "write_files"]
