"""The sources a numba kernel is compiled from, and the stamp of its on-disk cache.

numba stamps a cached function with the SHA-256 of the one file that defines
it. A kernel also compiles in the functions and constants it imports from
other modules (``STRETCH_TOL``, ``task_error_from_poses``, ``_polish_row``),
and numba does not follow those: after an edit of an imported module alone it
would load the old machine code. robokin's kernels are stamped instead with
:func:`kernel_stamp`, the SHA-256 over the kernel's file and every robokin
module it imports, followed transitively (:func:`kernel_sources`), by the
cache locators of :mod:`robokin.kernel_cache`; :func:`robokin.jit.cache_warm`
compares the same stamp. Found by reading the files (``ast``), nothing imported.
"""

from __future__ import annotations

import ast
import hashlib
import os
from functools import cache
from pathlib import Path

#: The modules that define robokin's numba kernels (``@numba.njit(cache=True)``).
KERNEL_MODULES = (
    "robokin.kinematics._numba_kernels",
    "robokin.kinematics._numba_chain",
    "robokin.ik._lm_numba",
    "robokin.ik.analytic._compiled_kernels",
    "robokin.ik.analytic._general6r_kernels",
    "robokin.ik.analytic._nearby_kernels",
)
_PACKAGE = Path(os.path.abspath(__file__)).parent  # as numba sees files: abspath, links kept


def module_file(module: str) -> Path | None:
    """The source of robokin module ``module`` (a package's ``__init__.py``), or None."""
    head, _, rest = module.partition(".")
    if head != "robokin":
        return None
    base = _PACKAGE.joinpath(*rest.split(".")) if rest else _PACKAGE
    for path in ((base.with_suffix(".py"),) if rest else ()) + (base / "__init__.py",):
        if path.is_file():
            return path
    return None


def _imports(path: Path) -> frozenset[str]:
    """The robokin modules ``path`` imports at module level.

    ``from robokin.a import b``: a.b when it is a module, else a. The imports
    inside functions run no kernel code.
    """
    st = path.stat()
    return _imports_of(str(path), st.st_mtime_ns, st.st_size)


@cache
def _imports_of(name: str, mtime_ns: int, size: int) -> frozenset[str]:  # read once per edit
    out: set[str] = set()
    for node in ast.parse(Path(name).read_bytes()).body:  # module level: njit code imports nothing
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.split(".")[0] == "robokin")
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "robokin":
                continue
            for alias in node.names:  # a submodule, else a name of the module itself
                sub = f"{node.module}.{alias.name}"
                out.add(sub if module_file(sub) is not None else node.module)
    return frozenset(out)


def kernel_sources(path) -> tuple[Path, ...]:
    """``path`` and the files of every robokin module it imports, transitively (sorted)."""
    first = Path(os.path.abspath(path))
    seen, todo = {first}, [first]
    while todo:
        for module in _imports(todo.pop()):
            found = module_file(module)
            if found is not None and found not in seen:
                seen.add(found)
                todo.append(found)
    return tuple(sorted(seen))


def is_kernel_file(path) -> bool:
    """Whether ``path`` is one of :data:`KERNEL_MODULES`' files."""
    here = Path(os.path.abspath(path))
    return any(module_file(m) == here for m in KERNEL_MODULES)


def kernel_stamp(path) -> bytes:
    """SHA-256 over :func:`kernel_sources` of ``path`` (each file's place and bytes).

    For a file that is not a robokin kernel, numba's own stamp (its SHA-256).
    """
    if not is_kernel_file(path):
        return hashlib.sha256(Path(path).read_bytes()).digest()
    files = kernel_sources(path)
    return _stamp(tuple((str(f), f.stat().st_mtime_ns, f.stat().st_size) for f in files))


@cache
def _stamp(files: tuple) -> bytes:  # keyed by mtime and size: an edit is hashed again
    digest = hashlib.sha256()
    for name, _, _ in files:
        path = Path(name)
        digest.update(str(path.relative_to(_PACKAGE)).encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.digest()
