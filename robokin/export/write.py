"""Writing an export all or nothing: a temporary folder beside the target, then renames.

An export is a set of files relative to the target's folder (``arm.xml`` and
``arm_meshes/...``; or ``arm_description/...``). They are written into a
fresh temporary folder in the same folder as the target, and only when all
are complete are their top-level entries renamed into place; a failed rename
removes what was already placed and puts back what ``force`` replaced.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from robokin.errors import OutputError


def _occupied(path: Path) -> bool:
    """Whether a path holds something an export would replace (a non-empty folder or a file)."""
    if path.is_dir() and not path.is_symlink():
        return any(path.iterdir())
    return os.path.lexists(path)


def _holds(path: Path, inputs) -> bool:
    """Whether ``path`` is one of the inputs or a folder holding one (after links)."""
    real = Path(os.path.realpath(path))
    for item in inputs:
        if item is None or not os.path.exists(item):
            continue
        other = Path(os.path.realpath(item))
        if other == real or real in other.parents:
            return True
    return False


def check_target(
    folder: Path, files: dict[str, str | bytes], force: bool, source: str, inputs=()
) -> None:
    """Refuse an export before it is written.

    Raises:
        OutputError: The folder is missing or not writable, an entry exists
            (a non-empty folder, or a file) and ``force`` is off, or an entry is
            (or holds) one of the ``inputs``.
    """
    if not folder.is_dir():
        raise OutputError(f"the folder {str(folder)!r} does not exist", source=source)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write in the folder {str(folder)!r}", source=source)
    for top in sorted({Path(name).parts[0] for name in files}):
        path = folder / top
        if path.is_symlink() or (path.exists() and not (path.is_dir() or path.is_file())):
            raise OutputError(
                f"{str(path)!r} is not a plain file or folder; refused", source=source
            )
        if _holds(path, inputs):
            raise OutputError(
                f"{str(path)!r} is (or holds) an input of this command; refused", source=source
            )
        if _occupied(path) and not force:
            raise OutputError(
                f"{str(path)!r} exists and is not empty; pass --force to replace it", source=source
            )


def write_export(
    folder: str | Path,
    files: dict[str, str | bytes],
    force: bool = False,
    source: str = "-o",
    inputs=(),
) -> list[Path]:
    """Write the files of an export into ``folder``, all or none.

    Args:
        folder: Where the export's top-level entries go.
        files: Relative path -> text (UTF-8) or bytes.
        force: Replace existing entries (else they are refused).
        source: Names the output in error messages (e.g. the ``-o`` path).
        inputs: Files the export reads (never replaced).

    Returns:
        The paths written, in order.

    Raises:
        OutputError: Refused or not writable; nothing is changed then.
    """
    folder = Path(folder)
    check_target(folder, files, force, source, inputs)
    for name in files:
        rel = Path(name)
        if rel.is_absolute() or ".." in rel.parts:
            raise OutputError(f"export file name {name!r} leaves the folder", source=source)
    tops = sorted({Path(name).parts[0] for name in files})
    placed: list[Path] = []
    backups: list[tuple[Path, Path]] = []
    try:
        staging = Path(tempfile.mkdtemp(dir=folder, prefix=".robokin-export-"))
    except OSError as err:
        raise OutputError(
            f"cannot write in the folder {str(folder)!r} ({err.strerror or err})", source=source
        ) from err
    try:
        for name, data in files.items():
            path = staging / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
        for top in tops:
            target = folder / top
            if os.path.lexists(target):
                backup = staging / f".replaced-{top}"
                os.replace(target, backup)
                backups.append((target, backup))
            os.replace(staging / top, target)
            placed.append(target)
    except BaseException as err:
        for target in placed:
            _remove(target)
        for target, backup in backups:
            os.replace(backup, target)
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(err, OSError):
            raise OutputError(f"cannot write ({err.strerror or err})", source=source) from err
        raise
    shutil.rmtree(staging, ignore_errors=True)  # with what --force replaced
    return [folder / name for name in files]


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.lexists(path):
        os.unlink(path)


__all__ = ["check_target", "write_export"]
