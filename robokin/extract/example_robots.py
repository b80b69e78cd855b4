"""Where example-robot-data keeps its URDFs (the wheel has no Python module).

The PyPI package ``example-robot-data`` installs URDFs and meshes under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots/``; this module
finds that folder through the package's installed-file list.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from robokin.errors import DescriptionError

DISTRIBUTION = "example-robot-data"
MARKER = "share/example-robot-data/robots/"


def robots_dir() -> Path:
    """The ``robots`` folder of example-robot-data.

    Raises:
        DescriptionError: The package is not installed or ships no URDF.
    """
    try:
        dist = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError as err:
        raise DescriptionError(
            "example-robot-data is not installed (pip install example-robot-data)",
            source=DISTRIBUTION,
        ) from err
    for f in dist.files or ():
        text = str(f).replace("\\", "/")
        if MARKER in text and text.endswith(".urdf"):
            full = Path(dist.locate_file(f))
            head = text[: text.index(MARKER) + len(MARKER)]
            depth = len(Path(text).parts) - len(Path(head).parts)
            return full.parents[depth - 1]
    raise DescriptionError("example-robot-data ships no URDF here", source=DISTRIBUTION)


def urdf_path(relative: str) -> Path:
    """Path of a shipped URDF, e.g. ``"ur_description/urdf/ur5_robot.urdf"``.

    Raises:
        DescriptionError: No such file in example-robot-data.
    """
    path = robots_dir() / relative
    if not path.is_file():
        raise DescriptionError("no such URDF in example-robot-data", source=relative)
    return path


def urdf_files() -> list[str]:
    """Every shipped URDF, relative to :func:`robots_dir`, sorted."""
    root = robots_dir()
    return sorted(str(p.relative_to(root)) for p in root.rglob("*.urdf"))
