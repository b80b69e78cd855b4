"""Writable cache folders for numba and matplotlib, found before either is imported.

numba's ``cache=True`` needs a writable folder for every compiled function:
``NUMBA_CACHE_DIR``, else the ``__pycache__`` beside the source, else the
user's cache folder (``~/.cache/numba``). On a read-only install with an
unwritable HOME none exists, and numba raises ``RuntimeError: cannot cache
function ... no locator available`` when the kernel module is imported.
matplotlib likewise wants ``MPLCONFIGDIR`` or ``~/.config/matplotlib`` and
warns when neither is writable.

:func:`numba_cache_ready` and :func:`matplotlib_config_ready` keep the user's
setting when it works and otherwise point the variable at a private folder
under the system's temporary directory (created with mode 0700 and checked to
be owned by this user, so another user cannot plant cache files there). A
leaf module: it imports nothing of robokin.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

_READY: dict[str, bool] = {}


def writable(path: str | os.PathLike) -> bool:
    """Whether ``path`` can be made (if missing) and a file created in it, as numba checks."""
    try:
        os.makedirs(path, exist_ok=True)
        tempfile.TemporaryFile(dir=path).close()
    except OSError:
        return False
    return True


def user_cache_home() -> Path:
    """The user's cache folder, as numba's ``appdirs.user_cache_dir`` finds it (no appname)."""
    if sys.platform == "darwin":
        return Path("~/Library/Caches").expanduser()
    if sys.platform.startswith("win"):
        return Path(os.environ.get("LOCALAPPDATA", "~")).expanduser()
    return Path(os.environ.get("XDG_CACHE_HOME") or Path("~/.cache").expanduser())


def private_temp_folder(name: str) -> Path | None:
    """``<tmp>/<name>-<uid>``, made with mode 0700 and owned by this user; else a fresh one.

    Returns None when no temporary folder is writable.
    """
    try:
        base = Path(tempfile.gettempdir())
    except (OSError, FileNotFoundError):
        return None
    uid = os.getuid() if hasattr(os, "getuid") else 0
    path = base / f"{name}-{uid}"
    try:
        path.mkdir(mode=0o700, exist_ok=True)
        st = path.lstat()
        private = path.is_dir() and not path.is_symlink() and st.st_mode & 0o022 == 0
        if private and (not hasattr(os, "getuid") or st.st_uid == uid) and writable(path):
            return path
        return Path(tempfile.mkdtemp(prefix=f"{name}-", dir=base))  # someone else's: a new one
    except OSError:
        return None


def _numba_locations(source_dirs: list[Path]) -> list[Path]:
    """Where numba would cache functions of files in ``source_dirs`` without NUMBA_CACHE_DIR."""
    return [d / "__pycache__" for d in source_dirs]


def numba_cache_ready(source_dirs: list[Path]) -> bool:
    """Make sure numba can cache the functions of files in ``source_dirs``; call before import.

    Keeps a working ``NUMBA_CACHE_DIR``; else, when a ``__pycache__`` beside the
    sources or the user's cache folder is not writable, sets ``NUMBA_CACHE_DIR``
    to a private temporary folder (also in an already imported numba's config).

    Returns:
        False when no folder is writable at all (numba's ``cache=True`` would fail).
    """
    if "numba" in _READY:
        return _READY["numba"]
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given and writable(given):
        ok = True
    elif not given and all(map(writable, _numba_locations(source_dirs))):
        ok = True
    elif not given and writable(user_cache_home() / "numba"):
        ok = True
    else:
        folder = private_temp_folder("robokin-numba-cache")
        ok = folder is not None
        if ok:
            os.environ["NUMBA_CACHE_DIR"] = str(folder)
            numba = sys.modules.get("numba")
            if numba is not None:  # already imported: its config read the old value
                numba.config.CACHE_DIR = str(folder)
    _READY["numba"] = ok
    return ok


def matplotlib_config_ready() -> None:
    """Point ``MPLCONFIGDIR`` at a private temporary folder if matplotlib's own is unwritable."""
    if "matplotlib" in _READY:
        return
    given = os.environ.get("MPLCONFIGDIR")
    home = Path(os.environ.get("XDG_CONFIG_HOME") or Path("~/.config").expanduser())
    if not (writable(given) if given else writable(home / "matplotlib")):
        folder = private_temp_folder("robokin-matplotlib")
        if folder is not None:
            os.environ["MPLCONFIGDIR"] = str(folder)
    _READY["matplotlib"] = True


__all__ = [
    "matplotlib_config_ready",
    "numba_cache_ready",
    "private_temp_folder",
    "user_cache_home",
    "writable",
]
