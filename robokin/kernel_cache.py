"""numba cache locators that stamp robokin's kernels with every source they compile in.

Imported by each kernel module (:data:`robokin.kernel_sources.KERNEL_MODULES`)
before its first ``@numba.njit(cache=True)``, this puts, ahead of numba's own
locators, the same three (a ``NUMBA_CACHE_DIR``, the ``__pycache__`` beside
the source, the user's cache folder; in numba's order, so that
:func:`robokin.jit.cache_folder` finds the same folder) for robokin's kernel
files only, each stamping a kernel with
:func:`robokin.kernel_sources.kernel_stamp` instead of the SHA-256 of its own
file: an edit of a module a kernel imports now makes its cache cold (numba
compiles it again), not stale. Other files get numba's locators unchanged.
Needs numba's ``numba.core.caching`` (0.59 and later name these classes).
"""

from __future__ import annotations

from numba.core import caching

from robokin.kernel_sources import is_kernel_file, kernel_stamp


class _Stamped:
    """A numba locator for robokin's kernel files, stamped with their sources."""

    robokin = True

    @classmethod
    def from_function(cls, py_func, py_file):  # noqa: D102
        if not is_kernel_file(py_file):
            return None
        return super().from_function(py_func, py_file)

    def get_source_stamp(self):  # noqa: D102
        return kernel_stamp(self._py_file)


def _numba(name: str):
    """The class ``name`` of numba's caching (public since about 0.61; ``_name`` before)."""
    found = getattr(caching, name, None) or getattr(caching, "_" + name, None)
    if found is None:
        raise ImportError(f"robokin: this numba has no numba.core.caching.{name}")
    return found


def _install() -> None:
    classes = _numba("CacheImpl")._locator_classes
    if any(getattr(c, "robokin", False) for c in classes):
        return
    names = ("UserProvidedCacheLocator", "InTreeCacheLocator", "UserWideCacheLocator")
    bases = [_numba(n) for n in names]
    classes[:0] = [type(f"Robokin{b.__name__.lstrip('_')}", (_Stamped, b), {}) for b in bases]


_install()
