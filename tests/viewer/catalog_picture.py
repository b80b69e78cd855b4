"""The catalog page's picture, read back from a scene's messages: boxes, gaps, the checks.

Shared by test_scene.py (the layout, no browser) and test_render.py (Chromium
draws what these boxes say).
"""

import numpy as np
import umsgpack

from robokin.viewer.camera import ASPECT
from robokin.viewer.screenshot import pixel_of


def decoded(scene):
    return [umsgpack.unpackb(m) for m in scene.window.messages()]


def _last_transforms(scene):
    """Node path -> its last (4, 4) set_transform (meshcat matrices are column-major)."""
    out = {}
    for m in decoded(scene):
        if m["type"] == "set_transform":
            out[m["path"]] = np.array(m["matrix"], dtype=float).reshape(4, 4).T
    return out


def shown_points(arm):
    """(M, 3) scene points bounding the arm as drawn at its q, above the floor [m].

    Its frame origins and visual boxes, and the tips of its frame triads (an
    axis_length along each axis, from the robot's own forward kinematics);
    what is below the floor is hidden by it (lifted onto it here).
    """
    T = arm.robot.frames(arm.q, arm.frames)
    tips = [T[f][:3, 3] + arm.axis_length * T[f][:3, k] for f in arm.frames for k in range(3)]
    tips = np.reshape(tips, (-1, 3)) @ arm.offset[:3, :3].T + arm.offset[:3, 3]
    P = np.vstack([arm.bounds_in_scene([arm.q]), tips])
    P[:, 2] = np.maximum(P[:, 2], 0.0)
    return P


def catalog_picture(scene, size):
    """Pixel boxes (x0, y0, x1, y1) of each arm as shown and of its name label.

    Read back from the scene's messages: the arm's and its title's transforms
    and the title sprite's size, which must be in metres (zooming with the arms).
    """
    T = _last_transforms(scene)
    sprites = {
        m["path"]: m["object"]
        for m in decoded(scene)
        if m["type"] == "set_object" and m["path"].endswith("/title")
    }
    position, target = scene.camera
    f = (target - position) / np.linalg.norm(target - position)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    arms, labels = {}, {}
    for arm in scene.arms:
        offset = T[f"/meshcat/{arm.path}"]
        assert np.allclose(offset, arm.offset)
        xy = np.array([pixel_of(p, scene.camera, size, scene.fov) for p in shown_points(arm)])
        arms[arm.name] = np.r_[xy.min(axis=0), xy.max(axis=0)]
        sprite = sprites[f"/meshcat/{arm.path}/title"]
        matrix = np.array(sprite["object"]["matrix"]).reshape(4, 4)
        w, h = matrix[0, 0], matrix[1, 1]  # [m]: the sprite zooms with the arms
        assert [m["sizeAttenuation"] for m in sprite["materials"]] == [True]
        at = offset @ T[f"/meshcat/{arm.path}/title"][:, 3]
        corners = [at[:3] + i * w / 2 * r + j * h / 2 * u for i in (-1, 1) for j in (-1, 1)]
        xy = np.array([pixel_of(c, scene.camera, size, scene.fov) for c in corners])
        labels[arm.name] = np.r_[xy.min(axis=0), xy.max(axis=0)]
    return arms, labels


def box_gap(a, b):
    """Distance between two pixel boxes (x0, y0, x1, y1); 0 if they touch or overlap."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return float(np.hypot(dx, dy))


def boxes_overlap(a, b):
    """Whether two pixel boxes share an area."""
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def floor_gap(P, Q, angles=360):
    """How far apart two point sets' convex footprints are on the floor [m] (< 0: they overlap).

    The widest gap between their projections over ``angles`` directions: a
    positive value proves the hulls disjoint (a separating direction exists).
    """
    a = np.linspace(0.0, np.pi, angles, endpoint=False)
    D = np.stack([np.cos(a), np.sin(a)])
    p, q = P[:, :2] @ D, Q[:, :2] @ D
    return float(np.max(np.maximum(q.min(axis=0) - p.max(axis=0), p.min(axis=0) - q.max(axis=0))))


def check_catalog(scene, size):
    """Assert the catalog page's picture at ``size`` [px] is clean; (arms, labels, span).

    Everything in the picture, clear of meshcat's "Open Controls" bar and the
    caption; no two arms' boxes overlap, nor two labels', no label covers an
    arm, and each label is under half as far from its own arm as from any
    other. ``span``: the fraction of the picture's 4:3 middle (what the camera
    is framed for) the arms and labels span, across and up.
    """
    arms, labels = catalog_picture(scene, size)
    names = list(arms)
    W, H = size
    for name in names:  # in the picture, clear of "Open Controls" (top) and the caption (bottom)
        for box in (arms[name], labels[name]):
            assert box[0] >= 0 and box[2] <= W and box[1] >= 25 and box[3] <= H - 48, (name, box)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert not boxes_overlap(arms[a], arms[b]), ("arms overlap", a, b)
            assert not boxes_overlap(labels[a], labels[b]), ("labels overlap", a, b)
        for b in names:
            assert not boxes_overlap(labels[a], arms[b]), ("label covers an arm", a, b)
        own = box_gap(labels[a], arms[a])
        other = min(box_gap(labels[a], arms[b]) for b in names if b != a) if len(names) > 1 else 1e9
        assert own < 0.5 * other, (a, own, other)  # unambiguously its own arm's
    boxes = np.array(list(arms.values()) + list(labels.values()))
    span = np.r_[boxes[:, 2].max() - boxes[:, 0].min(), boxes[:, 3].max() - boxes[:, 1].min()]
    return arms, labels, span / np.array([min(W, H * ASPECT), H])
