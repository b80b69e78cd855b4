"""A reachability map in a meshcat scene: one coloured cube per reachable voxel.

The cubes are one triangle mesh (``/meshcat/robokin/reachability``) with
per-vertex colours: viridis of the reachability index (0 dark violet ... 1
yellow), faces shaded by their direction so the shape reads without lights.
Large maps show only their surface voxels (a voxel with an unreachable
neighbour) beyond ``max_voxels``.
"""

from __future__ import annotations

import numpy as np

from robokin.viewer._deps import require_meshcat
from robokin.viewer.arm import ROOT

NODE = "reachability"
VIRIDIS = np.array(
    [
        [0.267, 0.005, 0.329],
        [0.229, 0.322, 0.546],
        [0.128, 0.567, 0.551],
        [0.369, 0.789, 0.383],
        [0.993, 0.906, 0.144],
    ]
)
# cube corners and its 6 faces (4 corners each, outward), with a shade per face
_CORNERS = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float) - 0.5
_FACES = [
    ([0, 1, 3, 2], 0.70),  # -x
    ([4, 6, 7, 5], 0.85),  # +x
    ([0, 4, 5, 1], 0.60),  # -y
    ([2, 3, 7, 6], 0.80),  # +y
    ([0, 2, 6, 4], 0.50),  # -z
    ([1, 5, 7, 3], 1.00),  # +z
]


def colours(index: np.ndarray) -> np.ndarray:
    """RGB (n, 3) in [0, 1] of indices in [0, 1] (piecewise-linear viridis)."""
    t = np.clip(np.asarray(index, float), 0, 1) * (len(VIRIDIS) - 1)
    k = np.minimum(t.astype(int), len(VIRIDIS) - 2)
    f = (t - k)[:, None]
    return (1 - f) * VIRIDIS[k] + f * VIRIDIS[k + 1]


def shown_voxels(m, max_voxels: int = 60000) -> np.ndarray:
    """Boolean mask of the voxels drawn: reachable ones, only the surface if too many."""
    reach = m.index > 0
    if reach.sum() <= max_voxels:
        return reach
    from scipy.ndimage import binary_erosion

    return reach & ~binary_erosion(reach, border_value=0)


def voxel_mesh(m, mask: np.ndarray, scale: float = 0.9):
    """(vertices (V, 3) float32, faces (F, 3) uint32, colours (V, 3) float32) of the cubes."""
    centres = m.centres(mask)
    rgb = colours(m.index[mask])
    n = len(centres)
    size = scale * m.voxel
    corners = centres[:, None, :] + size * _CORNERS[None]  # (n, 8, 3)
    verts, cols, faces = [], [], []
    for f, (quad, shade) in enumerate(_FACES):
        verts.append(corners[:, quad, :])  # (n, 4, 3)
        cols.append(np.repeat((shade * rgb)[:, None, :], 4, axis=1))
        base = (np.arange(n) * 24 + 4 * f)[:, None]
        faces.append(np.concatenate([base + [0, 1, 2], base + [0, 2, 3]], axis=0))
    V = np.stack(verts, axis=1).reshape(-1, 3)  # cube-major: 6 faces x 4 corners
    C = np.stack(cols, axis=1).reshape(-1, 3)
    F = np.concatenate(faces, axis=0)
    return V.astype(np.float32), F.astype(np.uint32), C.astype(np.float32)


def add_voxels(
    scene, m, max_voxels: int = 60000, opacity: float = 1.0, cutaway: bool = False
) -> int:
    """Add the map's reachable voxels to ``scene``; returns how many are drawn.

    Args:
        scene: A :class:`robokin.viewer.scene.Scene`.
        m: A :class:`robokin.analysis.reachability.ReachabilityMap`.
        max_voxels: Beyond this, only the surface voxels are drawn.
        opacity: Of the cubes.
        cutaway: Leave out the voxels with centre y > 0 (shows the inside).
    """
    mg = require_meshcat().geometry
    if cutaway:
        y = m.origin[1] + (np.arange(m.index.shape[1]) + 0.5) * m.voxel
        m = type(m)(
            np.where((y <= 0)[None, :, None], m.index, 0.0),
            m.origin,
            m.voxel,
            m.orientations,
            m.robot,
            m.planar,
        )
    mask = shown_voxels(m, max_voxels)
    if not mask.any():
        return 0
    V, F, C = voxel_mesh(m, mask)
    material = mg.MeshBasicMaterial(
        vertexColors=True, transparent=opacity < 1.0, opacity=opacity, side=2
    )
    scene.vis[f"{ROOT}/{NODE}"].set_object(mg.TriangularMeshGeometry(V, F, color=C), material)
    return int(mask.sum())


def voxel_page(robot, m, q=None) -> tuple[str, int]:
    """A standalone meshcat page: the arm at ``q`` (default mid-limits) and the voxels.

    A spatial map is shown with its y > 0 half cut away, so the index inside shows.

    Returns:
        (the page's HTML, the number of voxels drawn).
    """
    from robokin.viewer.scene import Scene

    scene = Scene(title=f"{robot.name}: reachability map")
    arm = scene.add_robot(robot)
    if q is not None:
        arm.display(q)
    n = add_voxels(scene, m, cutaway=not m.planar)
    pts = m.centres()
    scene.caption_text = (
        f"{robot.name}: reachability index (viridis, 0..1), voxel {m.voxel * 1000:.0f} mm, "
        f"{len(m.orientations)} orientations" + ("" if m.planar else ", half y > 0 cut away")
    )
    scene.frame_camera(points=pts if len(pts) else None)
    return scene.html(), n


def write_voxel_page(robot, m, path, q=None) -> int:
    """Write :func:`voxel_page` to ``path`` atomically; returns the number of voxels drawn."""
    from robokin.outputs import write_atomic

    html, n = voxel_page(robot, m, q)
    write_atomic(path, html)
    return n


__all__ = [
    "add_voxels",
    "colours",
    "shown_voxels",
    "voxel_mesh",
    "voxel_page",
    "write_voxel_page",
]
