"""numba on demand: is it usable, is a kernel's on-disk cache warm, and the compile notice.

Importing numba costs about 0.7 s and compiling robokin's kernels 10-60 s, so
the engines' ``auto`` choice asks :func:`use_numba`: numba for a job of at
least ``cold_min`` rows (worth a compilation, announced on stderr first by
:func:`announce`), or of at least ``warm_min`` rows when the kernel's cache is
already on disk (:func:`cache_warm`); below that, the numpy engines, which
need no compilation.

:func:`cache_warm` reads numba's own cache index without importing numba: the
folder numba would use (``NUMBA_CACHE_DIR``, the ``__pycache__`` beside the
source, or the user's cache folder), the index file
``<module>.<function>-<line>.py<XY>.nbi``, its numba version and its stamp
(:func:`robokin.kernel_sources.kernel_stamp`: the SHA-256 of the kernel's file
and of the robokin modules it imports, which :mod:`robokin.kernel_cache`
stamps numba's cache with). It cannot see the CPU part of numba's key,
so a cache copied from another machine counts as warm and is then recompiled.

``python -m robokin.jit`` compiles every kernel ahead (for an install step).
"""

from __future__ import annotations

import ast
import contextlib
import contextvars
import hashlib
import importlib.util
import io
import os
import pickle
import sys
from functools import cache
from pathlib import Path

import robokin.cachedirs as cachedirs
from robokin.kernel_sources import KERNEL_MODULES, kernel_stamp, module_file

FK_KERNELS = "robokin.kinematics._numba_kernels"
IK_KERNELS = "robokin.ik._lm_numba"
CLOSED_FORM_KERNELS = "robokin.ik.analytic._compiled_kernels"
GENERAL_6R_KERNELS = "robokin.ik.analytic._general6r_kernels"
NEARBY_KERNELS = "robokin.ik.analytic._nearby_kernels"
#: ``auto`` IK: numba from this many targets when its cache is warm: a single solve
#: too, since a program that solves one target usually solves many (importing numba
#: and loading the kernel cost ~1 s once; then a solve takes ~0.3 ms against ~20 ms
#: for numpy). One-shot commands choose numpy themselves (``robokin ik``) ...
IK_WARM_MIN = 1
#: ... and from this many when it must compile (~15-60 s, the numpy time of ~5000 targets).
IK_COLD_MIN = 2048
#: Rough compilation time [s] of each entry point on an idle 2-core machine, for the
#: notice (estimated, not measured idle; this session's loaded machine took 5-20x longer).
COMPILE_SECONDS = {
    (FK_KERNELS, "fk_chain"): 10,
    (FK_KERNELS, "fk_chain_serial"): 8,
    (FK_KERNELS, "count_bad"): 3,
    (IK_KERNELS, "solve_serial"): 15,
    (IK_KERNELS, "solve_parallel"): 25,
    (CLOSED_FORM_KERNELS, "solve_closed_form"): 30,
    (CLOSED_FORM_KERNELS, "solve_one"): 30,
    (CLOSED_FORM_KERNELS, "label_rows"): 5,
    (GENERAL_6R_KERNELS, "general_candidates"): 30,
    (GENERAL_6R_KERNELS, "polish_rows"): 10,
    (GENERAL_6R_KERNELS, "finish_pose"): 15,
    (GENERAL_6R_KERNELS, "decoupled_skew"): 15,
    (GENERAL_6R_KERNELS, "pose_errors"): 5,
    (GENERAL_6R_KERNELS, "axes_rows"): 5,
    (GENERAL_6R_KERNELS, "spatial_labels"): 5,
    (NEARBY_KERNELS, "nearby_candidates"): 10,
    (NEARBY_KERNELS, "nearby_one"): 60,
}
_STATE: dict = {"announced": set()}


def _origin(module: str) -> Path | None:
    """The source file of ``module`` (robokin's own found without importing its packages)."""
    if module.partition(".")[0] == "robokin":
        return module_file(module)  # as numba sees it: abspath, links kept
    spec = importlib.util.find_spec(module)
    return None if spec is None or not spec.origin else Path(spec.origin)


def installed() -> bool:
    """Whether numba can be found (without importing it)."""
    return importlib.util.find_spec("numba") is not None


def available() -> bool:
    """Whether numba imports and can cache robokin's kernels (a writable folder found first).

    Without any writable cache folder numba's ``cache=True`` would fail on
    import, so the numba engines count as unavailable and the numpy ones run.
    """
    if "ok" not in _STATE:
        ok = installed()
        if ok:
            dirs = [p.parent for p in map(_origin, KERNEL_MODULES) if p is not None]
            ok = cachedirs.numba_cache_ready(dirs)
        if ok:
            try:
                import numba  # noqa: F401
            except ImportError:
                ok = False
        _STATE["ok"] = ok
    return _STATE["ok"]


@cache
def _first_line(path: str, function: str, stamp: tuple) -> int | None:
    """Numba's line of ``function`` in ``path``: its first decorator's (``co_firstlineno``)."""
    tree = ast.parse(Path(path).read_bytes())
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and node.name == function:
            return min([node.lineno] + [d.lineno for d in node.decorator_list])
    return None


def cache_folder(source: Path) -> Path:
    """The folder numba caches the functions of ``source`` in (its locators, in order)."""
    parent = Path(os.path.abspath(source)).parent  # numba: os.path.abspath, not resolve
    sub = f"{parent.name}_{hashlib.sha1(str(parent).encode()).hexdigest()}"
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given and cachedirs.writable(given):
        return Path(given) / sub
    if cachedirs.writable(parent / "__pycache__"):
        return parent / "__pycache__"
    return cachedirs.user_cache_home() / "numba" / sub


@cache
def numba_version() -> str | None:
    """The installed numba's version, from its dist-info folder's name (no import)."""
    spec = importlib.util.find_spec("numba")
    if spec is None or not spec.origin:
        return None
    site = Path(spec.origin).parent.parent
    found = sorted(site.glob("numba-*.dist-info"))
    if len(found) == 1:
        return found[0].name[len("numba-") : -len(".dist-info")]
    from importlib.metadata import version

    return version("numba")


class _Anything:
    """What every global of a cache index unpickles to (nothing of numba is imported)."""

    def __new__(cls, *args, **kwargs):  # noqa: D102
        return object.__new__(cls)

    def __init__(self, *args, **kwargs):
        pass

    def __call__(self, *args, **kwargs):
        return _Anything()

    def __setstate__(self, state):
        pass


class _IndexReader(pickle.Unpickler):
    def find_class(self, module, name):  # never a real class: no code runs
        return _Anything


def cache_warm(module: str, function: str) -> bool:
    """Whether numba's on-disk cache holds a compiled ``module.function`` for its source now.

    False when numba or the module is missing, the index is absent, written by
    another numba version, empty, or stamped for another version of the source.
    A True answer is remembered for the process (a cache does not go cold).
    """
    key = ("warm", module, function)
    if not _STATE.get(key):
        _STATE[key] = _index_matches(module, function)
    return _STATE[key]


def _index_matches(module: str, function: str) -> bool:
    source = _origin(module)
    if source is None or not installed():
        return False
    try:
        st = source.stat()
        line = _first_line(str(source), function, (st.st_mtime, st.st_size))
        if line is None:
            return False
        tag = f"py{sys.version_info[0]}{sys.version_info[1]}"
        index = cache_folder(source) / f"{source.stem}.{function}-{line}.{tag}.nbi"
        with open(index, "rb") as f:
            if _IndexReader(f).load() != numba_version():
                return False
            stamp, overloads = _IndexReader(io.BytesIO(f.read())).load()
        return stamp == kernel_stamp(source) and bool(overloads)
    except Exception:  # noqa: BLE001 (a missing, partial or foreign index: not warm)
        return False


def use_numba(rows: int, warm_min: int, cold_min: int, module: str, function: str) -> bool:
    """The ``auto`` choice for a job of ``rows`` rows running ``module.function``.

    True when numba is usable and either ``rows >= cold_min`` (worth compiling)
    or ``rows >= warm_min`` and the kernel's cache is warm; False inside
    :func:`numpy_only`.
    """
    if rows < min(warm_min, cold_min) or _NUMPY_ONLY.get() or not installed():
        return False
    # the cache test reads files only: numba is imported only when it will run
    return (rows >= cold_min or cache_warm(module, function)) and available()


def direct_entry(dispatcher, *args):
    """The compiled machine code of ``dispatcher`` for the types of ``args``, without dispatch.

    numba's dispatcher types every argument on each call (~0.2 us for seven);
    the compiled overload's own entry skips that. The overload for exactly the
    types of ``args`` is loaded (numba's ``compile``, from the cache when it is
    warm: the caller has asked :func:`use_numba`); ``dispatcher`` itself comes
    back when it is not a numba dispatcher or numba keeps no entry (another
    numba version). The entry converts its arguments without checking their
    types: a caller passes arrays of exactly the dtype, dimension count and
    layout of ``args``, or a wrong answer (or a crash) follows.
    """
    try:
        import numba

        sig = tuple(numba.typeof(a) for a in args)
        if sig not in dispatcher.overloads:
            dispatcher.compile(sig)
        return dispatcher.overloads[sig].entry_point
    except (AttributeError, KeyError, TypeError, ValueError):
        return dispatcher


_NUMPY_ONLY = contextvars.ContextVar("robokin_numpy_only", default=False)


@contextlib.contextmanager
def numpy_only():
    """Within this context (this thread), :func:`use_numba` says False: the numpy engines run."""
    token = _NUMPY_ONLY.set(True)
    try:
        yield
    finally:
        _NUMPY_ONLY.reset(token)


def announce(module: str, function: str, what: str) -> None:
    """One line on stderr before ``module.function`` is compiled (once per process, if cold)."""
    key = (module, function)
    if key in _STATE["announced"]:
        return
    _STATE["announced"].add(key)
    if cache_warm(module, function):
        return
    seconds = COMPILE_SECONDS.get(key, 10)
    print(
        f"robokin: compiling the {what} once (about {seconds} s, more on a busy machine); "
        "later runs load it from the cache",
        file=sys.stderr,
        flush=True,
    )
