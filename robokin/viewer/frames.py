"""Frame triads: which frames an arm shows, their x/y/z cylinders, shared labels.

By default an arm shows its DH frames (``link_<i>`` in order, then ``tool0``),
or for a foreign URDF its links (:func:`default_frames`). Each frame is a
triad of cylinders (:func:`draw_triad`, x red, y green, z blue); frames whose
origins coincide share one label (:func:`coincident_groups`).
"""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin

DH_FRAME = re.compile(r"^(link_\d+|tool0)$")
AXIS_COLORS = (0xE02020, 0x20B020, 0x2050E0)  # x red, y green, z blue
COINCIDENT = 0.2  # frames closer than this many axis lengths share one label


def _frame_sort_key(name: str):
    m = re.match(r"^link_(\d+)$", name)
    return (0, int(m.group(1))) if m else (1, 0)


def default_frames(model) -> list[str]:
    """The frames an arm shows by default: its DH frames in order, else its links.

    Args:
        model: The arm's ``pinocchio.Model``.
    """
    names = [f.name for f in model.frames]
    frames = sorted((n for n in names if DH_FRAME.match(n)), key=_frame_sort_key)
    if not frames:  # a foreign URDF: its links
        frames = [
            f.name for f in model.frames if f.type == pin.FrameType.BODY and f.name != "universe"
        ]
    return frames


def cylinder_along(axis: int, length: float, radius: float) -> np.ndarray:
    """Pose of a meshcat cylinder (along its y) laid along x/y/z, from 0 to length."""
    T = np.eye(4)
    if axis == 0:
        T[:3, :3] = [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]  # y -> x
    elif axis == 2:
        T[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]  # y -> z
    T[axis, 3] = length / 2.0
    return T


def draw_triad(mg, node, length: float) -> None:
    """Draw a frame's x, y, z axes as cylinders under ``node`` (children ``x``, ``y``, ``z``).

    Args:
        mg: ``meshcat.geometry``.
        node: The frame's ``meshcat.Visualizer`` node.
        length: Axis length [m] (radius: 5 % of it).
    """
    L, r = length, length * 0.05
    for axis, color in enumerate(AXIS_COLORS):
        part = node["xyz"[axis]]
        part.set_object(mg.Cylinder(L, r), mg.MeshLambertMaterial(color=color))
        part.set_transform(cylinder_along(axis, L, r))


def coincident_groups(P: np.ndarray, tol: float) -> list[list[int]]:
    """Indices of frames whose origins stay within ``tol`` of each other in every sample.

    Args:
        P: (S, n, 3) origins of n frames over S configurations [m].
        tol: Distance [m] under which two origins count as one place.

    Returns:
        Groups of frame indices, each led by its first frame, in frame order.
    """
    groups: list[list[int]] = []
    for k in range(P.shape[1]):
        for g in groups:
            if np.max(np.linalg.norm(P[:, k] - P[:, g[0]], axis=1)) < tol:
                g.append(k)
                break
        else:
            groups.append([k])
    return groups
