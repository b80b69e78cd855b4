"""The camera the pages start with: field of view, framing points, its JavaScript.

:func:`camera_from_points` aims a z-up camera so a set of scene points fills a
chosen fraction of a 4:3 picture; :func:`camera_js` is the snippet that puts
meshcat's camera there (used by :meth:`robokin.viewer.scene.Scene.html`).
"""

from __future__ import annotations

import numpy as np

FOV_DEG = 40.0  # vertical field of view the pages set (meshcat's default is 75)
ASPECT = 4.0 / 3.0  # the picture shape :func:`camera_from_points` frames for


def picture_axes(forward: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(right, up) unit axes of the picture of a camera looking along unit ``forward`` (z up)."""
    r = np.cross(forward, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    return r, np.cross(r, forward)


def camera_from_points(
    P: np.ndarray, direction, margin: float = 1.0, fill: float = 0.65, fov: float = FOV_DEG
) -> tuple[np.ndarray, np.ndarray]:
    """Camera (position, target) looking from ``direction`` so P fills ``fill`` of the picture.

    Args:
        P: (M, 3) scene points to frame [m] (already restricted to what should show).
        direction: From the points towards the camera (scene axes, z up).
        margin: > 1 backs off, < 1 comes closer.
        fill: Fraction of the picture's height (and width, for a 4:3 picture)
            the points' bounds take.
        fov: Vertical field of view [deg].

    Returns:
        (position, target), each (3,) in scene coordinates [m].
    """
    d = np.asarray(direction, dtype=float)
    d /= np.linalg.norm(d)
    f = -d
    r, u = picture_axes(f)
    tan = np.tan(np.radians(fov) / 2.0)
    target = (P.min(axis=0) + P.max(axis=0)) / 2.0
    size = max(float(np.linalg.norm(P.max(axis=0) - P.min(axis=0))), 0.1)

    def ndc(dist, t):
        c = t + d * dist
        D = P - c
        z = np.maximum(D @ f, 1e-9)
        return (D @ r) / (z * tan * ASPECT), (D @ u) / (z * tan)

    dist = 2.0 * size
    for _ in range(4):  # distance for the fill, then centre the picture on the bounds
        a, b = 0.05 * size, 20.0 * size
        for _ in range(50):
            dist = 0.5 * (a + b)
            x, y = ndc(dist, target)
            extent = max((x.max() - x.min()) / 2.0, (y.max() - y.min()) / 2.0)
            a, b = (dist, b) if extent > fill else (a, dist)
        x, y = ndc(dist, target)
        cx, cy = (x.max() + x.min()) / 2.0, (y.max() + y.min()) / 2.0
        depth = float(np.mean((P - (target + d * dist)) @ f))
        target = target + r * cx * depth * tan * ASPECT + u * cy * depth * tan
    return target + d * dist * margin, target


def camera_js(camera: tuple[np.ndarray, np.ndarray], fov: float = FOV_DEG) -> str:
    """JavaScript that puts meshcat's camera at ``camera`` = (position, target) (z up).

    Args:
        camera: (position, target) in scene coordinates [m].
        fov: Vertical field of view [deg].
    """
    (px, py, pz), (tx, ty, tz) = camera
    dist = float(np.linalg.norm(np.subtract(*camera)))
    # meshcat's scene root turns its z-up world into three.js' y-up one and the
    # camera rig undoes that, so the camera works in three.js coordinates:
    # (x, y, z) world -> (x, z, -y).
    return f"""
viewer.camera.fov = {fov:.3f};
viewer.camera.near = {max(dist / 200.0, 0.001):.5f};
viewer.camera.far = {max(dist * 50.0, 10.0):.3f};
viewer.camera.updateProjectionMatrix();
viewer.camera.position.set({px:.5f}, {pz:.5f}, {-py:.5f});
viewer.controls.target.set({tx:.5f}, {tz:.5f}, {-ty:.5f});
viewer.controls.update();
viewer.set_dirty();
"""
