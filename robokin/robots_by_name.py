"""Robots by name: every URDF of example-robot-data under a short name (``ur10``).

example-robot-data (a dependency) ships URDFs and meshes but no Python module
(:mod:`robokin.extract.example_robots` finds its folder). Its files become
names here: the file name without ``.urdf`` and without a ``_robot`` suffix
(``ur_description/urdf/ur10_robot.urdf`` is ``ur10``). A name two files
would take goes to the one with the ``_robot`` suffix, else to the first in
path order; the others are ``<package>:<file stem>``
(``anymal_c_simple_description:anymal``). Catalog names win on a clash
(``ur5`` and ``panda`` are the catalog's tables); a name maps only to a
path, which the normal URDF loader then reads.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from robokin import catalog
from robokin.errors import DescriptionError

SOURCE = "example-robot-data"


@lru_cache(maxsize=1)
def _index() -> dict[str, str]:
    """Name -> URDF path relative to the robots folder (empty without the package)."""
    from robokin.extract.example_robots import urdf_files

    try:
        files = urdf_files()
    except DescriptionError:
        return {}
    index: dict[str, str] = {}
    taken = set(catalog.names())
    # files with the _robot suffix first: they are the package's main model
    for rel in sorted(files, key=lambda f: (not Path(f).stem.endswith("_robot"), f)):
        stem = Path(rel).stem
        name = stem.removesuffix("_robot")
        if name in taken or name in index:
            name = f"{Path(rel).parts[0]}:{stem}"
        index[name] = rel
    return dict(sorted(index.items()))


def names() -> list[str]:
    """Every example-robot-data name, sorted (catalog names excluded)."""
    return list(_index())


def urdf_of(name: str) -> Path | None:
    """The URDF file of an example-robot-data name, else None."""
    rel = _index().get(name)
    if rel is None:
        return None
    from robokin.extract.example_robots import robots_dir

    return robots_dir() / rel


def package_dirs() -> list[Path]:
    """Folders for the ``package://example-robot-data/...`` mesh paths of these URDFs."""
    from robokin.extract.example_robots import robots_dir

    try:
        return [robots_dir().parents[1]]
    except DescriptionError:
        return []


def resolve(source):
    """SOURCE, or the URDF path it names when it is an example-robot-data name.

    A catalog name, a file that exists, a path, a table object or an unknown
    name is returned unchanged (the normal loaders report it).
    """
    if not isinstance(source, str) or "/" in source or source in catalog.names():
        return source
    if Path(source).exists():
        return source
    return urdf_of(source) or source
