"""The meshcat viewer: arms with their DH frames, sweeps, overlays; live or as a page.

>>> from robokin import viewer                      # doctest: +SKIP
>>> scene, arm = viewer.scene_for("stanford", q=[0, 0.3, 0.5, 0, 0, 0])
>>> viewer.write_html(scene, "stanford.html")        # standalone page
>>> viewer.serve(scene)                              # http://127.0.0.1:7000/, Ctrl-C stops

meshcat is an optional dependency (``pip install 'robokin[viewer]'``); it is
imported only when a scene is built.
"""

from __future__ import annotations

from collections.abc import Iterable


def scene_for(
    source,
    q=None,
    sweep: bool = False,
    trajectory=None,
    fps: int = 30,
    frames: bool = True,
    labels: bool = True,
    points=None,
    package_dirs=None,
    q_map=None,
):
    """A scene with one arm (a Robot or anything :func:`robokin.load` accepts).

    Args:
        source: Robot, catalog name, table file or URDF file.
        q: Configuration shown (default: zero clipped into the limits).
        sweep: Animate each joint through its range.
        trajectory: (N, nq) configurations to animate (after the sweep if both).
        fps: Frames per second of the animation.
        frames: Show the DH frame triads (toggle later in meshcat's tree).
        labels: Label the triads with their frame names.
        points: (N, 3) point cloud (e.g. workspace samples) in base_link [m].
        package_dirs: Folders that ``package://`` mesh URIs resolve against.
        q_map: q -> full Pinocchio q (closed chains); default ``robot.full_q``.

    Returns:
        (scene, arm).
    """
    import numpy as np

    from robokin.viewer.scene import Scene

    scene = Scene()
    arm = scene.add_robot(
        source, show_frames=frames, labels=labels, package_dirs=package_dirs, q_map=q_map
    )
    if q is not None:
        arm.display(q)
    if points is not None:
        arm.add_points(points)
    motion = []
    if sweep:
        motion.append(arm.sweep_q(fps=fps))
    if trajectory is not None:
        Q = np.atleast_2d(np.asarray(trajectory, dtype=float))
        motion.append(Q)
        tool = "tool0" if "tool0" in arm.frames else arm.frames[-1]
        k = arm.frames.index(tool)
        arm.add_path(np.array([arm.origins(qk)[k] for qk in Q]))
    if motion:
        scene.animate({arm: np.vstack(motion)}, fps=fps)
    scene.frame_camera()
    return scene, arm


def serve(scene, port: int | None = None, announce=print, block: bool = True):
    """Serve a scene on 127.0.0.1 and print its URL.

    Args:
        scene: A :class:`robokin.viewer.scene.Scene`.
        port: Exactly this port (``PortInUse`` error if taken), or None for the
            first free port from 7000 up.
        announce: Called with the line naming the URL (None: silent).
        block: Wait for Ctrl-C, then shut down; else return the running server.
    """
    from robokin.viewer.server import ViewerServer

    server = ViewerServer(scene, port=port)
    if announce:
        announce(f"viewer: {server.url}  (Ctrl-C to stop)")
    if not block:
        return server
    server.serve_forever()
    return server


def serve_catalog(
    robots: Iterable, port: int | None = None, announce=print, block: bool = True, **kwargs
):
    """Serve every arm side by side (the end of ``robokin demo``); blocks until Ctrl-C."""
    from robokin.viewer.catalog import catalog_scene

    return serve(catalog_scene(robots, **kwargs), port=port, announce=announce, block=block)


def write_html(scene, path):
    """Write a scene as a standalone page (works from file://)."""
    from robokin.viewer.html import write_html as _write

    return _write(scene, path)


def write_catalog_html(robots: Iterable, path, **kwargs):
    """Write every arm side by side as one standalone page (``demo --no-view``)."""
    from robokin.viewer.html import write_catalog_html as _write

    return _write(robots, path, **kwargs)


def q_rows_from_csv(path) -> "np.ndarray":  # noqa: F821, UP037
    """Read a trajectory: CSV of q rows (SI); an optional header names q1..qn."""
    from robokin.viewer.trajectory import q_rows_from_csv as _read

    return _read(path)


__all__ = [
    "q_rows_from_csv",
    "scene_for",
    "serve",
    "serve_catalog",
    "write_catalog_html",
    "write_html",
]
