"""Standalone pages: one arm, or every arm side by side (for ``demo --no-view``)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from robokin.description.urdf import write_atomic
from robokin.viewer.catalog import catalog_scene
from robokin.viewer.scene import Scene


def write_html(scene: Scene, path: str | Path) -> Path:
    """Write the scene as a self-contained page (opens from file://, no server)."""
    path = Path(path)
    write_atomic(path, scene.html())
    return path


def write_catalog_html(robots: Iterable, path: str | Path, **kwargs) -> Path:
    """Write every arm side by side as one standalone page.

    Args:
        robots: Robots or sources (catalog names, table or URDF files).
        path: Output ``.html`` file.
        **kwargs: For :func:`robokin.viewer.catalog.catalog_scene`.
    """
    return write_html(catalog_scene(robots, **kwargs), path)
