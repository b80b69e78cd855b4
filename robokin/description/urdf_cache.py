"""Generated URDF text kept on disk, keyed by everything it is made from.

Processing a table's xacro model takes 50-100 ms, most of a warm single
query (``robokin fk ur5 ...``). The URDF is a pure function of the xacro text,
the xacro package and Python's XML writer, so :func:`cached_urdf` stores it
under the SHA-256 of those (``<key>.urdf`` in ``$ROBOKIN_CACHE_DIR/urdf`` or
``<user cache>/robokin/urdf``): a changed table, macro library, xacro or Python
gives another key, never a stale file.

Safety: the folder is made with mode 0700 and used only when it is this
user's and not writable by group or others; each file carries the SHA-256 of
its text and is ignored (and rewritten) when that does not match (a truncated
or damaged file); files are written to a temporary name and renamed; at most
:data:`MAX_FILES` are kept (the oldest removed). Any failure to read or write
the cache only means the URDF is generated as without it.
``ROBOKIN_CACHE_DIR=off`` turns it off.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import stat
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

from robokin import cachedirs

#: Most URDF files kept (the catalog has a dozen arms; a user's tables add a few).
MAX_FILES = 64
FORMAT = b"robokin-urdf-cache 1\n"
_HEADER = b"<!-- robokin-urdf-cache sha256="


def folder() -> Path | None:
    """The cache folder (made if missing), or None when it is off or not safe to use."""
    given = os.environ.get("ROBOKIN_CACHE_DIR")
    if given == "off":
        return None
    path = (Path(given) if given else cachedirs.user_cache_home() / "robokin") / "urdf"
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = path.lstat()
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or st.st_mode & 0o022:
        return None
    if hasattr(os, "getuid") and st.st_uid != os.getuid():
        return None
    return path


def _generator_stamp() -> bytes:
    """What else the URDF depends on: the xacro package's file and Python's version."""
    spec = importlib.util.find_spec("xacro")
    origin = spec.origin if spec is not None and spec.origin else ""
    try:
        st = os.stat(origin)
        xacro_id = f"{origin}:{st.st_size}:{st.st_mtime_ns}"
    except OSError:
        xacro_id = origin
    return f"{xacro_id}\n{sys.version}\n".encode()


def key_of(xacro_text: str) -> str:
    """The cache key of the URDF made from ``xacro_text`` (hex SHA-256)."""
    digest = hashlib.sha256(FORMAT + _generator_stamp())
    digest.update(xacro_text.encode())
    return digest.hexdigest()


def _read(path: Path) -> str | None:
    try:
        data = path.read_bytes()
    except OSError:
        return None
    head, _, body = data.partition(b"\n")
    expected = _HEADER + hashlib.sha256(body).hexdigest().encode() + b" -->"
    if head != expected:
        return None
    try:
        return body.decode()
    except UnicodeDecodeError:
        return None


def _write(where: Path, path: Path, text: str) -> None:
    body = text.encode()
    data = _HEADER + hashlib.sha256(body).hexdigest().encode() + b" -->\n" + body
    try:
        fd, tmp = tempfile.mkstemp(dir=where, prefix=".tmp-", suffix=".urdf")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
        _prune(where)
    except OSError:
        pass


def _prune(where: Path) -> None:
    """Remove the oldest files beyond :data:`MAX_FILES`."""
    files = []
    for p in where.glob("*.urdf"):
        try:
            files.append((p.stat().st_mtime, p))
        except OSError:
            continue
    for _, p in sorted(files, reverse=True)[MAX_FILES:]:
        try:
            p.unlink()
        except OSError:
            pass


def cached_urdf(xacro_text: str, make: Callable[[str], str]) -> str:
    """The URDF of ``xacro_text``: from the cache, else ``make(xacro_text)`` (then stored).

    Errors of ``make`` propagate (nothing is stored).
    """
    where = folder()
    if where is None:
        return make(xacro_text)
    path = where / f"{key_of(xacro_text)}.urdf"
    text = _read(path)
    if text is None:
        text = make(xacro_text)
        _write(where, path, text)
    return text


__all__ = ["MAX_FILES", "cached_urdf", "folder", "key_of"]
