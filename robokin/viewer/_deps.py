"""Lazy import of meshcat (optional dependency ``robokin[viewer]``)."""

from __future__ import annotations

from robokin.errors import OptionalDependencyError


def require_meshcat():
    """Import and return the ``meshcat`` package.

    Raises:
        OptionalDependencyError: meshcat (or a package it needs) is missing.
    """
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import umsgpack  # noqa: F401  (meshcat's wire format)
    except ImportError as err:
        raise OptionalDependencyError("meshcat", "viewer", "the viewer") from err
    return meshcat
